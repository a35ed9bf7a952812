#include "llctrack/eval/person_boxes.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "llctrack/util/error.h"
#include "test_paths.h"

namespace llctrack {
namespace {

std::string TempPath(const std::string& name) {
  static const testing::ProcessScratch scratch("llctrack_person_boxes_test");
  return scratch.File(name);
}

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = TempPath(name);
  std::ofstream(path) << text;
  return path;
}

std::string BoxFile(const std::string& frames) {
  return "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<dataset>\n" + frames + "</dataset>\n";
}

std::string Frame(int number, const std::string& objects) {
  return "<frame number=\"" + std::to_string(number) + "\"><objectlist>\n" + objects +
         "</objectlist></frame>\n";
}

std::string Object(int id, double xc, double yc, double w, double h) {
  return "<object id=\"" + std::to_string(id) + "\"><box h=\"" + std::to_string(h) + "\" w=\"" +
         std::to_string(w) + "\" xc=\"" + std::to_string(xc) + "\" yc=\"" + std::to_string(yc) +
         "\"/></object>\n";
}

// A camera 7 m up, 20 m back, pitched down 20 degrees, ground y = 0.
Camera GroundCamera() {
  Camera camera = LookAtCamera({0.0, 7000.0, -20000.0}, {0.0, 0.0, 0.0}, 768, 576, 60.0);
  camera.distortion << -0.15, 0.02, 0.0, 0.0, -0.001;
  camera.ground_plane = Eigen::Vector4d(0.0, 1.0, 0.0, 0.0);
  return camera;
}

TEST(PersonBoxesTest, ReadsFramesIdsAndBoxes) {
  const std::string path =
      Write("boxes.xml", BoxFile(Frame(0, Object(9, 514.5, 195.25, 31.0, 75.0) +
                                              Object(15, 274.0, 263.0, 33.0, 88.5)) +
                                 Frame(1, Object(9, 512.5, 195.75, 31.0, 75.0))));
  const std::vector<PersonBox> boxes = ReadPersonBoxes(path);
  ASSERT_EQ(boxes.size(), 3u);
  EXPECT_EQ(boxes[1].frame, 0);
  EXPECT_EQ(boxes[1].person, 15);
  EXPECT_DOUBLE_EQ(boxes[1].center_x_px, 274.0);
  EXPECT_DOUBLE_EQ(boxes[1].height_px, 88.5);
  EXPECT_EQ(boxes[2].frame, 1);
  EXPECT_DOUBLE_EQ(boxes[2].center_y_px, 195.75);
}

TEST(PersonBoxesTest, BadFilesNameFileAndLine) {
  const auto message = [](const std::string& path) -> std::string {
    try {
      ReadPersonBoxes(path);
    } catch (const Error& e) {
      return e.what();
    }
    return "(no error)";
  };
  const std::string no_height =
      Write("no_h.xml",
            BoxFile(Frame(0, "<object id=\"3\"><box w=\"3\" xc=\"1\" yc=\"2\"/></object>\n")));
  EXPECT_EQ(message(no_height), no_height + ":4: <box> needs attribute 'h'");
  const std::string fractional =
      Write("frac.xml", BoxFile("<frame number=\"1.5\"><objectlist>" + Object(9, 1, 2, 3, 4) +
                                "</objectlist></frame>\n"));
  EXPECT_NE(message(fractional).find("'number' must be an integer"), std::string::npos)
      << message(fractional);
  const std::string flat = Write("flat.xml", BoxFile(Frame(0, Object(9, 1, 2, 3, 0))));
  EXPECT_NE(message(flat).find("positive w and h"), std::string::npos) << message(flat);
  const std::string loose =
      Write("loose.xml", BoxFile("<box h=\"1\" w=\"1\" xc=\"1\" yc=\"1\"/>\n"));
  EXPECT_EQ(message(loose), loose + ":3: <box> outside <frame><object>");
  const std::string broken = Write("broken.xml", "<dataset><frame>\n");
  EXPECT_EQ(message(broken).rfind(broken + ":2:", 0), 0u) << message(broken);
  EXPECT_NE(message(broken).find("malformed XML"), std::string::npos);
}

// Boxes drawn from the camera itself (the projected head-to-foot extent of a
// 1.7 m vertical segment): the check finds no error at 1.7 m and a ratio
// near 1.5 / 1.7 at 1.5 m.
TEST(PersonBoxesTest, HeightCheckAgreesWithBoxesDrawnFromTheCamera) {
  const Camera camera = GroundCamera();
  std::vector<PersonBox> boxes;
  for (int i = 0; i < 12; ++i) {
    const Eigen::Vector3d foot(-6000.0 + 1000.0 * i, 0.0, -5000.0 + 1500.0 * (i % 5));
    const Eigen::Vector2d foot_px = camera.Project(foot);
    const Eigen::Vector2d head_px = camera.Project(foot + Eigen::Vector3d(0.0, 1700.0, 0.0));
    PersonBox box;
    box.frame = i;
    box.person = 1;
    box.height_px = (foot_px - head_px).norm();
    box.width_px = 0.4 * box.height_px;
    box.center_x_px = foot_px.x();
    box.center_y_px = foot_px.y() - 0.5 * box.height_px;
    boxes.push_back(box);
  }
  const BoxHeightCheck same = CheckBoxHeights(camera, boxes, 1700.0);
  EXPECT_EQ(same.boxes, 12);
  EXPECT_LT(same.mean_abs_error_px, 1e-3);
  const BoxHeightCheck shorter = CheckBoxHeights(camera, boxes, 1500.0);
  EXPECT_NEAR(shorter.median_ratio, 1500.0 / 1700.0, 0.02);
  EXPECT_LT(shorter.median_error_px, -5.0);

  Camera no_ground = camera;
  no_ground.ground_plane.reset();
  EXPECT_THROW(CheckBoxHeights(no_ground, boxes, 1700.0), Error);
}

}  // namespace
}  // namespace llctrack
