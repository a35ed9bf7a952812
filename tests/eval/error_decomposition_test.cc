#include "llctrack/eval/error_decomposition.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {

using ::testing::HasSubstr;

// A camera at the origin, lens 1350 mm up; the walker 5 m down +Z.
const Eigen::Vector3d kCamera(0, 1350, 0);

MarkerTable Walker(int frames) {
  MarkerTable table;
  table.marker_names = {"pelvis", "head", "lankle"};
  for (int f = 0; f < frames; ++f) {
    const Eigen::Vector3d pelvis(100.0 * f, 900, 5000);
    table.AddFrame(
        f, {pelvis, pelvis + Eigen::Vector3d(0, 800, 30), pelvis + Eigen::Vector3d(-90, -830, 60)});
  }
  return table;
}

MarkerTable Shifted(MarkerTable table, const Eigen::Vector3d& shift) {
  for (auto& frame : table.positions)
    for (Eigen::Vector3d& marker : frame) marker += shift;
  return table;
}

double Along(const ErrorDecomposition& d, int frame) { return d.per_frame_along_ray_mm[frame]; }

TEST(ErrorDecompositionTest, SplitsAWholeBodyShiftIntoDepthAcrossAndHeight) {
  const MarkerTable truth = Walker(1);
  // +40 mm along the ray (farther), 30 across, 10 down.
  const ErrorDecomposition d = DecomposeMarkerError(truth, Shifted(truth, {30, -10, 40}), kCamera);
  ASSERT_EQ(d.frames, 1);
  EXPECT_NEAR(d.along_ray_bias_mm, 40.0, 1e-9);
  EXPECT_NEAR(d.along_ray_mm, 40.0, 1e-9);
  EXPECT_NEAR(d.along_ray_sd_mm, 0.0, 1e-6);
  EXPECT_NEAR(d.across_ray_mm, 30.0, 1e-9);
  EXPECT_NEAR(d.vertical_bias_mm, -10.0, 1e-9);
  EXPECT_NEAR(d.pelvis_mm, std::sqrt(30.0 * 30 + 10 * 10 + 40 * 40), 1e-9);
  EXPECT_NEAR(d.pelvis_aligned_mm, 0.0, 1e-9);  // the pose itself is right
  EXPECT_NEAR(d.depth_corrected_mm, std::sqrt(30.0 * 30 + 10 * 10), 1e-9);
}

TEST(ErrorDecompositionTest, TheRayFollowsTheWalkerAndNearerIsNegative) {
  MarkerTable truth;
  truth.marker_names = {"pelvis"};
  // 45 degrees to the right of the camera: the ray is (1, 0, 1) / sqrt 2.
  truth.AddFrame(0, {Eigen::Vector3d(3000, 900, 3000)});
  MarkerTable estimate = truth;
  estimate.positions[0][0] -= Eigen::Vector3d(50, 0, 50);  // 70.7 mm nearer
  const ErrorDecomposition d = DecomposeMarkerError(truth, estimate, kCamera);
  EXPECT_NEAR(Along(d, 0), -50.0 * std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(d.across_ray_mm, 0.0, 1e-9);
}

TEST(ErrorDecompositionTest, BiasAndWanderAreToldApart) {
  const MarkerTable truth = Walker(4);
  MarkerTable estimate = truth;
  const double along[] = {40, -40, 40, -40};  // no bias, 40 mm each way
  for (int f = 0; f < 4; ++f)
    for (Eigen::Vector3d& marker : estimate.positions[f]) marker.z() += along[f];
  const ErrorDecomposition d = DecomposeMarkerError(truth, estimate, kCamera);
  // The ray tilts off +Z as the walker moves along X; take its own measure.
  double bias = 0, absolute = 0, squares = 0;
  for (int f = 0; f < 4; ++f) {
    const Eigen::Vector3d p = truth.positions[f][0];
    const Eigen::Vector3d ray = Eigen::Vector3d(p.x(), 0, p.z()).normalized();
    const double a = along[f] * ray.z();
    bias += a / 4;
    absolute += std::abs(a) / 4;
    squares += a * a / 4;
  }
  EXPECT_NEAR(d.along_ray_bias_mm, bias, 1e-9);
  EXPECT_NEAR(d.along_ray_mm, absolute, 1e-9);
  EXPECT_NEAR(d.along_ray_sd_mm, std::sqrt(squares - bias * bias), 1e-9);
  EXPECT_GT(d.along_ray_sd_mm, 35.0);
  EXPECT_LT(std::abs(d.along_ray_bias_mm), 1.0);
}

// Against an independent computation: random tracks, each marker's error
// recomputed here with the offset removed by hand.
TEST(ErrorDecompositionTest, AlignedErrorsMatchABruteForceRecomputation) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 40.0);
  const MarkerTable truth = Walker(20);
  MarkerTable estimate = truth;
  for (auto& frame : estimate.positions)
    for (Eigen::Vector3d& marker : frame)
      marker += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  const ErrorDecomposition d = DecomposeMarkerError(truth, estimate, kCamera);
  double aligned = 0, corrected = 0;
  for (int f = 0; f < 20; ++f) {
    const Eigen::Vector3d offset = estimate.positions[f][0] - truth.positions[f][0];
    const Eigen::Vector3d p = truth.positions[f][0];
    const Eigen::Vector3d ray = Eigen::Vector3d(p.x(), 0, p.z()).normalized();
    for (int m = 0; m < 3; ++m) {
      const Eigen::Vector3d e = estimate.positions[f][m] - truth.positions[f][m];
      aligned += (e - offset).norm() / 60.0;
      corrected += (e - offset.dot(ray) * ray).norm() / 60.0;
    }
  }
  EXPECT_NEAR(d.pelvis_aligned_mm, aligned, 1e-9);
  EXPECT_NEAR(d.depth_corrected_mm, corrected, 1e-9);
}

TEST(ErrorDecompositionTest, MarkerOrderMayDiffer) {
  const MarkerTable truth = Walker(2);
  MarkerTable estimate;
  estimate.marker_names = {"lankle", "pelvis", "head"};
  for (int f = 0; f < 2; ++f) {
    const auto& t = truth.positions[f];
    estimate.AddFrame(f, {t[2], t[0] + Eigen::Vector3d(0, 0, 25), t[1]});
  }
  const ErrorDecomposition d = DecomposeMarkerError(truth, estimate, kCamera);
  EXPECT_NEAR(d.pelvis_mm, 25.0, 1e-9);
  EXPECT_GT(d.pelvis_aligned_mm, 0.0);  // only the pelvis moved: the others are now off
}

TEST(ErrorDecompositionTest, ACameraStraightAboveUsesTheFullRay) {
  MarkerTable truth;
  truth.marker_names = {"pelvis"};
  truth.AddFrame(0, {Eigen::Vector3d(0, 900, 0)});
  const ErrorDecomposition d =
      DecomposeMarkerError(truth, Shifted(truth, {0, -20, 0}), Eigen::Vector3d(0, 5000, 0));
  EXPECT_NEAR(Along(d, 0), 20.0, 1e-9);  // 20 mm farther down the ray
  EXPECT_TRUE(std::isfinite(d.across_ray_mm));
}

TEST(ErrorDecompositionTest, NamesTheFileWithoutAPelvisMarker) {
  MarkerTable truth;
  truth.marker_names = {"head"};
  truth.AddFrame(0, {Eigen::Vector3d(0, 1700, 5000)});
  try {
    DecomposeMarkerError(truth, truth, kCamera, "t.csv", "e.csv");
    FAIL() << "no error";
  } catch (const Error& error) {
    EXPECT_THAT(error.what(), HasSubstr("t.csv"));
    EXPECT_THAT(error.what(), HasSubstr("pelvis"));
  }
}

TEST(ErrorDecompositionTest, MismatchedFramesAreTheSameErrorAsEvals) {
  EXPECT_THROW(DecomposeMarkerError(Walker(3), Walker(2), kCamera), Error);
}

}  // namespace
}  // namespace llctrack
