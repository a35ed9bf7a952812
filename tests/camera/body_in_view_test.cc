#include "llctrack/camera/body_in_view.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// 640x480, 55 degrees wide, 4 m in front of the origin at pelvis height.
Camera TestCamera() { return LookAtCamera({0, 1000, 4000}, {0, 1000, 0}, 640, 480, 55.0); }

// A 1.7 m upright "body" standing at `feet_mm`.
std::vector<Eigen::Vector3d> Body(const Eigen::Vector3d& feet_mm) {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i <= 10; ++i) points.push_back(feet_mm + Eigen::Vector3d(0, 170.0 * i, 0));
  return points;
}

std::string ErrorOf(const std::vector<Eigen::Vector3d>& body) {
  try {
    CheckBodyInView(TestCamera(), body, "--init init.json", "camera.yaml");
  } catch (const Error& error) {
    return error.what();
  }
  return "";
}

TEST(CheckBodyInViewTest, APersonInFrontOfTheCameraPasses) {
  EXPECT_EQ(ErrorOf(Body({0, 0, 0})), "");
  EXPECT_EQ(ErrorOf(Body({500, 0, -2000})), "");
}

TEST(CheckBodyInViewTest, BehindOutsideOrTooFarIsRefused) {
  EXPECT_NE(ErrorOf(Body({0, 0, 6000}))
                .find("--init init.json: the body is behind the camera of "
                      "camera.yaml"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Body({0, 5000, 0})).find("outside the 640x480 image of camera.yaml"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Body({0, 0, -1e6})).find("px tall in the image of camera.yaml, too far"),
            std::string::npos);
}

}  // namespace
}  // namespace llctrack
