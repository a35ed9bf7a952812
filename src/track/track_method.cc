#include "llctrack/track/track_method.h"

#include "llctrack/util/error.h"

namespace llctrack {

const char* TrackMethodName(TrackMethod method) {
  switch (method) {
    case TrackMethod::kMht:
      return "mht";
    case TrackMethod::kParticleFilter:
      return "pf";
    case TrackMethod::kAnnealedParticleFilter:
      return "apf";
    case TrackMethod::kGplvmParticleFilter:
      return "gplvm-pf";
  }
  return "?";
}

TrackMethod ParseTrackMethod(const std::string& name, const std::string& source) {
  for (TrackMethod method :
       {TrackMethod::kMht, TrackMethod::kParticleFilter, TrackMethod::kAnnealedParticleFilter,
        TrackMethod::kGplvmParticleFilter}) {
    if (name == TrackMethodName(method)) return method;
  }
  ThrowFileError(source,
                 "unknown tracking method '" + name + "' (expected mht, pf, apf or gplvm-pf)");
}

}  // namespace llctrack
