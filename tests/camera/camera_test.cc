#include "llctrack/camera/camera.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <random>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {

namespace fs = std::filesystem;

// A typical 640x480 calibration with noticeable barrel + tangential distortion,
// looking at a person about 4 m away.
Camera TestCamera() {
  Camera camera;
  camera.name = "test cam";
  camera.width = 640;
  camera.height = 480;
  camera.K << 520.3, 0.0, 318.7, 0.0, 517.9, 241.2, 0.0, 0.0, 1.0;
  camera.distortion << -0.21, 0.09, 0.0012, -0.0008, -0.015;
  camera.R = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1.0, -0.1).normalized()).matrix();
  camera.t = Eigen::Vector3d(120.0, 850.0, 4100.0);
  return camera;
}

// Random world points that are in front of `camera` and inside its view.
std::vector<Eigen::Vector3d> RandomVisiblePoints(const Camera& camera, int count,
                                                 std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-0.6, 0.6), depth(1500.0, 7000.0);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < count; ++i) {
    const double z = depth(rng);
    const Eigen::Vector3d cam(u(rng) * z, u(rng) * z * 0.75, z);
    points.push_back(camera.R.transpose() * (cam - camera.t));
  }
  return points;
}

std::vector<cv::Point2d> OpenCvProject(const Camera& camera,
                                       const std::vector<Eigen::Vector3d>& points,
                                       bool with_distortion) {
  std::vector<cv::Point3d> object;
  for (const auto& p : points) object.emplace_back(p.x(), p.y(), p.z());
  cv::Mat K, R, rvec, t, dist;
  cv::eigen2cv(camera.K, K);
  cv::eigen2cv(camera.R, R);
  cv::eigen2cv(camera.t, t);
  cv::Rodrigues(R, rvec);
  if (with_distortion) {
    cv::eigen2cv(camera.distortion, dist);
  } else {
    dist = cv::Mat::zeros(5, 1, CV_64F);
  }
  std::vector<cv::Point2d> image;
  cv::projectPoints(object, rvec, t, K, dist, image);
  return image;
}

TEST(CameraTest, ProjectMatchesOpenCvProjectPointsWithDistortion) {
  const Camera camera = TestCamera();
  std::mt19937_64 rng(7);
  const auto points = RandomVisiblePoints(camera, 500, rng);
  const auto expected = OpenCvProject(camera, points, /*with_distortion=*/true);
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d px = camera.Project(points[i]);
    EXPECT_NEAR(px.x(), expected[i].x, 1e-6) << i;
    EXPECT_NEAR(px.y(), expected[i].y, 1e-6) << i;
  }
}

TEST(CameraTest, ProjectPinholeMatchesOpenCvWithoutDistortion) {
  const Camera camera = TestCamera();
  std::mt19937_64 rng(8);
  const auto points = RandomVisiblePoints(camera, 200, rng);
  const auto expected = OpenCvProject(camera, points, /*with_distortion=*/false);
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d px = camera.ProjectPinhole(points[i]);
    EXPECT_NEAR(px.x(), expected[i].x, 1e-6);
    EXPECT_NEAR(px.y(), expected[i].y, 1e-6);
  }
}

TEST(CameraTest, UndistortInvertsProjectAndAgreesWithOpenCv) {
  const Camera camera = TestCamera();
  std::mt19937_64 rng(9);
  const auto points = RandomVisiblePoints(camera, 300, rng);
  std::vector<cv::Point2d> distorted;
  for (const auto& p : points) {
    const Eigen::Vector2d px = camera.Project(p);
    distorted.emplace_back(px.x(), px.y());
    const Eigen::Vector2d undistorted = camera.Undistort(px);
    const Eigen::Vector2d pinhole = camera.ProjectPinhole(p);
    EXPECT_NEAR(undistorted.x(), pinhole.x(), 1e-6);
    EXPECT_NEAR(undistorted.y(), pinhole.y(), 1e-6);
  }
  // OpenCV's iterative undistortion, run to convergence, gives the same pixels.
  cv::Mat K, dist;
  cv::eigen2cv(camera.K, K);
  cv::eigen2cv(camera.distortion, dist);
  std::vector<cv::Point2d> opencv;
  cv::undistortPoints(
      distorted, opencv, K, dist, cv::noArray(), K,
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-14));
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d ours = camera.Undistort(Eigen::Vector2d(distorted[i].x, distorted[i].y));
    EXPECT_NEAR(ours.x(), opencv[i].x, 1e-4);
    EXPECT_NEAR(ours.y(), opencv[i].y, 1e-4);
  }
}

TEST(CameraTest, UndistortWithoutDistortionIsIdentity) {
  Camera camera = TestCamera();
  camera.distortion.setZero();
  EXPECT_FALSE(camera.HasDistortion());
  const Eigen::Vector2d px(12.25, 400.5);
  EXPECT_EQ(camera.Undistort(px), px);
  EXPECT_TRUE(TestCamera().HasDistortion());
}

TEST(CameraTest, CenterInWorldProjectsBehindNothingAndMapsToOrigin) {
  const Camera camera = TestCamera();
  const Eigen::Vector3d center = camera.CenterInWorld();
  EXPECT_LT((camera.CamFromWorld() * center).norm(), 1e-9);
  EXPECT_LT((camera.R * center + camera.t).norm(), 1e-9);
}

TEST(CameraTest, ScaleCameraKeepsImageEdgesAndCentre) {
  const Camera camera = TestCamera();
  const Camera small = ScaleCamera(camera, 160, 120);
  EXPECT_EQ(small.width, 160);
  EXPECT_EQ(small.height, 120);
  EXPECT_EQ(small.distortion, camera.distortion);
  std::mt19937_64 rng(10);
  for (const auto& p : RandomVisiblePoints(camera, 50, rng)) {
    // A point's position as a fraction of the image extent [-0.5, size-0.5]
    // is the same at both sizes.
    const Eigen::Vector2d big_px = camera.Project(p);
    const Eigen::Vector2d small_px = small.Project(p);
    EXPECT_NEAR((big_px.x() + 0.5) / 640.0, (small_px.x() + 0.5) / 160.0, 1e-12);
    EXPECT_NEAR((big_px.y() + 0.5) / 480.0, (small_px.y() + 0.5) / 120.0, 1e-12);
  }
  EXPECT_THROW(ScaleCamera(camera, 0, 120), Error);
}

TEST(CameraTest, LookAtCameraSeesTargetAtImageCentreWithYUp) {
  const Eigen::Vector3d center(3000.0, 1500.0, 4000.0), target(0.0, 900.0, 0.0);
  const Camera camera = LookAtCamera(center, target, 320, 240, 60.0);
  EXPECT_NO_THROW(camera.Validate("look-at"));
  EXPECT_LT((camera.CenterInWorld() - center).norm(), 1e-9);
  const Eigen::Vector2d px = camera.Project(target);
  EXPECT_NEAR(px.x(), 159.5, 1e-9);
  EXPECT_NEAR(px.y(), 119.5, 1e-9);
  // World up appears higher in the image (smaller row).
  EXPECT_LT(camera.Project(target + Eigen::Vector3d(0, 100, 0)).y(), px.y());
  // The horizontal field of view spans the image edges.
  const double half_width = 0.5 * 320 / camera.K(0, 0);
  EXPECT_NEAR(2.0 * std::atan(half_width) * 180.0 / M_PI, 60.0, 1e-9);
  EXPECT_THROW(LookAtCamera(center, center, 320, 240, 60.0), Error);
  EXPECT_THROW(LookAtCamera(Eigen::Vector3d(0, 3000, 0), Eigen::Vector3d::Zero(), 320, 240, 60),
               Error);
}

// Each malformed calibration is rejected with a message that names the source.
TEST(CameraTest, ValidateRejectsBadCalibrations) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::pair<std::string, Camera>> bad;
  auto add = [&](const std::string& what, auto mutate) {
    Camera camera = TestCamera();
    mutate(camera);
    bad.emplace_back(what, camera);
  };
  add("zero width", [](Camera& c) { c.width = 0; });
  add("negative height", [](Camera& c) { c.height = -5; });
  add("negative fx", [](Camera& c) { c.K(0, 0) = -520.0; });
  add("zero fy", [](Camera& c) { c.K(1, 1) = 0.0; });
  add("singular K", [](Camera& c) { c.K(2, 2) = 0.0; });
  add("skew", [](Camera& c) { c.K(0, 1) = 0.5; });
  add("NaN in K", [&](Camera& c) { c.K(0, 2) = nan; });
  add("inf distortion",
      [](Camera& c) { c.distortion[1] = std::numeric_limits<double>::infinity(); });
  add("NaN rotation", [&](Camera& c) { c.R(1, 1) = nan; });
  add("NaN translation", [&](Camera& c) { c.t.z() = nan; });
  add("scaled rotation", [](Camera& c) { c.R *= 1.001; });
  add("reflection", [](Camera& c) { c.R.row(2) *= -1.0; });
  add("non-orthonormal by 1e-5", [](Camera& c) { c.R(0, 1) += 1e-5; });
  for (const auto& [what, camera] : bad) {
    try {
      camera.Validate("calib/cam0.yaml");
      ADD_FAILURE() << what << " was accepted";
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("calib/cam0.yaml: ", 0), 0u) << e.what();
    }
  }
  EXPECT_NO_THROW(TestCamera().Validate("good"));
  Camera nearly = TestCamera();
  nearly.R(0, 1) += 1e-8;  // within the documented tolerance
  EXPECT_NO_THROW(nearly.Validate("good"));
}

// Calibrations no real camera has, each refused with its own reason.
TEST(CameraTest, ImplausibleCalibrationIsRefused) {
  struct Case {
    std::function<void(Camera&)> mutate;
    std::string problem;
  };
  const std::vector<Case> cases = {
      {[](Camera& c) { c.K(0, 2) = 3.2e7; }, "principal point (32000000.000000, 241.200000)"},
      {[](Camera& c) { c.K(1, 2) = -1.0; }, "lies outside the 640x480 image"},
      {[](Camera& c) {
         c.width = 100000;
         c.height = 75000;
       },
       "image size 100000x75000 is larger than 16384 pixels a side"},
      {[](Camera& c) { c.K(0, 0) = c.K(1, 1) = 5.0; }, "focal length 5.000000 px is implausible"},
      {[](Camera& c) { c.K(0, 0) = c.K(1, 1) = 1e6; }, "is implausible for a 640x480 image"},
      {[](Camera& c) { c.K(0, 0) = 4 * c.K(1, 1) + 1; }, "differ by more than a factor 4"},
      {[](Camera& c) { c.t.x() = 2e6; }, "mm is implausible (at most 1000000 mm)"},
  };
  for (const Case& c : cases) {
    Camera camera = TestCamera();
    c.mutate(camera);
    try {
      camera.Validate("cam.yaml");
      ADD_FAILURE() << "accepted; expected " << c.problem;
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("cam.yaml: ", 0), 0u) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.problem), std::string::npos) << e.what();
    }
  }
  // The bounds themselves: the principal point on the image's edge, a
  // 170-degree lens.
  Camera edge = TestCamera();
  edge.K(0, 2) = edge.width;
  edge.K(0, 0) = edge.K(1, 1) = edge.width / (2 * std::tan(85.0 * M_PI / 180));
  // Without distortion: the test camera's polynomial folds over long before
  // the corner of a 170-degree image (ImplausibleDistortionIsRefused).
  edge.distortion.setZero();
  EXPECT_NO_THROW(edge.Validate("cam.yaml"));
}

// A distortion no lens has inside the image: scaling radii by 1e30, folding
// the image over (r - r^3 peaks at r = 0.58, before the corner at r = 0.77),
// a tangential shift of the whole radius; the test camera's own (a real
// lens's) passes.
TEST(CameraTest, ImplausibleDistortionIsRefused) {
  const std::vector<std::pair<Eigen::Matrix<double, 5, 1>, std::string>> cases = {
      {(Eigen::Matrix<double, 5, 1>() << 1e30, 0, 0, 0, 0).finished(), "scale the radius by"},
      {(Eigen::Matrix<double, 5, 1>() << -1.0, 0, 0, 0, 0).finished(), "fold the image over"},
      {(Eigen::Matrix<double, 5, 1>() << 0, 0, 1.0, 0, 0).finished(), "shift points tangentially"},
  };
  for (const auto& [distortion, problem] : cases) {
    Camera camera = TestCamera();
    camera.distortion = distortion;
    try {
      camera.Validate("cam.yaml");
      ADD_FAILURE() << "accepted; expected " << problem;
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("cam.yaml: distortion_coefficients ", 0), 0u)
          << e.what();
      EXPECT_NE(std::string(e.what()).find(problem), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(TestCamera().Validate("cam.yaml"));
  Camera barrel = TestCamera();
  barrel.distortion << -0.45, 0.2, 0, 0, 0;  // a wide-angle lens, monotonic over the image
  EXPECT_NO_THROW(barrel.Validate("cam.yaml"));
}

class CameraYamlTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("llctrack_camera_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string WriteText(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  fs::path dir_;
};

TEST_F(CameraYamlTest, RoundTripIsExact) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> noise(-1.0, 1.0);
  Camera camera = TestCamera();
  camera.K(0, 2) += noise(rng) / 3.0;  // values without short decimal forms
  camera.distortion[3] = noise(rng) * 1e-3;
  camera.t.x() = noise(rng) * 1e3 / 7.0;
  const std::string path = (dir_ / "cam.yaml").string();
  WriteCameraYaml(path, camera);
  const Camera read = ReadCameraYaml(path);
  EXPECT_EQ(read.name, camera.name);
  EXPECT_EQ(read.width, camera.width);
  EXPECT_EQ(read.height, camera.height);
  EXPECT_EQ(read.K, camera.K);
  EXPECT_EQ(read.distortion, camera.distortion);
  EXPECT_EQ(read.R, camera.R);
  EXPECT_EQ(read.t, camera.t);
  // Nothing but the file itself is left in the folder (atomic write).
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(CameraYamlTest, ReadsOpenCvCalibrationOutputWithEightCoefficients) {
  const std::string path = WriteText("calib.yml", R"(%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 8
   dt: d
   data: [ -0.1, 0.01, 0.001, 0.002, 0.0001, 0., 0., 0. ]
rotation: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
translation: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 0., 0., 3000. ]
)");
  const Camera camera = ReadCameraYaml(path);
  EXPECT_EQ(camera.name, "");
  EXPECT_EQ(camera.K(0, 2), 320.0);
  EXPECT_EQ(camera.distortion[4], 0.0001);
  EXPECT_EQ(camera.t.z(), 3000.0);
}

// Every defect yields llctrack::Error naming the file.
TEST_F(CameraYamlTest, BadFilesAreRejectedWithTheirPath) {
  const std::string good_k =
      "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
      "   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]\n";
  const std::string good_dist =
      "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n"
      "   data: [ 0., 0., 0., 0., 0. ]\n";
  const std::string good_r =
      "rotation: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
      "   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]\n";
  const std::string good_t =
      "translation: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ 0., 0., 1. ]\n";
  const std::string header = "%YAML:1.0\n---\n";
  const std::string size = "image_width: 640\nimage_height: 480\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"missing_width.yaml", header + "image_height: 480\n" + good_k + good_dist + good_r + good_t},
      {"missing_k.yaml", header + size + good_dist + good_r + good_t},
      {"missing_translation.yaml", header + size + good_k + good_dist + good_r},
      {"malformed.yaml", header + "image_width: [640\n  image_height: : 480\n"},
      {"k_2x2.yaml", header + size +
                         "camera_matrix: !!opencv-matrix\n   rows: 2\n   cols: 2\n   dt: d\n"
                         "   data: [ 1., 0., 0., 1. ]\n" +
                         good_dist + good_r + good_t},
      {"k_scalar.yaml", header + size + "camera_matrix: 5\n" + good_dist + good_r + good_t},
      {"width_text.yaml",
       header + "image_width: wide\nimage_height: 480\n" + good_k + good_dist + good_r + good_t},
      {"zero_height.yaml",
       header + "image_width: 640\nimage_height: 0\n" + good_k + good_dist + good_r + good_t},
      {"reflection.yaml", header + size + good_k + good_dist +
                              "rotation: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                              "   data: [ 1., 0., 0., 0., 1., 0., 0., 0., -1. ]\n" +
                              good_t},
      {"eight_coefficients.yaml",
       header + size + good_k +
           "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 8\n   dt: d\n"
           "   data: [ 0., 0., 0., 0., 0., 0.3, 0., 0. ]\n" +
           good_r + good_t},
      {"empty.yaml", ""},
  };
  for (const auto& [name, text] : cases) {
    const std::string path = WriteText(name, text);
    try {
      ReadCameraYaml(path);
      ADD_FAILURE() << name << " was accepted";
    } catch (const Error& e) {
      const std::string message = e.what();
      // "path: problem", or "path:line: problem" for YAML syntax errors.
      EXPECT_EQ(message.rfind(path + ":", 0), 0u) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
  }
  const std::string missing = (dir_ / "nope.yaml").string();
  try {
    ReadCameraYaml(missing);
    ADD_FAILURE() << "missing file accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind(missing + ": ", 0), 0u) << e.what();
  }
}

TEST_F(CameraYamlTest, YamlSyntaxErrorNamesTheLine) {
  const std::string path =
      WriteText("syntax.yaml", "%YAML:1.0\n---\nimage_width: [640\n  image_height: : 480\n");
  try {
    ReadCameraYaml(path);
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    // Line 4, column 15: where the unclosed "[" flow sequence turns out to
    // run into the next key.
    EXPECT_EQ(std::string(e.what()).rfind(path + ":4:15: malformed YAML", 0), 0u) << e.what();
  }
}

// OpenCV's parser never returns on a NUL inside a block (a fuzzer find); the
// reader must refuse the byte, with its position, before OpenCV sees it.
TEST_F(CameraYamlTest, ControlCharacterIsRefusedWithItsPosition) {
  const std::string path =
      WriteText("nul.yaml", std::string("%YAML:1.0\n---\nimage_width: 640\nc\0\0\0"
                                        "1.0\n",
                                        39));
  try {
    ReadCameraYaml(path);
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), path + ":4:2: control character 0x00 is not allowed in YAML");
  }
}

TEST_F(CameraYamlTest, InvalidUtf8IsRefusedAndValidUtf8Accepted) {
  const std::string bad = WriteText("ff.yaml", "%YAML:1.0\n---\nname: \"cam\xff\"\n");
  try {
    ReadCameraYaml(bad);
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), bad + ":3:11: byte 0xff is not valid UTF-8");
  }
  // A name in UTF-8 (two 2-byte sequences) is fine.
  Camera camera = TestCamera();
  camera.name = "cam\xc3\xa9\xc3\xa9";
  const std::string good = (dir_ / "utf8.yaml").string();
  WriteCameraYaml(good, camera);
  EXPECT_EQ(ReadCameraYaml(good).name, camera.name);
}

TEST_F(CameraYamlTest, WritingToAMissingFolderFailsCleanly) {
  EXPECT_THROW(WriteCameraYaml((dir_ / "no" / "such" / "cam.yaml").string(), TestCamera()), Error);
  Camera bad = TestCamera();
  bad.K(0, 0) = -1.0;
  EXPECT_THROW(WriteCameraYaml((dir_ / "bad.yaml").string(), bad), Error);
  EXPECT_FALSE(fs::exists(dir_ / "bad.yaml"));
}

}  // namespace
}  // namespace llctrack
