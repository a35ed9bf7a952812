// The synthetic person: a smooth, shaded triangle mesh posed from mocap.
//
// It is intentionally a different shape from the tracker's tapered cylinders
// (body/cylinder.h), so that tracking synthetic video is not an inverse crime:
// limbs are tapered capsules (two spheres joined by their tangent cone), the
// torso is three stacked ellipsoids (pelvis, abdomen, chest) under a shoulder
// girdle, and it has parts the tracker lacks (hands, shoes with heels, neck,
// hair, rounded shoulders).
// Sizes come from a reference adult scaled by the skeleton's leg length, then
// every radius is jittered by up to +-15 % with a seeded generator.
//
// Units and frames: world millimetres, Y up. Colours: RGB in [0, 1], as they
// appear in the image under full light (no gamma handling anywhere).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <vector>

#include "llctrack/synth/landmarks.h"

namespace llctrack {

// An indexed triangle mesh with one normal and one colour per vertex.
struct ColoredMesh {
  std::vector<Eigen::Vector3f> positions;  // world mm
  std::vector<Eigen::Vector3f> normals;    // unit, outward
  std::vector<Eigen::Vector3f> colors;     // RGB in [0, 1]
  std::vector<std::uint32_t> indices;      // 3 per triangle, counter-clockwise seen from outside

  int NumTriangles() const { return static_cast<int>(indices.size() / 3); }
  void Clear();
};

// Appends a tapered capsule: the convex hull of a sphere of radius
// `start_radius` at `start` and one of radius `end_radius` at `end` (mm).
void AddTaperedCapsule(const Eigen::Vector3d& start, const Eigen::Vector3d& end,
                       double start_radius, double end_radius, const Eigen::Vector3f& color,
                       ColoredMesh* mesh);

// Appends the ellipsoid {center + world_from_unit * u : |u| = 1}; the columns
// of world_from_unit are the (orthogonal) semi-axes in mm.
void AddEllipsoid(const Eigen::Vector3d& center, const Eigen::Matrix3d& world_from_unit,
                  const Eigen::Vector3f& color, ColoredMesh* mesh);

// Radii and semi-axes of the synthetic person, mm. Both sides share a value
// (people are roughly symmetric); each value is jittered independently.
struct SynthBodyShape {
  double thigh_top_radius = 82, knee_radius = 54, ankle_radius = 42;
  double shoe_heel_radius = 44, shoe_toe_radius = 34;
  double shoulder_radius = 47, elbow_radius = 38, wrist_radius = 30;
  double hand_radius = 28, hand_tip_radius = 20;
  double neck_radius = 52;
  double head_half_width = 78, head_half_depth = 98, head_half_height = 112;
  // Torso ellipsoids: half widths (left-right) and half depths (front-back);
  // the chest is at least 0.8 of the half distance between the shoulders wide.
  double pelvis_extra_half_width = 72, pelvis_half_depth = 105;
  double waist_half_width = 138, waist_half_depth = 100;
  double chest_half_width = 165, chest_half_depth = 112;

  // Every length multiplied by `factor`.
  SynthBodyShape Scaled(double factor) const;
};

// The reference shape scaled to this skeleton (by leg length, hip to ankle,
// relative to an 860 mm reference), every value then multiplied by an
// independent factor uniform in [1 - max_jitter, 1 + max_jitter].
SynthBodyShape SampleBodyShape(const BodyLandmarks& any_frame, double max_jitter,
                               std::mt19937_64* rng);

// Clothing-like colours, RGB in [0, 1].
struct SynthAppearance {
  Eigen::Vector3f skin{0.80f, 0.60f, 0.48f};
  Eigen::Vector3f hair{0.12f, 0.08f, 0.05f};
  Eigen::Vector3f shirt{0.70f, 0.12f, 0.10f};
  Eigen::Vector3f trousers{0.10f, 0.12f, 0.25f};
  Eigen::Vector3f shoes{0.08f, 0.07f, 0.07f};
};

// Draws from palettes of saturated shirts, dark trousers and shoes, and skin
// tones, all chosen to stand out from the synthetic background's pale ground
// and walls (synth/background.h); each colour is jittered slightly.
SynthAppearance SampleAppearance(std::mt19937_64* rng);

// The posed mesh of one frame (replaces `mesh`'s contents). About 12 k
// triangles.
void BuildBodyMesh(const BodyLandmarks& body, const SynthBodyShape& shape,
                   const SynthAppearance& look, ColoredMesh* mesh);

}  // namespace llctrack
