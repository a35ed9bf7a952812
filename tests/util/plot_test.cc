#include "llctrack/util/plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "llctrack/util/error.h"

namespace llctrack::plot {
namespace {

namespace fs = std::filesystem;

cv::Vec3b Bgr(Rgb c) { return cv::Vec3b(c.b, c.g, c.r); }

// True when some pixel within `radius` of `at` is within `tolerance` (per
// channel) of `color`: anti-aliasing blurs edges by a pixel or so.
bool HasColorNear(const cv::Mat& image, cv::Point2d at, Rgb color, int radius = 1,
                  int tolerance = 40) {
  const cv::Vec3b want = Bgr(color);
  for (int dy = -radius; dy <= radius; ++dy) {
    for (int dx = -radius; dx <= radius; ++dx) {
      const int x = static_cast<int>(std::lround(at.x)) + dx;
      const int y = static_cast<int>(std::lround(at.y)) + dy;
      if (x < 0 || y < 0 || x >= image.cols || y >= image.rows) continue;
      const cv::Vec3b got = image.at<cv::Vec3b>(y, x);
      bool close = true;
      for (int c = 0; c < 3; ++c) close &= std::abs(got[c] - want[c]) <= tolerance;
      if (close) return true;
    }
  }
  return false;
}

Eigen::VectorXd Values(std::initializer_list<double> values) {
  Eigen::VectorXd v(values.size());
  int i = 0;
  for (double x : values) v[i++] = x;
  return v;
}

TEST(NiceTicksTest, UnitIntervalHasStepsOfPointTwo) {
  const std::vector<double> ticks = NiceTicks(0.0, 1.0);
  ASSERT_EQ(ticks.size(), 6u);
  for (size_t i = 0; i < ticks.size(); ++i) EXPECT_NEAR(ticks[i], 0.2 * i, 1e-12);
}

TEST(NiceTicksTest, StepsAreOneTwoOrFiveTimesAPowerOfTenAndCoverTheRange) {
  std::mt19937_64 rng(3);
  // Ranges of widths 1e-6 .. 1e6, offset by up to 1000 widths from zero.
  std::uniform_real_distribution<double> offset(-1000, 1000);
  std::uniform_real_distribution<double> log_width(-6, 6);
  for (int trial = 0; trial < 500; ++trial) {
    const double width = std::pow(10.0, log_width(rng));
    const double low = offset(rng) * width;
    const double high = low + width;
    const std::vector<double> ticks = NiceTicks(low, high);
    ASSERT_GE(ticks.size(), 2u) << low << " " << high;
    ASSERT_LE(ticks.size(), 11u) << low << " " << high;
    const double step = ticks[1] - ticks[0];
    const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
    EXPECT_TRUE(std::abs(mantissa - 1) < 1e-6 || std::abs(mantissa - 2) < 1e-6 ||
                std::abs(mantissa - 5) < 1e-6)
        << "step " << step;
    const double slack = 1e-9 * step;
    EXPECT_GE(ticks.front(), low - slack);
    EXPECT_LT(ticks.front() - low, step + slack);
    EXPECT_LE(ticks.back(), high + slack);
    EXPECT_LT(high - ticks.back(), step + slack);
    for (size_t i = 1; i < ticks.size(); ++i)
      EXPECT_NEAR(ticks[i] - ticks[i - 1], step, 1e-6 * step);
  }
}

TEST(FormatTickTest, UsesTheDecimalsTheStepNeeds) {
  EXPECT_EQ(FormatTick(0.25, 0.05), "0.25");
  EXPECT_EQ(FormatTick(1500, 500), "1500");
  EXPECT_EQ(FormatTick(0.4, 0.2), "0.4");
  EXPECT_EQ(FormatTick(-3, 1), "-3");
  EXPECT_EQ(FormatTick(0.002, 0.001), "0.002");
}

TEST(AxesTest, FixedLimitsMapToThePlotAreaCorners) {
  Axes axes;
  axes.SetXLimits(-1, 3);
  axes.SetYLimits(10, 20);
  const AxesLayout layout = axes.Layout(cv::Rect(0, 0, 400, 300));
  const cv::Rect& area = layout.plot_area;
  const cv::Point2d bottom_left = layout.ToPixel(-1, 10);
  const cv::Point2d top_right = layout.ToPixel(3, 20);
  EXPECT_NEAR(bottom_left.x, area.x, 1e-9);
  EXPECT_NEAR(bottom_left.y, area.y + area.height - 1, 1e-9);
  EXPECT_NEAR(top_right.x, area.x + area.width - 1, 1e-9);
  EXPECT_NEAR(top_right.y, area.y, 1e-9);
}

TEST(AxesTest, AutomaticLimitsContainAllFiniteData) {
  Axes axes;
  axes.Scatter(Values({-5, 2, 7}), Values({100, -30, 4}), PaletteColor(0));
  axes.Line(Values({0, 1, std::numeric_limits<double>::quiet_NaN()}), Values({1, 2, 1e9}),
            PaletteColor(1));
  const AxesLayout layout = axes.Layout(cv::Rect(0, 0, 400, 300));
  EXPECT_LT(layout.x_min, -5);
  EXPECT_GT(layout.x_max, 7);
  EXPECT_LT(layout.y_min, -30);
  EXPECT_GT(layout.y_max, 100);
  EXPECT_LT(layout.y_max, 200) << "the NaN-paired 1e9 must not stretch the limits";
}

TEST(AxesTest, EqualAspectGivesEqualUnitsPerPixel) {
  Axes axes;
  axes.Scatter(Values({0, 10}), Values({0, 1}), PaletteColor(0));
  axes.SetEqualAspect(true);
  const AxesLayout layout = axes.Layout(cv::Rect(0, 0, 500, 400));
  const double x_per_px = (layout.x_max - layout.x_min) / layout.plot_area.width;
  const double y_per_px = (layout.y_max - layout.y_min) / layout.plot_area.height;
  EXPECT_NEAR(x_per_px, y_per_px, 1e-12);
  EXPECT_LE(layout.x_min, 0);
  EXPECT_GE(layout.x_max, 10);
}

TEST(AxesTest, ScatterDrawsEachPointAtItsPixel) {
  Figure figure(1, 1, 400, 300);
  Axes& axes = figure.panel(0, 0);
  axes.SetXLimits(0, 2);
  axes.SetYLimits(0, 4);
  axes.Scatter(Values({1.3}), Values({2.9}), PaletteColor(3), "", 3);
  const cv::Mat image = figure.Render();
  const AxesLayout layout = axes.Layout(figure.PanelRect(0, 0));
  EXPECT_TRUE(HasColorNear(image, layout.ToPixel(1.3, 2.9), PaletteColor(3), 0, 2));
  EXPECT_FALSE(HasColorNear(image, layout.ToPixel(0.5, 1.0), PaletteColor(3), 3));
}

TEST(AxesTest, LineBreaksAtNonFiniteValues) {
  Figure figure(1, 1, 400, 300);
  Axes& axes = figure.panel(0, 0);
  axes.SetXLimits(0, 3);
  axes.SetYLimits(0, 3);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  axes.Line(Values({0, 1, nan, 2, 3}), Values({0, 1, nan, 2, 3}), PaletteColor(2));
  const cv::Mat image = figure.Render();
  const AxesLayout layout = axes.Layout(figure.PanelRect(0, 0));
  EXPECT_TRUE(HasColorNear(image, layout.ToPixel(0.5, 0.5), PaletteColor(2)));
  EXPECT_TRUE(HasColorNear(image, layout.ToPixel(2.5, 2.5), PaletteColor(2)));
  EXPECT_FALSE(HasColorNear(image, layout.ToPixel(1.5, 1.5), PaletteColor(2), 3));
}

TEST(AxesTest, EllipseIsTheTwoSigmaContourInDataUnits) {
  Figure figure(1, 1, 500, 300);  // unequal pixel scales in x and y
  Axes& axes = figure.panel(0, 0);
  axes.SetXLimits(-5, 5);
  axes.SetYLimits(-3, 3);
  Eigen::Matrix2d covariance;
  covariance << 4, 0, 0, 1;  // sigma 2 along x, 1 along y
  axes.Ellipse(Eigen::Vector2d(0, 0), covariance, 2.0, PaletteColor(4));
  const cv::Mat image = figure.Render();
  const AxesLayout layout = axes.Layout(figure.PanelRect(0, 0));
  EXPECT_TRUE(HasColorNear(image, layout.ToPixel(4, 0), PaletteColor(4)));
  EXPECT_TRUE(HasColorNear(image, layout.ToPixel(-4, 0), PaletteColor(4)));
  EXPECT_TRUE(HasColorNear(image, layout.ToPixel(0, 2), PaletteColor(4)));
  EXPECT_TRUE(
      HasColorNear(image, layout.ToPixel(4 * std::cos(1.0), 2 * std::sin(1.0)), PaletteColor(4)));
  EXPECT_FALSE(HasColorNear(image, layout.ToPixel(3, 0), PaletteColor(4), 2));
  EXPECT_FALSE(HasColorNear(image, layout.ToPixel(0, 0), PaletteColor(4), 2));
}

TEST(AxesTest, LegendListsOnlyLabelledItems) {
  Figure unlabelled(1, 1, 400, 300), labelled(1, 1, 400, 300);
  for (Figure* figure : {&unlabelled, &labelled}) {
    Axes& axes = figure->panel(0, 0);
    axes.SetXLimits(0, 1);
    axes.SetYLimits(0, 1);
    axes.Line(Values({0, 0.2}), Values({0, 0.1}), PaletteColor(5),
              figure == &labelled ? "method A" : "");
  }
  const AxesLayout layout = labelled.panel(0, 0).Layout(labelled.PanelRect(0, 0));
  // The legend sits in the top-right corner of the plot area.
  const cv::Rect corner(layout.plot_area.x + layout.plot_area.width - 150, layout.plot_area.y, 150,
                        40);
  auto has_swatch = [&](const cv::Mat& image) {
    for (int y = corner.y; y < corner.y + corner.height; ++y)
      for (int x = corner.x; x < corner.x + corner.width; ++x)
        if (HasColorNear(image, cv::Point2d(x, y), PaletteColor(5), 0, 10)) return true;
    return false;
  };
  EXPECT_TRUE(has_swatch(labelled.Render()));
  EXPECT_FALSE(has_swatch(unlabelled.Render()));
}

TEST(FigureTest, PanelsTileTheImageBelowTheTitle) {
  Figure figure(2, 3, 200, 150);
  EXPECT_EQ(figure.Render().size(), cv::Size(600, 300));
  figure.SetTitle("title");
  const cv::Mat image = figure.Render();
  EXPECT_EQ(image.type(), CV_8UC3);
  EXPECT_GT(image.rows, 300);
  const cv::Rect last = figure.PanelRect(1, 2);
  EXPECT_EQ(last.x + last.width, image.cols);
  EXPECT_EQ(last.y + last.height, image.rows);
  EXPECT_EQ(figure.PanelRect(0, 1).x, 200);
}

TEST(FigureTest, UnusedPanelsStayWhite) {
  Figure figure(1, 2, 200, 160);
  figure.panel(0, 0).Line(Values({0, 1}), Values({0, 1}), PaletteColor(0));
  const cv::Mat image = figure.Render();
  const cv::Mat unused = image(figure.PanelRect(0, 1));
  EXPECT_EQ(cv::countNonZero(unused.reshape(1) != 255), 0) << "no axes drawn in the empty cell";
  const cv::Mat used = image(figure.PanelRect(0, 0));
  EXPECT_GT(cv::countNonZero(used.reshape(1) != 255), 0);
}

TEST(FigureTest, SavePngWritesTheRenderedImageAtomically) {
  const fs::path folder =
      fs::temp_directory_path() / ("llctrack_plot_test_" + std::to_string(::getpid()));
  fs::create_directories(folder);
  Figure figure(1, 2, 240, 200);
  figure.SetTitle("two panels");
  figure.panel(0, 0).Scatter(Values({0, 1, 2}), Values({2, 1, 0}), PaletteColor(0), "points");
  figure.panel(0, 1).Line(Values({0, 1, 2}), Values({0, 1, 4}), PaletteColor(1), "curve");
  figure.panel(0, 1).SetXLabel("frame");
  figure.panel(0, 1).SetYLabel("error (mm)");
  const fs::path path = folder / "figure.png";
  figure.SavePng(path);
  const cv::Mat read = cv::imread(path.string(), cv::IMREAD_COLOR);
  const cv::Mat rendered = figure.Render();
  ASSERT_FALSE(read.empty());
  EXPECT_EQ(cv::norm(read, rendered, cv::NORM_INF), 0.0) << "PNG is lossless";
  int entries = 0;
  for (const auto& entry : fs::directory_iterator(folder)) {
    (void)entry;
    ++entries;
  }
  EXPECT_EQ(entries, 1) << "no temporary file left behind";
  fs::remove_all(folder);
}

TEST(FigureTest, SavePngIntoAMissingFolderThrowsNamingThePath) {
  Figure figure(1, 1);
  const std::string path = "/nonexistent_llctrack_folder/figure.png";
  try {
    figure.SavePng(path);
    FAIL() << "expected llctrack::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(PaletteTest, TenDistinctColoursThatRepeat) {
  for (int i = 0; i < 10; ++i) {
    for (int j = i + 1; j < 10; ++j) {
      const Rgb a = PaletteColor(i), b = PaletteColor(j);
      EXPECT_FALSE(a.r == b.r && a.g == b.g && a.b == b.b) << i << " " << j;
    }
    EXPECT_EQ(PaletteColor(i).r, PaletteColor(i + 10).r);
    EXPECT_EQ(PaletteColor(-1).g, PaletteColor(9).g);
  }
}

}  // namespace
}  // namespace llctrack::plot
