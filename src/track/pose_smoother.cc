#include "llctrack/track/pose_smoother.h"

#include <algorithm>
#include <cmath>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// The Gaussian kernel's weights at offsets 0..radius frames.
std::vector<double> HalfKernel(double sd_frames) {
  const int radius = static_cast<int>(std::ceil(3.0 * sd_frames));
  std::vector<double> weights(radius + 1);
  for (int k = 0; k <= radius; ++k) weights[k] = std::exp(-0.5 * (k / sd_frames) * (k / sd_frames));
  return weights;
}

// `values` made continuous: each step taken modulo 2 pi into [-pi, pi).
std::vector<double> Unwrapped(std::vector<double> values) {
  for (size_t i = 1; i < values.size(); ++i) {
    const double step = std::remainder(values[i] - values[i - 1], 2 * M_PI);
    values[i] = values[i - 1] + step;
  }
  return values;
}

// values[first..last) convolved with the kernel, renormalised at the ends.
std::vector<double> Convolved(const std::vector<double>& values, const std::vector<double>& half) {
  const int n = static_cast<int>(values.size());
  const int radius = static_cast<int>(half.size()) - 1;
  std::vector<double> out(n);
  for (int i = 0; i < n; ++i) {
    double sum = 0, weight = 0;
    for (int j = std::max(0, i - radius); j <= std::min(n - 1, i + radius); ++j) {
      const double w = half[std::abs(i - j)];
      sum += w * values[j];
      weight += w;
    }
    out[i] = sum / weight;
  }
  return out;
}

// One run's poses, frames [begin, end): y and (optionally) the heading.
void SmoothRun(const std::vector<double>& half, bool heading, int begin, int end,
               std::vector<PoseState>* poses) {
  std::vector<double> series(end - begin);
  const Eigen::Index dims = (*poses)[begin].y.size();
  for (Eigen::Index d = 0; d < dims; ++d) {
    for (int f = begin; f < end; ++f) series[f - begin] = (*poses)[f].y[d];
    const std::vector<double> smoothed = Convolved(series, half);
    for (int f = begin; f < end; ++f) (*poses)[f].y[d] = smoothed[f - begin];
  }
  if (!heading) return;
  for (int f = begin; f < end; ++f) series[f - begin] = (*poses)[f].heading_rad;
  const std::vector<double> smoothed = Convolved(Unwrapped(series), half);
  for (int f = begin; f < end; ++f) {
    (*poses)[f].heading_rad = std::remainder(smoothed[f - begin], 2 * M_PI);
  }
}

}  // namespace

bool PoseSmootherOptions::Check(std::string* error) const {
  if (!(sd_s >= 0 && sd_s <= 10)) {
    *error = "pose smoother: sd_s must be in [0, 10] seconds";
    return false;
  }
  return true;
}

void SmoothPoses(const PoseSmootherOptions& options, double fps, const std::vector<bool>& measured,
                 std::vector<PoseState>* poses) {
  std::string error;
  if (!options.Check(&error)) throw Error(error);
  if (!(fps > 0)) throw Error("pose smoother: the frame rate must be positive");
  if (measured.size() != poses->size()) {
    throw Error("pose smoother: " + std::to_string(measured.size()) + " measured flags for " +
                std::to_string(poses->size()) + " poses");
  }
  const double sd_frames = options.sd_s * fps;
  if (sd_frames <= 0) return;
  const std::vector<double> half = HalfKernel(sd_frames);
  const int n = static_cast<int>(poses->size());
  Eigen::Index dims = -1;
  for (int f = 0; f < n; ++f) {
    if (!measured[f]) continue;
    if (dims < 0) dims = (*poses)[f].y.size();
    if ((*poses)[f].y.size() != dims) throw Error("pose smoother: poses of different sizes");
  }
  for (int begin = 0; begin < n;) {
    if (!measured[begin]) {
      ++begin;
      continue;
    }
    int end = begin;
    while (end < n && measured[end]) ++end;
    SmoothRun(half, options.heading, begin, end, poses);
    begin = end;
  }
}

}  // namespace llctrack
