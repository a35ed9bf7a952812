#include "llctrack/synth/sensor.h"

#include <algorithm>
#include <cmath>

#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"

namespace llctrack {

namespace {

std::uint64_t Mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// cv::RNG takes a 64-bit state; 0 would be replaced by a fixed constant.
cv::RNG GeneratorFor(std::uint64_t frame_seed) { return cv::RNG(Mix(frame_seed) | 1ULL); }

double DrawGain(const SensorOptions& options, cv::RNG* rng) {
  const double offset =
      std::clamp(rng->gaussian(options.flicker_sigma), -options.max_flicker, options.max_flicker);
  return 1.0 + offset;
}

}  // namespace

bool SensorOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  const auto ok = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!(ok(noise_sigma) && ok(flicker_sigma) && ok(max_flicker) && max_flicker < 0.5))
    return fail("sensor noise and flicker must be finite, >= 0, and max flicker < 0.5");
  return true;
}

std::uint64_t FrameSeed(std::uint64_t clip_seed, int camera, int frame) {
  return Mix(Mix(Mix(clip_seed) ^ static_cast<std::uint64_t>(camera)) ^
             static_cast<std::uint64_t>(frame));
}

double ExposureGain(const SensorOptions& options, std::uint64_t frame_seed) {
  cv::RNG rng = GeneratorFor(frame_seed);
  return DrawGain(options, &rng);
}

cv::Mat ExposeFrame(const cv::Mat& clean_bgr, const SensorOptions& options,
                    std::uint64_t frame_seed) {
  LLCTRACK_CHECK(clean_bgr.type() == CV_32FC3) << "ExposeFrame needs CV_32FC3";
  cv::RNG rng = GeneratorFor(frame_seed);
  const double gain = DrawGain(options, &rng);
  cv::Mat signal;
  clean_bgr.convertTo(signal, CV_32FC3, 255.0 * gain);
  if (options.noise_sigma > 0.0) {
    cv::Mat noise(clean_bgr.size(), CV_32FC3);
    rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0.0), cv::Scalar::all(options.noise_sigma));
    signal += noise;
  }
  cv::Mat out;
  signal.convertTo(out, CV_8UC3);  // rounds and saturates
  return out;
}

}  // namespace llctrack
