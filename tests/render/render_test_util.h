// Test helpers for the renderer: hand-built posed bodies and an independent
// CPU reference (analytic ray casting of the tapered cylinders).
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <random>

#include "llctrack/body/cylinder.h"
#include "llctrack/camera/camera.h"

namespace llctrack::testing {

// A standing person (world mm, Y up, facing +Z, pelvis at `pelvis`) whose
// limbs are swung by random angles drawn from `rng` (up to max_swing_rad), and
// the whole body turned about Y by `heading_rad`.
inline BodyGeometry PosedBody(std::mt19937_64& rng, const Eigen::Vector3d& pelvis,
                              double heading_rad, double max_swing_rad = 0.8) {
  std::uniform_real_distribution<double> swing(-max_swing_rad, max_swing_rad);
  const Eigen::Matrix3d heading =
      Eigen::AngleAxisd(heading_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  auto world = [&](const Eigen::Vector3d& body) -> Eigen::Vector3d {
    return pelvis + heading * body;
  };
  // A limb segment hanging along -Y from `root`, swung about X (forward) and Z.
  auto swung = [&](double length) -> Eigen::Vector3d {
    const Eigen::Matrix3d r = (Eigen::AngleAxisd(swing(rng), Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(0.4 * swing(rng), Eigen::Vector3d::UnitZ()))
                                  .toRotationMatrix();
    return r * Eigen::Vector3d(0.0, -length, 0.0);
  };
  BodyGeometry body;
  auto add = [&](BodyPart part, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double ra,
                 double rb) {
    body.parts.push_back(TaperedCylinder::Between(part, world(a), world(b), ra, rb));
  };
  const Eigen::Vector3d neck(0.0, 520.0, 0.0);
  add(BodyPart::kTorso, Eigen::Vector3d(0.0, 0.0, 0.0), neck, 140.0, 160.0);
  add(BodyPart::kHead, neck + Eigen::Vector3d(0, 40, 0), neck + Eigen::Vector3d(0, 260, 10), 85.0,
      80.0);
  for (int side = 0; side < 2; ++side) {
    const double x = side == 0 ? 1.0 : -1.0;
    const Eigen::Vector3d shoulder(x * 200.0, 480.0, 0.0);
    const Eigen::Vector3d elbow = shoulder + swung(290.0);
    const Eigen::Vector3d wrist = elbow + swung(260.0);
    add(side == 0 ? BodyPart::kLeftUpperArm : BodyPart::kRightUpperArm, shoulder, elbow, 50.0,
        42.0);
    add(side == 0 ? BodyPart::kLeftLowerArm : BodyPart::kRightLowerArm, elbow, wrist, 40.0, 30.0);
    const Eigen::Vector3d hip(x * 95.0, -20.0, 0.0);
    const Eigen::Vector3d knee = hip + swung(420.0);
    const Eigen::Vector3d ankle = knee + swung(410.0);
    add(side == 0 ? BodyPart::kLeftUpperLeg : BodyPart::kRightUpperLeg, hip, knee, 80.0, 55.0);
    add(side == 0 ? BodyPart::kLeftLowerLeg : BodyPart::kRightLowerLeg, knee, ankle, 52.0, 38.0);
    add(side == 0 ? BodyPart::kLeftFoot : BodyPart::kRightFoot, ankle,
        ankle + Eigen::Vector3d(0.0, -40.0, 190.0), 35.0, 30.0);
  }
  return body;
}

// Smallest ray parameter t > 0 at which origin + t * direction hits the
// closed tapered cylinder (side or caps), +inf when it misses. Camera frame.
inline double RayHitTaperedCylinder(const Eigen::Vector3d& direction, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, double ra, double rb) {
  constexpr double kMiss = std::numeric_limits<double>::infinity();
  const Eigen::Vector3d axis_vector = b - a;
  const double length = axis_vector.norm();
  if (!(length > 0.0)) return kMiss;
  const Eigen::Vector3d axis = axis_vector / length;
  const double slope = (rb - ra) / length;  // radius(s) = ra + slope * s
  // Point t*d relative to a: w = t d - a; s = w.axis = t alpha - beta.
  const double alpha = direction.dot(axis), beta = a.dot(axis);
  // |w|^2 - s^2 - (ra + slope s)^2 = 0, a quadratic in t.
  const double dd = direction.squaredNorm(), da = direction.dot(a), aa = a.squaredNorm();
  const double c2 = dd - alpha * alpha - slope * slope * alpha * alpha;
  const double c1 = -2.0 * da + 2.0 * alpha * beta - 2.0 * slope * alpha * (ra - slope * beta);
  const double c0 = aa - beta * beta - (ra - slope * beta) * (ra - slope * beta);
  double best = kMiss;
  auto consider_side = [&](double t) {
    const double s = t * alpha - beta;
    if (t > 0.0 && s >= 0.0 && s <= length && ra + slope * s >= 0.0) best = std::min(best, t);
  };
  if (std::abs(c2) > 1e-15) {
    const double disc = c1 * c1 - 4.0 * c2 * c0;
    if (disc >= 0.0) {
      const double root = std::sqrt(disc);
      consider_side((-c1 - root) / (2.0 * c2));
      consider_side((-c1 + root) / (2.0 * c2));
    }
  } else if (std::abs(c1) > 1e-15) {
    consider_side(-c0 / c1);
  }
  if (std::abs(alpha) > 1e-15) {
    for (int end = 0; end < 2; ++end) {
      const double s = end == 0 ? 0.0 : length;
      const double radius = end == 0 ? ra : rb;
      const double t = (s + beta) / alpha;
      if (t <= 0.0) continue;
      const Eigen::Vector3d w = t * direction - a;
      const double radial2 = w.squaredNorm() - s * s;
      if (radial2 <= radius * radius) best = std::min(best, t);
    }
  }
  return best;
}

// The label image (BodyPart + 1, 0 background) of `body` seen through the
// pinhole of `camera` (distortion ignored), one ray per pixel centre.
inline cv::Mat RayCastLabels(const BodyGeometry& body, const Camera& camera) {
  cv::Mat labels = cv::Mat::zeros(camera.height, camera.width, CV_8UC1);
  const Eigen::Matrix3d k_inverse = camera.K.inverse();
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Vector3d direction = k_inverse * Eigen::Vector3d(u, v, 1.0);
      double nearest = std::numeric_limits<double>::infinity();
      for (const TaperedCylinder& cylinder : body.parts) {
        const double t = RayHitTaperedCylinder(direction, camera.R * cylinder.start_mm + camera.t,
                                               camera.R * cylinder.end_mm + camera.t,
                                               cylinder.start_radius_mm, cylinder.end_radius_mm);
        if (t < nearest) {
          nearest = t;
          labels.at<uchar>(v, u) = static_cast<uchar>(static_cast<int>(cylinder.part) + 1);
        }
      }
    }
  }
  return labels;
}

inline double IntersectionOverUnion(const cv::Mat& a, const cv::Mat& b) {
  const cv::Mat in_a = a > 0, in_b = b > 0;
  const double intersection = cv::countNonZero(in_a & in_b);
  const double uni = cv::countNonZero(in_a | in_b);
  return uni > 0 ? intersection / uni : 1.0;
}

}  // namespace llctrack::testing
