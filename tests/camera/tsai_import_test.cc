#include "llctrack/camera/tsai_import.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <string>

#include "llctrack/camera/camera.h"
#include "llctrack/util/error.h"
#include "test_paths.h"

namespace llctrack {
namespace {

using testing::AssetPath;

std::string TempPath(const std::string& name) {
  static const testing::ProcessScratch scratch("llctrack_tsai_import_test");
  return scratch.File(name);
}

const std::string kPetsXml = "pets2009/View_001.xml";

std::string ReadAll(const std::string& path) {
  std::ifstream file(path);
  return std::string((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
}

// The PETS file with `from` replaced by `to`, written to a scratch file.
std::string EditedPetsXml(const std::string& name, const std::string& from, const std::string& to) {
  std::string text = from.empty() ? to : ReadAll(AssetPath(kPetsXml));
  const size_t at = from.empty() ? 0 : text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (!from.empty() && at != std::string::npos) text.replace(at, from.size(), to);
  const std::string path = TempPath(name);
  std::ofstream(path) << text;
  return path;
}

// The message of the llctrack::Error that reading `path` throws.
std::string ReadError(const std::string& path) {
  try {
    ReadTsaiXml(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

struct ReferencePoint {
  Eigen::Vector2d pixel;
  Eigen::Vector3d tsai_world_mm;
};

// From tests/camera/tsai_reference_points.py: Tsai's published equations
// evaluated in plain Python, independently of the importer. Ground points
// (Z = 0) seen at chosen pixels, and the points 1700 mm above them with
// their pixels.
const ReferencePoint kReferencePoints[] = {
    {{100.0, 450.0}, {-18002.789239, -7472.553169, 0.0}},
    {{86.926626, 340.069097}, {-18002.789239, -7472.553169, 1700.0}},
    {{384.0, 288.0}, {-9330.679646, -6963.815130, 0.0}},
    {{380.811064, 206.568526}, {-9330.679646, -6963.815130, 1700.0}},
    {{700.0, 200.0}, {802.294840, -10345.398549, 0.0}},
    {{701.966470, 134.808286}, {802.294840, -10345.398549, 1700.0}},
    {{20.0, 560.0}, {-20857.416066, -8936.638408, 0.0}},
    {{0.404067, 431.526554}, {-20857.416066, -8936.638408, 1700.0}},
    {{600.0, 520.0}, {-16501.325015, -14606.793663, 0.0}},
    {{603.476565, 391.493756}, {-16501.325015, -14606.793663, 1700.0}},
};

TEST(TsaiImportTest, ReadsThePetsFile) {
  const TsaiCamera tsai = ReadTsaiXml(AssetPath(kPetsXml));
  EXPECT_EQ(tsai.name, "View_001");
  EXPECT_EQ(tsai.width, 768);
  EXPECT_EQ(tsai.height, 576);
  EXPECT_DOUBLE_EQ(tsai.focal_mm, 5.5549183034);
  EXPECT_DOUBLE_EQ(tsai.kappa1_per_mm2, 5.1113043639e-03);
  EXPECT_NEAR(tsai.DpxMm(), 5.1273271277e-03, 1e-12);
  EXPECT_DOUBLE_EQ(tsai.translation_mm.z(), 3.5469298547e+04);
  EXPECT_DOUBLE_EQ(tsai.rotation_rad.y(), -8.9337703748e-01);
}

TEST(TsaiImportTest, TsaisOwnModelReproducesTheReferencePoints) {
  const TsaiCamera tsai = ReadTsaiXml(AssetPath(kPetsXml));
  for (const ReferencePoint& point : kReferencePoints) {
    EXPECT_LT((tsai.Project(point.tsai_world_mm) - point.pixel).norm(), 1e-4)
        << point.pixel.transpose();
  }
}

TEST(TsaiImportTest, ImportedCameraProjectsTheReferencePointsToSubPixel) {
  const std::string path = AssetPath(kPetsXml);
  const Camera camera = CameraFromTsai(ReadTsaiXml(path), path);
  for (const ReferencePoint& point : kReferencePoints) {
    const Eigen::Vector3d world = WorldFromTsaiWorld() * point.tsai_world_mm;
    EXPECT_LT((camera.Project(world) - point.pixel).norm(), 0.05) << point.pixel.transpose();
  }
}

TEST(TsaiImportTest, GroundIsYZeroAndTheCameraLooksDownOnIt) {
  const std::string path = AssetPath(kPetsXml);
  const Camera camera = CameraFromTsai(ReadTsaiXml(path), path);
  ASSERT_TRUE(camera.ground_plane.has_value());
  EXPECT_EQ(*camera.ground_plane, Eigen::Vector4d(0.0, 1.0, 0.0, 0.0));
  EXPECT_EQ(HorizontalGroundY(camera, path), 0.0);
  // The ground point under a reference pixel is the Tsai ground point, in our world.
  for (const ReferencePoint& point : kReferencePoints) {
    if (point.tsai_world_mm.z() != 0.0) continue;
    const std::optional<Eigen::Vector3d> ground = GroundPointAtPixel(camera, point.pixel);
    ASSERT_TRUE(ground.has_value());
    EXPECT_LT((*ground - WorldFromTsaiWorld() * point.tsai_world_mm).norm(), 5.0);
  }
  EXPECT_NEAR(camera.CenterInWorld().y(), 7065.66, 0.1);
}

TEST(TsaiImportTest, GroundPointAtPixelMeetsThePlaneInFrontOnly) {
  // Eye 1.5 m up looking level along +Z: pixels above the centre row see sky.
  Camera camera = LookAtCamera({0.0, 1500.0, 0.0}, {0.0, 1500.0, 5000.0}, 640, 480, 60.0);
  EXPECT_FALSE(GroundPointAtPixel(camera, Eigen::Vector2d(320.0, 400.0)).has_value());
  camera.ground_plane = Eigen::Vector4d(0.0, 1.0, 0.0, 0.0);
  EXPECT_FALSE(GroundPointAtPixel(camera, Eigen::Vector2d(320.0, 100.0)).has_value());
  const std::optional<Eigen::Vector3d> ground =
      GroundPointAtPixel(camera, Eigen::Vector2d(319.5, 400.0));
  ASSERT_TRUE(ground.has_value());
  // Similar triangles: depth / 1500 = f / (400 - cy).
  const double depth = 1500.0 * camera.K(1, 1) / (400.0 - camera.K(1, 2));
  EXPECT_LT((*ground - Eigen::Vector3d(0.0, 0.0, depth)).norm(), 1e-6);
}

TEST(TsaiImportTest, WorldMapIsARotationTakingZUpToYUp) {
  const Eigen::Matrix3d world_from_tsai = WorldFromTsaiWorld();
  EXPECT_NEAR(world_from_tsai.determinant(), 1.0, 1e-15);
  EXPECT_EQ(world_from_tsai * Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY());
}

TEST(TsaiImportTest, DistortionFitResidualIsSmallOverTheWholeImage) {
  const std::string path = AssetPath(kPetsXml);
  const TsaiCamera tsai = ReadTsaiXml(path);
  TsaiImportSummary summary;
  const Camera camera = CameraFromTsai(tsai, path, {}, &summary);
  EXPECT_EQ(summary.fit_samples, 192 * 144);
  EXPECT_LT(summary.fit_max_px, 0.05);
  EXPECT_LE(summary.fit_rms_px, summary.fit_max_px);
  // Off the fit's grid: random pixels, Tsai's undistorted point (closed form)
  // against the camera's own inverse, and back again.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 767.0), v(0.0, 575.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d pixel(u(rng), v(rng));
    const Eigen::Vector2d sensor = tsai.UndistortedSensorMm(pixel) / tsai.focal_mm;
    const Eigen::Vector2d undistorted_px(camera.K(0, 0) * sensor.x() + camera.K(0, 2),
                                         camera.K(1, 1) * sensor.y() + camera.K(1, 2));
    EXPECT_LT((camera.Undistort(pixel) - undistorted_px).norm(), 0.05) << pixel.transpose();
    const Eigen::Vector3d cam(sensor.x(), sensor.y(), 1.0);
    const Eigen::Vector3d world = camera.R.transpose() * (5000.0 * cam - camera.t);
    EXPECT_LT((camera.Project(world) - pixel).norm(), 0.05) << pixel.transpose();
  }
}

TEST(TsaiImportTest, NoDistortionFitsToZero) {
  const std::string path =
      EditedPetsXml("no_kappa.xml", "kappa1=\"5.1113043639e-03\"", "kappa1=\"0\"");
  TsaiImportSummary summary;
  const Camera camera = CameraFromTsai(ReadTsaiXml(path), path, {}, &summary);
  EXPECT_LT(camera.distortion.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(summary.fit_max_px, 1e-9);
}

TEST(TsaiImportTest, RoundTripThroughYamlKeepsTheCameraAndGround) {
  const std::string path = AssetPath(kPetsXml);
  const Camera camera = CameraFromTsai(ReadTsaiXml(path), path);
  const std::string yaml = TempPath("pets.yaml");
  WriteCameraYaml(yaml, camera);
  const Camera back = ReadCameraYaml(yaml);
  EXPECT_EQ(back.name, camera.name);
  EXPECT_EQ(back.K, camera.K);
  EXPECT_EQ(back.distortion, camera.distortion);
  EXPECT_EQ(back.R, camera.R);
  EXPECT_EQ(back.t, camera.t);
  ASSERT_TRUE(back.ground_plane.has_value());
  EXPECT_EQ(*back.ground_plane, *camera.ground_plane);
  for (const ReferencePoint& point : kReferencePoints) {
    const Eigen::Vector3d world = WorldFromTsaiWorld() * point.tsai_world_mm;
    EXPECT_EQ(back.Project(world), camera.Project(world));
  }
}

TEST(TsaiImportTest, FilesWithoutAGroundPlaneStayValid) {
  Camera camera = CameraFromTsai(ReadTsaiXml(AssetPath(kPetsXml)), "pets");
  camera.ground_plane.reset();
  const std::string yaml = TempPath("no_ground.yaml");
  WriteCameraYaml(yaml, camera);
  EXPECT_EQ(ReadAll(yaml).find("ground_plane"), std::string::npos);
  const Camera back = ReadCameraYaml(yaml);
  EXPECT_FALSE(back.ground_plane.has_value());
  EXPECT_FALSE(HorizontalGroundY(back, yaml).has_value());
}

TEST(TsaiImportTest, BadGroundPlanesAreRejected) {
  Camera camera = CameraFromTsai(ReadTsaiXml(AssetPath(kPetsXml)), "pets");
  camera.ground_plane = Eigen::Vector4d(0.0, 2.0, 0.0, 0.0);
  EXPECT_THROW(camera.Validate("cam.yaml"), Error);
  camera.ground_plane = Eigen::Vector4d(0.0, 0.0, 1.0, 0.0);
  camera.Validate("cam.yaml");
  try {
    HorizontalGroundY(camera, "cam.yaml");
    ADD_FAILURE() << "a vertical ground was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("cam.yaml: ground_plane normal", 0), 0u) << e.what();
  }
  camera.ground_plane = Eigen::Vector4d(0.0, 1.0, 0.0, 25.0);
  EXPECT_EQ(HorizontalGroundY(camera, "cam.yaml"), -25.0);
}

TEST(TsaiImportTest, BadXmlGivesOneLineNamingFileAndProblem) {
  struct Case {
    std::string name, from, to, problem;
  };
  const Case cases[] = {
      {"unclosed.xml", " </Camera>", "", "malformed XML"},
      {"no_kappa.xml", "kappa1=\"5.1113043639e-03\"", "", "needs attribute 'kappa1'"},
      {"bad_focal.xml", "focal=\"5.5549183034e+00\"", "focal=\"5.5mm\"",
       "attribute 'focal' is not a finite number"},
      {"neg_focal.xml", "focal=\"5.5549183034e+00\"", "focal=\"-5.5\"",
       "attribute 'focal' must be positive"},
      {"bad_width.xml", "width=\"768\"", "width=\"76.8\"", "'width' must be a positive integer"},
      {"bad_dpx.xml", "dpx=\"5.1273271277e-03\"", "dpx=\"5.2e-03\"", "'dpx'"},
      {"no_extrinsic.xml", "<Extrinsic", "<Other", "missing element <Extrinsic>"},
      {"wrong_root.xml", "", "<Lens focal=\"5\"/>\n", "expected <Camera>"},
  };
  for (const Case& c : cases) {
    const std::string path = EditedPetsXml(c.name, c.from, c.to);
    const std::string message = ReadError(path);
    EXPECT_EQ(message.rfind(path + ":", 0), 0u) << message;
    EXPECT_NE(message.find(c.problem), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
  const std::string missing = TempPath("missing.xml");
  EXPECT_EQ(ReadError(missing), missing + ": no such XML file");
}

TEST(TsaiImportTest, ACameraBelowTheGroundIsRejected) {
  TsaiCamera tsai = ReadTsaiXml(AssetPath(kPetsXml));
  // The same orientation with the centre mirrored below Z = 0.
  Eigen::Vector3d center = -tsai.Rotation().transpose() * tsai.translation_mm;
  center.z() = -center.z();
  tsai.translation_mm = -tsai.Rotation() * center;
  try {
    CameraFromTsai(tsai, "below.xml");
    ADD_FAILURE() << "a camera under the ground was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("below.xml: the camera centre is at Z = -7065"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace llctrack
