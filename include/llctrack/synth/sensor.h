// What the camera's sensor adds to the rendered scene: a per-frame exposure
// gain (slight flicker, as from mains-powered lights or auto exposure) and
// additive Gaussian noise, then 8-bit quantisation.
//
// Images: CV_32FC3 BGR in [0, 1] in, CV_8UC3 BGR out.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

namespace llctrack {

struct SensorOptions {
  // Standard deviation of the additive noise, in 8-bit grey levels, per channel.
  double noise_sigma = 2.0;
  // Standard deviation of the per-frame exposure gain around 1 ...
  double flicker_sigma = 0.012;
  // ... which is clamped to [1 - max_flicker, 1 + max_flicker].
  double max_flicker = 0.03;

  // False (with a reason) for negative or non-finite values or max_flicker >= 0.5.
  bool Check(std::string* error) const;
};

// The exposure gain of one frame: 1 + clamped N(0, flicker_sigma^2), drawn
// from a generator seeded with `frame_seed` (the same draw ExposeFrame uses).
double ExposureGain(const SensorOptions& options, std::uint64_t frame_seed);

// round(255 * gain * clean + noise), saturated to [0, 255]. Deterministic in
// (clean, options, frame_seed); no global random state is touched.
cv::Mat ExposeFrame(const cv::Mat& clean_bgr, const SensorOptions& options,
                    std::uint64_t frame_seed);

// A seed for one (camera, frame) pair, well mixed from the clip's seed.
std::uint64_t FrameSeed(std::uint64_t clip_seed, int camera, int frame);

}  // namespace llctrack
