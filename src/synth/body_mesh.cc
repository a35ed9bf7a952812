#include "llctrack/synth/body_mesh.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace llctrack {

namespace {

constexpr int kSlices = 20;   // around every primitive
constexpr int kCapRings = 7;  // latitude rings per capsule end
constexpr int kEllipsoidRings = 14;
constexpr double kReferenceLegLengthMm = 860.0;  // hip to ankle of the reference adult

Eigen::Vector3d Normalized(const Eigen::Vector3d& v, const Eigen::Vector3d& fallback) {
  const double n = v.norm();
  return n > 1e-9 ? Eigen::Vector3d(v / n) : fallback;
}

// `v` made orthogonal to the unit vector `axis`, normalised.
Eigen::Vector3d OrthogonalTo(const Eigen::Vector3d& v, const Eigen::Vector3d& axis) {
  return Normalized(v - v.dot(axis) * axis, axis.unitOrthogonal());
}

// Quads between consecutive rings of `ring_count` rings of kSlices vertices
// starting at vertex `first`; rings go from the start pole to the end pole.
void AddRingStrips(std::uint32_t first, int ring_count, ColoredMesh* mesh) {
  for (int r = 0; r + 1 < ring_count; ++r) {
    for (int s = 0; s < kSlices; ++s) {
      const std::uint32_t s1 = (s + 1) % kSlices;
      const std::uint32_t a = first + r * kSlices + s, b = first + r * kSlices + s1;
      const std::uint32_t c = first + (r + 1) * kSlices + s, d = first + (r + 1) * kSlices + s1;
      mesh->indices.insert(mesh->indices.end(), {a, b, d, a, d, c});
    }
  }
}

void AddVertex(const Eigen::Vector3d& position, const Eigen::Vector3d& normal,
               const Eigen::Vector3f& color, ColoredMesh* mesh) {
  mesh->positions.push_back(position.cast<float>());
  mesh->normals.push_back(normal.cast<float>());
  mesh->colors.push_back(color);
}

// Unit direction at polar angle theta from -axis (0 = start pole) and azimuth phi.
Eigen::Vector3d Direction(const Eigen::Vector3d& axis, const Eigen::Vector3d& u,
                          const Eigen::Vector3d& v, double theta, double phi) {
  return -std::cos(theta) * axis + std::sin(theta) * (std::cos(phi) * u + std::sin(phi) * v);
}

// A point at fraction f in [0, 1] of the arc length of a polyline.
Eigen::Vector3d AlongPolyline(const std::vector<Eigen::Vector3d>& points, double f,
                              Eigen::Vector3d* direction) {
  double total = 0.0;
  for (size_t i = 1; i < points.size(); ++i) total += (points[i] - points[i - 1]).norm();
  double remaining = std::clamp(f, 0.0, 1.0) * total;
  for (size_t i = 1; i < points.size(); ++i) {
    const Eigen::Vector3d segment = points[i] - points[i - 1];
    const double length = segment.norm();
    if (remaining <= length || i + 1 == points.size()) {
      *direction = Normalized(segment, Eigen::Vector3d::UnitY());
      return points[i - 1] + segment * (length > 1e-9 ? std::min(remaining / length, 1.0) : 0.0);
    }
    remaining -= length;
  }
  *direction = Eigen::Vector3d::UnitY();
  return points.front();
}

// Semi-axes matrix of an ellipsoid with the given unit frame and half sizes.
Eigen::Matrix3d Axes(const Eigen::Vector3d& left, const Eigen::Vector3d& up, double half_width,
                     double half_height, double half_depth) {
  const Eigen::Vector3d forward = left.cross(up);  // X left, Y up, Z forward (CMU rest pose)
  Eigen::Matrix3d axes;
  axes.col(0) = left * half_width;
  axes.col(1) = up * half_height;
  axes.col(2) = forward * half_depth;
  return axes;
}

void AddTorso(const BodyLandmarks& b, const SynthBodyShape& shape, const SynthAppearance& look,
              ColoredMesh* mesh) {
  const Eigen::Vector3d hips_mid = 0.5 * (b.hip.left + b.hip.right);
  const std::vector<Eigen::Vector3d> spine = {hips_mid, b.pelvis, b.lower_spine, b.chest,
                                              b.neck_base};
  double length = 0.0;
  for (size_t i = 1; i < spine.size(); ++i) length += (spine[i] - spine[i - 1]).norm();
  const double hip_half_width = 0.5 * (b.hip.left - b.hip.right).norm();
  const Eigen::Vector3d pelvis_left = b.PelvisLeft(), chest_left = b.ChestLeft();
  Eigen::Vector3d up;

  // Three stacked, overlapping ellipsoids; their heights follow the spine's
  // length so they always meet, their widths and depths come from `shape`.
  Eigen::Vector3d center = AlongPolyline(spine, 0.12, &up);
  AddEllipsoid(
      center,
      Axes(OrthogonalTo(pelvis_left, up), up, hip_half_width + shape.pelvis_extra_half_width,
           0.30 * length, shape.pelvis_half_depth),
      look.trousers, mesh);
  center = AlongPolyline(spine, 0.45, &up);
  AddEllipsoid(center,
               Axes(OrthogonalTo(pelvis_left + chest_left, up), up, shape.waist_half_width,
                    0.26 * length, shape.waist_half_depth),
               look.shirt, mesh);
  center = AlongPolyline(spine, 0.74, &up);
  const double shoulder_half_width = 0.5 * (b.shoulder.left - b.shoulder.right).norm();
  AddEllipsoid(center,
               Axes(OrthogonalTo(chest_left, up), up,
                    std::max(shape.chest_half_width, 0.8 * shoulder_half_width), 0.34 * length,
                    shape.chest_half_depth),
               look.shirt, mesh);
  // The shoulder girdle: mocap shoulders sit at the top of the chest, level
  // with the base of the neck, where the chest ellipsoid has narrowed.
  const Eigen::Vector3d drop = 0.3 * shape.shoulder_radius * b.SpineUp();
  AddTaperedCapsule(b.shoulder.left - drop, b.shoulder.right - drop, shape.shoulder_radius,
                    shape.shoulder_radius, look.shirt, mesh);
}

void AddHead(const BodyLandmarks& b, const SynthBodyShape& shape, const SynthAppearance& look,
             ColoredMesh* mesh) {
  const Eigen::Vector3d up = Normalized(b.head_top - b.head_base, b.SpineUp());
  const Eigen::Vector3d left = OrthogonalTo(b.ChestLeft(), up);
  const Eigen::Vector3d forward = left.cross(up);
  const Eigen::Vector3d center = 0.5 * (b.head_base + b.head_top);
  AddEllipsoid(center,
               Axes(left, up, shape.head_half_width, shape.head_half_height, shape.head_half_depth),
               look.skin, mesh);
  // Hair: the same ellipsoid a little larger, moved back and up, so the face
  // stays skin-coloured.
  const Eigen::Vector3d hair_center =
      center + 0.12 * shape.head_half_height * up - 0.10 * shape.head_half_depth * forward;
  AddEllipsoid(hair_center,
               Axes(left, up, 1.04 * shape.head_half_width, 0.90 * shape.head_half_height,
                    0.98 * shape.head_half_depth),
               look.hair, mesh);
}

void AddLeg(const Eigen::Vector3d& hip, const Eigen::Vector3d& knee, const Eigen::Vector3d& ankle,
            const Eigen::Vector3d& toe_tip, const SynthBodyShape& shape,
            const SynthAppearance& look, ColoredMesh* mesh) {
  AddTaperedCapsule(hip, knee, shape.thigh_top_radius, shape.knee_radius, look.trousers, mesh);
  AddTaperedCapsule(knee, ankle, shape.knee_radius, shape.ankle_radius, look.trousers, mesh);
  // The shoe runs from a heel behind and below the ankle to the toe tip.
  const Eigen::Vector3d forward = Normalized(toe_tip - ankle, Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d foot_up = OrthogonalTo(knee - ankle, forward);
  const Eigen::Vector3d heel =
      ankle - forward * shape.shoe_heel_radius - foot_up * 0.6 * shape.shoe_heel_radius;
  AddTaperedCapsule(heel, toe_tip, shape.shoe_heel_radius, shape.shoe_toe_radius, look.shoes, mesh);
}

void AddArm(const Eigen::Vector3d& shoulder, const Eigen::Vector3d& elbow,
            const Eigen::Vector3d& wrist, const Eigen::Vector3d& hand_tip,
            const SynthBodyShape& shape, const SynthAppearance& look, ColoredMesh* mesh) {
  // Short sleeves: shirt to the elbow, skin below.
  AddTaperedCapsule(shoulder, elbow, shape.shoulder_radius, shape.elbow_radius, look.shirt, mesh);
  AddTaperedCapsule(elbow, wrist, 0.92 * shape.elbow_radius, shape.wrist_radius, look.skin, mesh);
  AddTaperedCapsule(wrist, hand_tip, shape.hand_radius, shape.hand_tip_radius, look.skin, mesh);
}

Eigen::Vector3f Jittered(const Eigen::Vector3f& color, std::mt19937_64* rng) {
  std::uniform_real_distribution<float> gain(0.92f, 1.08f);
  Eigen::Vector3f out;
  for (int c = 0; c < 3; ++c) out[c] = std::clamp(color[c] * gain(*rng), 0.0f, 1.0f);
  return out;
}

template <size_t N>
Eigen::Vector3f Pick(const std::array<Eigen::Vector3f, N>& palette, std::mt19937_64* rng) {
  std::uniform_int_distribution<size_t> index(0, N - 1);
  return Jittered(palette[index(*rng)], rng);
}

}  // namespace

void ColoredMesh::Clear() {
  positions.clear();
  normals.clear();
  colors.clear();
  indices.clear();
}

void AddTaperedCapsule(const Eigen::Vector3d& start, const Eigen::Vector3d& end,
                       double start_radius, double end_radius, const Eigen::Vector3f& color,
                       ColoredMesh* mesh) {
  const Eigen::Vector3d axis = Normalized(end - start, Eigen::Vector3d::UnitY());
  const double length = (end - start).norm();
  const Eigen::Vector3d u = axis.unitOrthogonal();
  const Eigen::Vector3d v = axis.cross(u);
  // The tangent cone touches both spheres where the normal makes angle
  // asin((r0 - r1) / L) with the radial plane; clamped when one sphere holds
  // the other, which only flattens the seam.
  const double sine =
      std::clamp(length > 1e-9 ? (start_radius - end_radius) / length : 0.0, -0.95, 0.95);
  const double seam = 0.5 * M_PI + std::asin(sine);
  const std::uint32_t first = static_cast<std::uint32_t>(mesh->positions.size());
  for (int end_index = 0; end_index < 2; ++end_index) {
    const Eigen::Vector3d& center = end_index == 0 ? start : end;
    const double radius = end_index == 0 ? start_radius : end_radius;
    const double theta0 = end_index == 0 ? 0.0 : seam;
    const double theta1 = end_index == 0 ? seam : M_PI;
    for (int r = 0; r < kCapRings; ++r) {
      const double theta = theta0 + (theta1 - theta0) * r / (kCapRings - 1);
      for (int s = 0; s < kSlices; ++s) {
        const Eigen::Vector3d n = Direction(axis, u, v, theta, 2.0 * M_PI * s / kSlices);
        AddVertex(center + radius * n, n, color, mesh);
      }
    }
  }
  // The strip between the two seam rings is the cone.
  AddRingStrips(first, 2 * kCapRings, mesh);
}

void AddEllipsoid(const Eigen::Vector3d& center, const Eigen::Matrix3d& world_from_unit,
                  const Eigen::Vector3f& color, ColoredMesh* mesh) {
  // Normals transform with the inverse transpose of the axes matrix.
  const Eigen::Matrix3d normal_from_unit = world_from_unit.inverse().transpose();
  const std::uint32_t first = static_cast<std::uint32_t>(mesh->positions.size());
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), z = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d axis = Eigen::Vector3d::UnitY();
  for (int r = 0; r < kEllipsoidRings; ++r) {
    const double theta = M_PI * r / (kEllipsoidRings - 1);
    for (int s = 0; s < kSlices; ++s) {
      // z then x keeps the triangles counter-clockwise seen from outside for a
      // right-handed axes matrix, like the capsule.
      const Eigen::Vector3d unit = Direction(axis, z, x, theta, 2.0 * M_PI * s / kSlices);
      AddVertex(center + world_from_unit * unit, Normalized(normal_from_unit * unit, unit), color,
                mesh);
    }
  }
  AddRingStrips(first, kEllipsoidRings, mesh);
}

namespace {

// Every size of the shape that scales with the person (all but lengths
// taken from the skeleton).
std::vector<double*> SizeFields(SynthBodyShape& s) {
  return {&s.thigh_top_radius,  &s.knee_radius,      &s.ankle_radius,
          &s.shoe_heel_radius,  &s.shoe_toe_radius,  &s.shoulder_radius,
          &s.elbow_radius,      &s.wrist_radius,     &s.hand_radius,
          &s.hand_tip_radius,   &s.neck_radius,      &s.head_half_width,
          &s.head_half_depth,   &s.head_half_height, &s.pelvis_extra_half_width,
          &s.pelvis_half_depth, &s.waist_half_width, &s.waist_half_depth,
          &s.chest_half_width,  &s.chest_half_depth};
}

}  // namespace

SynthBodyShape SynthBodyShape::Scaled(double factor) const {
  SynthBodyShape s = *this;
  for (double* value : SizeFields(s)) *value *= factor;
  return s;
}

SynthBodyShape SampleBodyShape(const BodyLandmarks& body, double max_jitter, std::mt19937_64* rng) {
  const double leg =
      0.5 *
      ((body.hip.left - body.knee.left).norm() + (body.knee.left - body.ankle.left).norm() +
       (body.hip.right - body.knee.right).norm() + (body.knee.right - body.ankle.right).norm());
  SynthBodyShape s = SynthBodyShape().Scaled(leg > 1.0 ? leg / kReferenceLegLengthMm : 1.0);
  std::uniform_real_distribution<double> factor(1.0 - max_jitter, 1.0 + max_jitter);
  for (double* value : SizeFields(s)) *value *= factor(*rng);
  return s;
}

SynthAppearance SampleAppearance(std::mt19937_64* rng) {
  using C = Eigen::Vector3f;
  static const std::array<C, 8> kShirts = {C(0.72f, 0.13f, 0.12f), C(0.13f, 0.27f, 0.70f),
                                           C(0.15f, 0.55f, 0.22f), C(0.90f, 0.45f, 0.10f),
                                           C(0.45f, 0.20f, 0.60f), C(0.05f, 0.50f, 0.52f),
                                           C(0.85f, 0.70f, 0.15f), C(0.50f, 0.10f, 0.20f)};
  static const std::array<C, 6> kTrousers = {C(0.10f, 0.12f, 0.28f), C(0.07f, 0.07f, 0.08f),
                                             C(0.22f, 0.22f, 0.24f), C(0.32f, 0.22f, 0.14f),
                                             C(0.25f, 0.28f, 0.15f), C(0.18f, 0.26f, 0.45f)};
  static const std::array<C, 5> kSkins = {C(0.94f, 0.76f, 0.64f), C(0.85f, 0.64f, 0.50f),
                                          C(0.68f, 0.48f, 0.34f), C(0.45f, 0.30f, 0.20f),
                                          C(0.30f, 0.20f, 0.14f)};
  static const std::array<C, 5> kHair = {C(0.05f, 0.04f, 0.04f), C(0.15f, 0.09f, 0.05f),
                                         C(0.32f, 0.20f, 0.10f), C(0.62f, 0.50f, 0.28f),
                                         C(0.45f, 0.44f, 0.42f)};
  static const std::array<C, 4> kShoes = {C(0.06f, 0.06f, 0.06f), C(0.25f, 0.15f, 0.08f),
                                          C(0.10f, 0.12f, 0.25f), C(0.30f, 0.30f, 0.32f)};
  SynthAppearance look;
  look.shirt = Pick(kShirts, rng);
  look.trousers = Pick(kTrousers, rng);
  look.skin = Pick(kSkins, rng);
  look.hair = Pick(kHair, rng);
  look.shoes = Pick(kShoes, rng);
  return look;
}

void BuildBodyMesh(const BodyLandmarks& b, const SynthBodyShape& shape, const SynthAppearance& look,
                   ColoredMesh* mesh) {
  mesh->Clear();
  AddTorso(b, shape, look, mesh);
  AddTaperedCapsule(b.neck_base, b.head_base, shape.neck_radius, 0.9 * shape.neck_radius, look.skin,
                    mesh);
  AddHead(b, shape, look, mesh);
  AddLeg(b.hip.left, b.knee.left, b.ankle.left, b.toe_tip.left, shape, look, mesh);
  AddLeg(b.hip.right, b.knee.right, b.ankle.right, b.toe_tip.right, shape, look, mesh);
  AddArm(b.shoulder.left, b.elbow.left, b.wrist.left, b.hand_tip.left, shape, look, mesh);
  AddArm(b.shoulder.right, b.elbow.right, b.wrist.right, b.hand_tip.right, shape, look, mesh);
}

}  // namespace llctrack
