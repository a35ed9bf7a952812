#include "llctrack/likelihood/cylinder_outline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace llctrack {
namespace {

Camera TestCamera() {
  return LookAtCamera(Eigen::Vector3d(400, 1200, -3000), Eigen::Vector3d(0, 900, 0), 320, 240,
                      55.0);
}

TEST(ConvexHullIndices, ContainsEveryPointAndIsConvex) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> coordinate(0.0, 10.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Eigen::Vector2d> points(5 + trial * 3);
    for (auto& p : points) p = Eigen::Vector2d(coordinate(rng), coordinate(rng));
    std::vector<Eigen::Vector2d> hull;
    for (int i : ConvexHullIndices(points)) hull.push_back(points[i]);
    ASSERT_GE(hull.size(), 3u);
    double area = 0.0;
    for (size_t i = 0; i < hull.size(); ++i) {
      const Eigen::Vector2d& a = hull[i];
      const Eigen::Vector2d& b = hull[(i + 1) % hull.size()];
      const Eigen::Vector2d& c = hull[(i + 2) % hull.size()];
      EXPECT_GT((b - a).x() * (c - b).y() - (b - a).y() * (c - b).x(), 0.0);  // strictly convex
      area += a.x() * b.y() - a.y() * b.x();
    }
    EXPECT_GT(area, 0.0);
    for (const auto& p : points) EXPECT_GE(SignedDistanceInside(hull, p), -1e-9);
  }
}

TEST(SignedDistanceInside, SquareDistances) {
  const std::vector<Eigen::Vector2d> square = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  // Positive signed area in (x right, y down) means this listing order.
  EXPECT_NEAR(SignedDistanceInside(square, {5, 5}), 5.0, 1e-12);
  EXPECT_NEAR(SignedDistanceInside(square, {1, 5}), 1.0, 1e-12);
  EXPECT_NEAR(SignedDistanceInside(square, {13, 14}), -5.0, 1e-12);
  EXPECT_NEAR(SignedDistanceInside(square, {-2, 5}), -2.0, 1e-12);
  EXPECT_NEAR(SignedDistanceInside({{0, 0}, {10, 0}}, {5, 3}), -3.0, 1e-12);
}

// Dense samples of the solid's surface, projected, must all lie inside the
// outline, and every outline vertex must be (nearly) reached by them.
TEST(ProjectCylinderOutline, IsTheHullOfTheProjectedSolid) {
  const Camera camera = TestCamera();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> coordinate(-400, 400), radius(20, 120);
  for (int trial = 0; trial < 25; ++trial) {
    TaperedCylinder cylinder;
    cylinder.start_mm = Eigen::Vector3d(coordinate(rng), 900 + coordinate(rng), coordinate(rng));
    cylinder.end_mm = Eigen::Vector3d(coordinate(rng), 900 + coordinate(rng), coordinate(rng));
    cylinder.start_radius_mm = radius(rng);
    cylinder.end_radius_mm = radius(rng);
    const CylinderOutline outline = ProjectCylinderOutline(cylinder, camera, 64);
    ASSERT_TRUE(outline.in_front);
    ASSERT_GE(outline.polygon_px.size(), 3u);

    const Eigen::Vector3d axis = cylinder.end_mm - cylinder.start_mm;
    const Eigen::Vector3d u = axis.normalized();
    const Eigen::Vector3d e1 = u.unitOrthogonal();
    const Eigen::Vector3d e2 = u.cross(e1);
    std::vector<Eigen::Vector2d> surface;
    for (int i = 0; i <= 60; ++i) {
      const double s = i / 60.0;
      const double r = (1 - s) * cylinder.start_radius_mm + s * cylinder.end_radius_mm;
      for (int j = 0; j < 720; ++j) {
        const double theta = 2 * M_PI * j / 720;
        surface.push_back(camera.ProjectPinhole(cylinder.start_mm + s * axis +
                                                r * (std::cos(theta) * e1 + std::sin(theta) * e2)));
      }
    }
    // Tolerance: the cap polygon is inscribed (chord sag r (1 - cos(pi/64)) < 0.2 % of r).
    for (const auto& p : surface) ASSERT_GE(SignedDistanceInside(outline.polygon_px, p), -0.05);
    for (const auto& vertex : outline.polygon_px) {
      double nearest = INFINITY;
      for (const auto& p : surface) nearest = std::min(nearest, (p - vertex).norm());
      EXPECT_LT(nearest, 0.1);
    }
  }
}

// The contour generators' end points are where viewing rays graze the cone.
TEST(ProjectCylinderOutline, ContourGeneratorsAreTangentToTheViewingRays) {
  const Camera camera = TestCamera();
  TaperedCylinder cylinder;
  cylinder.start_mm = Eigen::Vector3d(-100, 1400, 200);
  cylinder.end_mm = Eigen::Vector3d(150, 500, -100);
  cylinder.start_radius_mm = 130;
  cylinder.end_radius_mm = 60;
  const CylinderOutline outline = ProjectCylinderOutline(cylinder, camera, 24);
  const Eigen::Vector3d center = camera.CenterInWorld();
  const Eigen::Vector3d u = (cylinder.end_mm - cylinder.start_mm).normalized();
  const double slope = (cylinder.end_radius_mm - cylinder.start_radius_mm) /
                       (cylinder.end_mm - cylinder.start_mm).norm();
  int tangent_vertices = 0;
  for (const Eigen::Vector3d& vertex : outline.vertices_world_mm) {
    // A vertex on a cap rim: its radial direction N and the cone normal N - k u.
    const Eigen::Vector3d from_start = vertex - cylinder.start_mm;
    const double along = from_start.dot(u);
    const Eigen::Vector3d radial = (from_start - along * u).normalized();
    const double grazing = (vertex - center).normalized().dot((radial - slope * u).normalized());
    if (std::abs(grazing) < 1e-9) ++tangent_vertices;
  }
  EXPECT_EQ(tangent_vertices, 4);  // both generators, both ends
}

TEST(ProjectCylinderOutline, BehindTheCameraIsNotInFront) {
  const Camera camera = TestCamera();
  TaperedCylinder cylinder;
  cylinder.start_mm = camera.CenterInWorld() - 500 * camera.R.row(2).transpose();
  cylinder.end_mm = Eigen::Vector3d(0, 900, 0);
  cylinder.start_radius_mm = cylinder.end_radius_mm = 50;
  EXPECT_FALSE(ProjectCylinderOutline(cylinder, camera, 24).in_front);
}

TEST(ProjectCylinderOutline, ZeroRadiusIsASegment) {
  const Camera camera = TestCamera();
  TaperedCylinder stick;
  stick.start_mm = Eigen::Vector3d(0, 800, 0);
  stick.end_mm = Eigen::Vector3d(100, 1200, 0);
  const CylinderOutline outline = ProjectCylinderOutline(stick, camera, 24);
  ASSERT_TRUE(outline.in_front);
  ASSERT_EQ(outline.polygon_px.size(), 2u);
}

}  // namespace
}  // namespace llctrack
