// Builds a tracking method's parts (pose decoder, Tracker and, for the MHT,
// its re-detection) around the per-frame engine (track/frame_tracker.h).
#pragma once

#include <memory>

#include "llctrack/body/body_model.h"
#include "llctrack/track/frame_tracker.h"
#include "llctrack/track/mht_redetection.h"
#include "llctrack/track/track_options.h"
#include "llctrack/track/tracking_model.h"

namespace llctrack {

struct MethodEngine {
  std::unique_ptr<FrameTracker> engine;
  // The MHT's re-detection, owned by `engine`; null for the other methods.
  MhtRedetection* mht_redetection = nullptr;
  // The MHT itself, owned by `engine`; null for the other methods.
  MhtTracker* mht = nullptr;
};

// options.method's engine for frames `frame_interval_s` > 0 seconds apart,
// with the motion priors at that interval. Throws llctrack::Error when the
// options fail Check(), the method needs a model part that is missing
// (gplvm-pf without a GPLVM, or one trained on single frames), or the
// model's parts disagree with `body` on the pose vector.
MethodEngine MakeMethodEngine(const TrackOptions& options, const TrackingModel& model,
                              const BodyModel& body, double frame_interval_s);

}  // namespace llctrack
