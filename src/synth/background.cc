#include "llctrack/synth/background.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <opencv2/core/utility.hpp>

namespace llctrack {

namespace {

// Texture layers use distinct seeds so they are uncorrelated.
enum NoiseLayer : std::uint64_t {
  kTileTint = 1,
  kGroundGrain,
  kGroundStains,
  kWallStains,
  kWallGrain,
  kWindows,
  kClouds,
  kPalette,
};

constexpr double kGroutHalfWidthMm = 5.0;
constexpr double kPanelWidthMm = 1500.0;
constexpr double kSeamHalfWidthMm = 5.0;
constexpr double kSkirtingHeightMm = 150.0;
constexpr double kCopingHeightMm = 120.0;

std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Uniform in [0, 1), deterministic in its arguments.
double Hash01(std::uint64_t seed, std::int64_t i, std::int64_t j) {
  std::uint64_t h = SplitMix64(seed);
  h = SplitMix64(h ^ static_cast<std::uint64_t>(i));
  h = SplitMix64(h ^ static_cast<std::uint64_t>(j));
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

double SmoothStep(double t) { return t * t * (3.0 - 2.0 * t); }

double ValueNoise(std::uint64_t seed, double x, double y) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto i = static_cast<std::int64_t>(fx), j = static_cast<std::int64_t>(fy);
  const double tx = SmoothStep(x - fx), ty = SmoothStep(y - fy);
  const double a = Hash01(seed, i, j), b = Hash01(seed, i + 1, j);
  const double c = Hash01(seed, i, j + 1), d = Hash01(seed, i + 1, j + 1);
  return (a + (b - a) * tx) * (1.0 - ty) + (c + (d - c) * tx) * ty;
}

std::uint64_t LayerSeed(const Backdrop& b, NoiseLayer layer) {
  return SplitMix64(b.seed * 16 + layer);
}

// Horizontal unit vector to the left of `forward` (Y up).
Eigen::Vector3d SideOf(const Eigen::Vector3d& forward) {
  return Eigen::Vector3d::UnitY().cross(forward);
}

Eigen::Vector3f GroundColor(const Backdrop& b, double u, double v) {
  const double tile = b.tile_size_mm;
  const double iu = std::floor(u / tile), iv = std::floor(v / tile);
  const double fu = u - iu * tile, fv = v - iv * tile;
  const double edge = std::min({fu, tile - fu, fv, tile - fv});
  const std::uint64_t tint_seed = LayerSeed(b, kTileTint);
  const auto ti = static_cast<std::int64_t>(iu), tj = static_cast<std::int64_t>(iv);
  Eigen::Vector3f color =
      b.ground_bgr * static_cast<float>(0.86 + 0.28 * Hash01(tint_seed, ti, tj));
  color[2] *= static_cast<float>(0.97 + 0.06 * Hash01(tint_seed + 1, ti, tj));  // slight warmth
  const double grain = FractalNoise(LayerSeed(b, kGroundGrain), u / 35.0, v / 35.0, 2);
  const double stains = FractalNoise(LayerSeed(b, kGroundStains), u / 900.0, v / 900.0, 3);
  color *= static_cast<float>((0.88 + 0.24 * grain) * (0.90 + 0.20 * stains));
  if (edge < kGroutHalfWidthMm) color *= 0.62f;
  return color;
}

// s: horizontal position along the wall, h: height above the ground (mm).
Eigen::Vector3f WallColor(const Backdrop& b, int wall, double s, double h) {
  s += 40000.0 * wall;  // decorrelate the four walls
  const Eigen::Vector3f skirting(0.30f, 0.28f, 0.26f), coping(0.62f, 0.63f, 0.64f);
  const double grain = FractalNoise(LayerSeed(b, kWallGrain), s / 20.0, h / 20.0, 2);
  const double stains = FractalNoise(LayerSeed(b, kWallStains), s / 700.0, h / 700.0, 3);
  const float shade = static_cast<float>((0.95 + 0.10 * grain) * (0.88 + 0.24 * stains));
  if (h < kSkirtingHeightMm) return skirting * shade;
  if (h > b.wall_height_mm - kCopingHeightMm) return coping * shade;
  const double panel = std::floor(s / kPanelWidthMm);
  const double within = s - panel * kPanelWidthMm;
  if (within < kSeamHalfWidthMm || within > kPanelWidthMm - kSeamHalfWidthMm)
    return b.wall_bgr * (0.70f * shade);
  // Some panels carry a window: a dark pane in a light frame.
  if (Hash01(LayerSeed(b, kWindows), static_cast<std::int64_t>(panel), wall) < 0.3) {
    const bool in_frame = within > 250 && within < 1250 && h > 900 && h < 2200;
    const bool in_pane = within > 310 && within < 1190 && h > 960 && h < 2140;
    if (in_pane) return Eigen::Vector3f(0.42f, 0.36f, 0.30f) * shade;
    if (in_frame) return Eigen::Vector3f(0.86f, 0.86f, 0.85f) * shade;
  }
  return b.wall_bgr * shade;
}

Eigen::Vector3f SkyColor(const Backdrop& b, const Eigen::Vector3d& d) {
  const double elevation = std::clamp(d.y(), 0.0, 1.0);
  const Eigen::Vector3f horizon(0.95f, 0.86f, 0.76f), zenith(0.86f, 0.58f, 0.36f);
  Eigen::Vector3f color = horizon + (zenith - horizon) * static_cast<float>(std::sqrt(elevation));
  const double lift = d.y() + 0.2;
  const double cloud =
      FractalNoise(LayerSeed(b, kClouds), 2.5 * d.x() / lift, 2.5 * d.z() / lift, 3);
  const float white = static_cast<float>(std::clamp((cloud - 0.55) * 2.0, 0.0, 0.8));
  return color + (Eigen::Vector3f::Constant(0.96f) - color) * white;
}

}  // namespace

float FractalNoise(std::uint64_t seed, double x, double y, int octaves) {
  double sum = 0.0, amplitude = 1.0, total = 0.0;
  for (int o = 0; o < octaves; ++o) {
    sum += amplitude * ValueNoise(seed + static_cast<std::uint64_t>(o) * 7919, x, y);
    total += amplitude;
    amplitude *= 0.5;
    x *= 2.0;
    y *= 2.0;
  }
  return static_cast<float>(sum / total);
}

Backdrop LayoutBackdrop(const std::vector<Camera>& cameras, const Eigen::Vector3d& walk_center_mm,
                        const Eigen::Vector3d& walk_direction, double ground_y_mm,
                        std::uint64_t seed, double clearance_mm) {
  Backdrop b;
  b.seed = seed;
  b.ground_y_mm = ground_y_mm;
  b.center_mm = Eigen::Vector3d(walk_center_mm.x(), ground_y_mm, walk_center_mm.z());
  Eigen::Vector3d forward(walk_direction.x(), 0.0, walk_direction.z());
  b.forward =
      forward.norm() > 1e-9 ? Eigen::Vector3d(forward.normalized()) : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d side = SideOf(b.forward);
  double reach_along = 0.0, reach_across = 0.0;
  for (const Camera& camera : cameras) {
    const Eigen::Vector3d offset = camera.CenterInWorld() - b.center_mm;
    reach_along = std::max(reach_along, std::abs(offset.dot(b.forward)));
    reach_across = std::max(reach_across, std::abs(offset.dot(side)));
  }
  b.half_length_mm = std::max(4000.0, reach_along + clearance_mm);
  b.half_width_mm = std::max(4000.0, reach_across + clearance_mm);
  // Pale, greyish palettes: far from the clothing and skin palettes of
  // synth/body_mesh.h, so background subtraction has something to work with.
  using C = Eigen::Vector3f;  // BGR
  static const std::array<C, 3> kGrounds = {C(0.50f, 0.52f, 0.53f), C(0.44f, 0.48f, 0.52f),
                                            C(0.52f, 0.50f, 0.46f)};
  static const std::array<C, 3> kWalls = {C(0.78f, 0.70f, 0.62f), C(0.63f, 0.73f, 0.62f),
                                          C(0.78f, 0.66f, 0.68f)};
  const std::uint64_t palette = LayerSeed(b, kPalette);
  b.ground_bgr = kGrounds[static_cast<size_t>(Hash01(palette, 0, 0) * kGrounds.size())];
  b.wall_bgr = kWalls[static_cast<size_t>(Hash01(palette, 1, 0) * kWalls.size())];
  return b;
}

Eigen::Vector3f BackdropRadiance(const Backdrop& b, const Eigen::Vector3d& origin,
                                 const Eigen::Vector3d& direction) {
  const Eigen::Vector3d side = SideOf(b.forward);
  const Eigen::Vector3d rel = origin - b.center_mm;
  const double ou = rel.dot(b.forward), ov = rel.dot(side);
  const double du = direction.dot(b.forward), dv = direction.dot(side);
  // Leaving the courtyard (the origin is inside): the nearest wall crossed.
  double wall_distance = std::numeric_limits<double>::infinity();
  int wall = 0;
  const auto consider = [&](double o, double d, double half, int index) {
    if (std::abs(d) < 1e-12) return;
    const double s = ((d > 0 ? half : -half) - o) / d;
    if (s > 0 && s < wall_distance) {
      wall_distance = s;
      wall = index + (d > 0 ? 0 : 1);
    }
  };
  consider(ou, du, b.half_length_mm, 0);
  consider(ov, dv, b.half_width_mm, 2);
  const double ground_distance = direction.y() < -1e-12
                                     ? (b.ground_y_mm - origin.y()) / direction.y()
                                     : std::numeric_limits<double>::infinity();
  if (ground_distance > 0 && ground_distance < wall_distance) {
    const Eigen::Vector3d hit = rel + ground_distance * direction;
    return GroundColor(b, hit.dot(b.forward), hit.dot(side));
  }
  if (!std::isfinite(wall_distance)) return SkyColor(b, direction);
  const Eigen::Vector3d hit = rel + wall_distance * direction;
  const double height = origin.y() + wall_distance * direction.y() - b.ground_y_mm;
  if (height > b.wall_height_mm) return SkyColor(b, direction);
  const double along = wall < 2 ? hit.dot(side) : hit.dot(b.forward);
  return WallColor(b, wall, along, height);
}

cv::Mat RenderBackdrop(const Camera& camera, const Backdrop& backdrop, int samples_per_axis) {
  const int n = std::max(1, samples_per_axis);
  cv::Mat image(camera.height, camera.width, CV_32FC3);
  const Eigen::Matrix3d world_from_pixel = camera.R.transpose() * camera.K.inverse();
  const Eigen::Vector3d origin = camera.CenterInWorld();
  cv::parallel_for_(cv::Range(0, camera.height), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      auto* out = image.ptr<cv::Vec3f>(v);
      for (int u = 0; u < camera.width; ++u) {
        Eigen::Vector3f sum = Eigen::Vector3f::Zero();
        for (int a = 0; a < n; ++a) {
          for (int c = 0; c < n; ++c) {
            const Eigen::Vector3d pixel(u + (c + 0.5) / n - 0.5, v + (a + 0.5) / n - 0.5, 1.0);
            sum += BackdropRadiance(backdrop, origin, (world_from_pixel * pixel).normalized());
          }
        }
        sum /= static_cast<float>(n * n);
        out[u] = cv::Vec3f(std::clamp(sum[0], 0.0f, 1.0f), std::clamp(sum[1], 0.0f, 1.0f),
                           std::clamp(sum[2], 0.0f, 1.0f));
      }
    }
  });
  return image;
}

}  // namespace llctrack
