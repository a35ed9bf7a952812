#include "llctrack/eval/marker_error.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "llctrack/eval/marker_table.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

MarkerTable MakeTable(int frames, double shift_x) {
  MarkerTable table;
  table.marker_names = {"pelvis", "head", "lknee"};
  for (int f = 0; f < frames; ++f)
    table.AddFrame(f, {Eigen::Vector3d(f + shift_x, 900, 0), Eigen::Vector3d(f, 1700 + shift_x, 5),
                       Eigen::Vector3d(100, 500, f)});
  return table;
}

TEST(MarkerErrorTest, MeanDistanceOverMarkersPerFrame) {
  const MarkerTable truth = MakeTable(4, 0.0);
  MarkerTable estimate = MakeTable(4, 0.0);
  // Frame 2: pelvis 30 mm off, head 60 mm off -> mean over 3 markers = 30 mm.
  estimate.positions[2][0].x() += 30.0;
  estimate.positions[2][1] += Eigen::Vector3d(0, 36, 48);  // |(0,36,48)| = 60
  const MarkerErrorSummary s = CompareMarkers(truth, estimate);
  ASSERT_EQ(s.frames, 4);
  EXPECT_DOUBLE_EQ(s.per_frame_mm[0], 0.0);
  EXPECT_NEAR(s.per_frame_mm[2], 30.0, 1e-9);
  EXPECT_NEAR(s.mean_mm, 7.5, 1e-9);
  EXPECT_NEAR(s.max_mm, 30.0, 1e-9);
  EXPECT_EQ(s.frames_over_100mm, 0);
}

TEST(MarkerErrorTest, MarkerOrderDoesNotMatter) {
  const MarkerTable truth = MakeTable(3, 0.0);
  MarkerTable estimate = MakeTable(3, 10.0);
  std::swap(estimate.marker_names[0], estimate.marker_names[2]);
  for (auto& frame : estimate.positions) std::swap(frame[0], frame[2]);
  const MarkerErrorSummary s = CompareMarkers(truth, estimate);
  EXPECT_NEAR(s.per_frame_mm[1], 20.0 / 3.0, 1e-9);
}

TEST(MarkerErrorTest, QuantilesMatchHandComputedValues) {
  const MarkerErrorSummary s = SummarizeErrors({10, 250, 20, 30, 120});
  EXPECT_DOUBLE_EQ(s.median_mm, 30.0);
  EXPECT_DOUBLE_EQ(s.p90_mm, 120.0 + 0.6 * 130.0);  // position 3.6 between 120 and 250
  EXPECT_EQ(s.frames_over_100mm, 2);
  EXPECT_EQ(s.frames_over_200mm, 1);
}

TEST(MarkerErrorTest, MismatchedFramesOrMarkersAreUserErrors) {
  const MarkerTable truth = MakeTable(4, 0.0);
  EXPECT_THROW(CompareMarkers(truth, MakeTable(3, 0.0)), Error);
  MarkerTable renamed = MakeTable(4, 0.0);
  renamed.marker_names[1] = "nose";
  try {
    CompareMarkers(truth, renamed, "t.csv", "e.csv");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("e.csv"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("head"), std::string::npos);
  }
}

TEST(KeepSharedFramesTest, ScoresTheFramesBothHaveByNumber) {
  // The truth covers frames 0..9; a track started at frame 6 covers 6..11.
  const MarkerTable truth = MakeTable(10, 0.0);
  MarkerTable late;
  late.marker_names = truth.marker_names;
  for (int f = 6; f < 12; ++f) {
    std::vector<Eigen::Vector3d> markers = f < 10 ? truth.positions[f] : truth.positions[0];
    markers[0].x() += 3.0 * f;  // frame f's pelvis 3f mm off: a per-frame error of f mm
    late.AddFrame(f, markers);
  }
  const SharedFrames shared = KeepSharedFrames(truth, late);
  EXPECT_EQ(shared.truth.frames, (std::vector<int>{6, 7, 8, 9}));
  EXPECT_EQ(shared.estimate.frames, shared.truth.frames);
  const MarkerErrorSummary s = CompareMarkers(shared.truth, shared.estimate);
  ASSERT_EQ(s.frames, 4);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(s.per_frame_mm[k], 6.0 + k, 1e-9);
  EXPECT_NEAR(s.mean_mm, 7.5, 1e-9);
}

TEST(KeepSharedFramesTest, GapsOnEitherSideAreSkipped) {
  MarkerTable truth, estimate;
  truth.marker_names = estimate.marker_names = {"pelvis"};
  for (int f : {0, 2, 3, 5, 8}) truth.AddFrame(f, {Eigen::Vector3d(f, 0, 0)});
  for (int f : {1, 2, 5, 6, 8, 9}) estimate.AddFrame(f, {Eigen::Vector3d(f, 0, 1)});
  const SharedFrames shared = KeepSharedFrames(truth, estimate);
  EXPECT_EQ(shared.truth.frames, (std::vector<int>{2, 5, 8}));
  EXPECT_EQ(shared.estimate.positions[1][0], Eigen::Vector3d(5, 0, 1));
  EXPECT_EQ(shared.truth.positions[2][0], Eigen::Vector3d(8, 0, 0));
}

TEST(KeepSharedFramesTest, NoSharedFrameIsAUserErrorNamingBothRanges) {
  const MarkerTable truth = MakeTable(4, 0.0);
  MarkerTable later;
  later.marker_names = truth.marker_names;
  for (int f = 10; f < 13; ++f) later.AddFrame(f, truth.positions[0]);
  try {
    KeepSharedFrames(truth, later, "t.csv", "e.csv");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "e.csv: shares no frame number with t.csv (3 frames, 10..12; the truth has 4 "
              "frames, 0..3)");
  }
}

class MarkerCsvTest : public ::testing::Test {
 protected:
  std::filesystem::path dir_ =
      std::filesystem::temp_directory_path() /
      ("llctrack_marker_csv_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
       ::testing::UnitTest::GetInstance()->current_test_info()->name());
  void SetUp() override { std::filesystem::create_directories(dir_); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
};

TEST_F(MarkerCsvTest, RoundTripKeepsMicrometres) {
  MarkerTable table = MakeTable(3, 0.1234);
  const std::string path = (dir_ / "m.csv").string();
  WriteMarkerCsv(path, table);
  const MarkerTable back = ReadMarkerCsv(path);
  ASSERT_EQ(back.marker_names, table.marker_names);
  ASSERT_EQ(back.frames, table.frames);
  for (int f = 0; f < 3; ++f)
    for (int m = 0; m < 3; ++m)
      EXPECT_LT((back.positions[f][m] - table.positions[f][m]).norm(), 1e-3);
  EXPECT_EQ(MarkerCsvText(back), MarkerCsvText(table));
}

TEST_F(MarkerCsvTest, BadRowsNameFileLineAndColumn) {
  const std::string header = "frame,marker,x_mm,y_mm,z_mm\n";
  struct Case {
    std::string text, expected;
  } cases[] = {
      {"frame,x\n", ":1:"},
      {header + "0,pelvis,1,2,3\n0,head,1,abc,3\n", ":3:4:"},
      {header + "0,pelvis,1,2,nan\n", ":2:5:"},
      {header + "0,pelvis,1,2\n", ":2:"},
      {header + "1,pelvis,1,2,3\n0,pelvis,1,2,3\n", "out of order"},
      {header + "0,pelvis,1,2,3\n1,head,1,2,3\n", "same markers"},
      {header, "no marker rows"},
  };
  for (const Case& c : cases) {
    const std::string path = Write("bad.csv", c.text);
    try {
      ReadMarkerCsv(path);
      ADD_FAILURE() << "accepted: " << c.text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.expected), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(ReadMarkerCsv((dir_ / "missing.csv").string()), Error);
}

}  // namespace
}  // namespace llctrack
