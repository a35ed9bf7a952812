// End-to-end: `llctrack camera-import` on the PETS 2009 calibration.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "cli_fixture.h"
#include "llctrack/camera/camera.h"

namespace llctrack::testing {
namespace {

class CameraImportCli : public CliTest {};

TEST_F(CameraImportCli, WritesACameraWithTheGroundAndChecksBoxes) {
  const fs::path out = scratch_ / "camera.yaml";
  // Two boxes of person 15 from PETS2009-S2L1.xml (frames 0 and 1).
  const fs::path boxes = scratch_ / "boxes.xml";
  WriteText(boxes,
            "<dataset><frame number=\"0\"><objectlist><object id=\"15\">"
            "<box h=\"88.7021\" w=\"32.9129\" xc=\"274.4912\" yc=\"262.9999\"/></object>"
            "</objectlist></frame><frame number=\"1\"><objectlist><object id=\"15\">"
            "<box h=\"88.5046\" w=\"32.7742\" xc=\"279.0846\" yc=\"261.9036\"/></object>"
            "</objectlist></frame></dataset>\n");
  const CliResult run = RunCli("camera-import --tsai " + AssetPath("pets2009/View_001.xml") +
                                   " --out " + out.string() + " --check-boxes " + boxes.string(),
                               scratch_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const Camera camera = ReadCameraYaml(out.string());
  ASSERT_TRUE(camera.ground_plane.has_value());
  EXPECT_EQ(HorizontalGroundY(camera, out.string()), 0.0);
  EXPECT_NE(run.out.find("2 boxes"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("max 0.00"), std::string::npos) << run.out;
}

TEST_F(CameraImportCli, BadXmlIsOneLineAndWritesNothing) {
  const fs::path bad = scratch_ / "View_bad.xml";
  WriteText(bad, "<Camera name=\"x\"><Geometry width=\"768\"/>\n");
  const fs::path out = scratch_ / "camera.yaml";
  const CliResult run =
      RunCli("camera-import --tsai " + bad.string() + " --out " + out.string(), scratch_);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
  EXPECT_EQ(run.err.rfind("llctrack: error: " + bad.string() + ":2:", 0), 0u) << run.err;
  EXPECT_NE(run.err.find("malformed XML"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(CameraImportCli, OutputThatIsTheInputIsRefusedAndTheInputKept) {
  const fs::path tsai = scratch_ / "View_001.xml";
  fs::copy_file(AssetPath("pets2009/View_001.xml"), tsai);
  const std::string before = ReadText(tsai);
  const CliResult run =
      RunCli("camera-import --tsai " + tsai.string() + " --out " + tsai.string(), scratch_);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
  EXPECT_NE(run.err.find("--out " + tsai.string()), std::string::npos) << run.err;
  EXPECT_EQ(ReadText(tsai), before);
}

}  // namespace
}  // namespace llctrack::testing
