#include "llctrack/synth/body_mesh.h"

#include <gtest/gtest.h>

#include "llctrack/mocap/asf_amc.h"
#include "test_paths.h"

namespace llctrack {
namespace {

// Every non-degenerate triangle faces the way its vertices' normals point.
int CountInwardTriangles(const ColoredMesh& mesh) {
  int inward = 0;
  for (size_t i = 0; i < mesh.indices.size(); i += 3) {
    const Eigen::Vector3f& a = mesh.positions[mesh.indices[i]];
    const Eigen::Vector3f& b = mesh.positions[mesh.indices[i + 1]];
    const Eigen::Vector3f& c = mesh.positions[mesh.indices[i + 2]];
    const Eigen::Vector3f face = (b - a).cross(c - a);
    if (face.norm() < 1e-3f) continue;  // a pole's degenerate triangle
    const Eigen::Vector3f normal = mesh.normals[mesh.indices[i]] +
                                   mesh.normals[mesh.indices[i + 1]] +
                                   mesh.normals[mesh.indices[i + 2]];
    if (face.dot(normal) <= 0.0f) ++inward;
  }
  return inward;
}

TEST(BodyMeshTest, TaperedCapsuleVerticesLieOnItsSpheresOrCone) {
  ColoredMesh mesh;
  const Eigen::Vector3d a(0, 0, 0), b(100, 300, -50);
  const double ra = 60, rb = 30;
  AddTaperedCapsule(a, b, ra, rb, Eigen::Vector3f(1, 0, 0), &mesh);
  ASSERT_FALSE(mesh.positions.empty());
  ASSERT_EQ(mesh.positions.size(), mesh.normals.size());
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const Eigen::Vector3d p = mesh.positions[i].cast<double>();
    const Eigen::Vector3d n = mesh.normals[i].cast<double>();
    EXPECT_NEAR(n.norm(), 1.0, 1e-5);
    // On a sphere: p = centre + r n for one of the two ends.
    const double on_a = (p - (a + ra * n)).norm(), on_b = (p - (b + rb * n)).norm();
    EXPECT_LT(std::min(on_a, on_b), 1e-3) << "vertex " << i;
    // The hull of the two spheres: never farther out than the spheres allow.
    const Eigen::Vector3d axis = (b - a).normalized();
    const double along = std::clamp((p - a).dot(axis), 0.0, (b - a).norm());
    EXPECT_LT((p - (a + along * axis)).norm(), ra + 1e-3);
  }
  EXPECT_EQ(CountInwardTriangles(mesh), 0);
}

TEST(BodyMeshTest, EllipsoidVerticesAndNormals) {
  ColoredMesh mesh;
  const Eigen::Vector3d center(10, 900, 20);
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Matrix3d axes = rotation * Eigen::Vector3d(150, 90, 60).asDiagonal();
  AddEllipsoid(center, axes, Eigen::Vector3f(0, 1, 0), &mesh);
  const Eigen::Matrix3d unit_from_world = axes.inverse();
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const Eigen::Vector3d u = unit_from_world * (mesh.positions[i].cast<double>() - center);
    EXPECT_NEAR(u.norm(), 1.0, 1e-5);
    // The gradient of |A^-1 (x - c)|^2 is A^-T u: the normal's direction.
    const Eigen::Vector3d gradient = (unit_from_world.transpose() * u).normalized();
    EXPECT_GT(gradient.dot(mesh.normals[i].cast<double>()), 1.0 - 1e-5);
  }
  EXPECT_EQ(CountInwardTriangles(mesh), 0);
}

class PosedBodyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    motion_ = ReadAsfAmc(testing::AssetPath("cmu/amc/39/39_01.amc"));
    const LandmarkJoints joints = FindLandmarkJoints(motion_.skeleton, "39.asf");
    body_ = EvaluateLandmarks(
        joints, ComputeJointTransforms(motion_.skeleton, motion_.frames.row(0).transpose()));
  }
  Motion motion_;
  BodyLandmarks body_;
};

TEST_F(PosedBodyTest, JitterStaysWithinItsBoundsAndFollowsTheSeed) {
  std::mt19937_64 no_jitter_rng(3);
  const SynthBodyShape scaled = SampleBodyShape(body_, 0.0, &no_jitter_rng);
  std::mt19937_64 rng_a(11), rng_b(11), rng_c(12);
  const SynthBodyShape a = SampleBodyShape(body_, 0.15, &rng_a);
  const SynthBodyShape b = SampleBodyShape(body_, 0.15, &rng_b);
  const SynthBodyShape c = SampleBodyShape(body_, 0.15, &rng_c);
  const std::vector<std::pair<double, double>> pairs = {
      {a.thigh_top_radius, scaled.thigh_top_radius}, {a.knee_radius, scaled.knee_radius},
      {a.shoulder_radius, scaled.shoulder_radius},   {a.head_half_width, scaled.head_half_width},
      {a.chest_half_width, scaled.chest_half_width}, {a.hand_radius, scaled.hand_radius}};
  for (const auto& [jittered, reference] : pairs) {
    EXPECT_GE(jittered, 0.85 * reference - 1e-9);
    EXPECT_LE(jittered, 1.15 * reference + 1e-9);
  }
  EXPECT_EQ(a.thigh_top_radius, b.thigh_top_radius);
  EXPECT_EQ(a.chest_half_depth, b.chest_half_depth);
  EXPECT_NE(a.thigh_top_radius, c.thigh_top_radius);
  // Scaled by leg length: subject 39's legs (about 800 mm) give a reference
  // thigh radius a little under the 860 mm reference's.
  const double leg =
      (body_.hip.left - body_.knee.left).norm() + (body_.knee.left - body_.ankle.left).norm();
  EXPECT_NEAR(scaled.thigh_top_radius, SynthBodyShape().thigh_top_radius * leg / 860.0,
              0.05 * scaled.thigh_top_radius);
}

TEST_F(PosedBodyTest, WholeBodyMeshIsOrientedAndCoversTheSkeleton) {
  std::mt19937_64 rng(5);
  const SynthBodyShape shape = SampleBodyShape(body_, 0.15, &rng);
  const SynthAppearance look = SampleAppearance(&rng);
  ColoredMesh mesh;
  BuildBodyMesh(body_, shape, look, &mesh);
  EXPECT_GT(mesh.NumTriangles(), 5000);
  EXPECT_LT(mesh.NumTriangles(), 30000);
  EXPECT_EQ(CountInwardTriangles(mesh), 0);
  // The mesh's extent contains the skeleton's: from below the ankles to above the head top.
  float low = 1e9f, high = -1e9f;
  for (const Eigen::Vector3f& p : mesh.positions) {
    low = std::min(low, p.y());
    high = std::max(high, p.y());
  }
  EXPECT_LT(low, std::min(body_.ankle.left.y(), body_.ankle.right.y()) - 20.0);
  EXPECT_GT(high, body_.head_top.y());
  // Clothing colours are used: shirt, trousers, skin, shoes all appear.
  int shirt = 0, trousers = 0, skin = 0, shoes = 0;
  for (const Eigen::Vector3f& c : mesh.colors) {
    shirt += c == look.shirt;
    trousers += c == look.trousers;
    skin += c == look.skin;
    shoes += c == look.shoes;
  }
  EXPECT_GT(shirt, 0);
  EXPECT_GT(trousers, 0);
  EXPECT_GT(skin, 0);
  EXPECT_GT(shoes, 0);
}

}  // namespace
}  // namespace llctrack
