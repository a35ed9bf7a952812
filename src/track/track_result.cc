#include "llctrack/track/track_result.h"

namespace llctrack {

double TrackResult::MeanMsPerFrame() const {
  double total_ms = heading_guide ? heading_guide->earlier_passes_ms : 0.0;
  for (const FrameResult& frame : frames) total_ms += frame.ms + frame.observation_ms;
  return frames.empty() ? 0.0 : total_ms / frames.size();
}

int TrackResult::PersonAbsentFrames() const {
  int count = 0;
  for (const FrameResult& frame : frames) count += frame.person_absent ? 1 : 0;
  return count;
}

int TrackResult::ForegroundEverywhereFrames() const {
  int count = 0;
  for (const FrameResult& frame : frames) count += frame.foreground_everywhere ? 1 : 0;
  return count;
}

}  // namespace llctrack
