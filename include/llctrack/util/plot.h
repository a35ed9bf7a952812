// Small plotting helper drawn with OpenCV: scatter plots with a colour per
// group, line plots with a legend, 2-sigma ellipses, axes with "nice" ticks
// and labels, several panels in one figure, saved as PNG atomically.
//
// Data coordinates are plain doubles; an Axes collects what to draw and maps
// data to pixels only when the figure is rendered, so limits follow the data
// unless set explicitly. Non-finite values are skipped (scatter) or break a
// line into pieces (lines), so "lost" frames can be passed as NaN.
//
//   plot::Figure figure(1, 2);                      // one row, two panels
//   figure.SetTitle("Latent space");
//   plot::Axes& left = figure.panel(0, 0);
//   left.Scatter(x, y, plot::PaletteColor(0), "cluster 0");
//   left.Ellipse(mean, covariance, 2.0, plot::PaletteColor(0));
//   figure.panel(0, 1).Line(frames, error_mm, plot::PaletteColor(1), "MHT");
//   figure.SavePng("latent.png");
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace llctrack::plot {

struct Rgb {
  unsigned char r = 0, g = 0, b = 0;
};

// A categorical palette of 10 well-separated colours (matplotlib's "tab10"),
// repeating for index >= 10; negative indices are taken modulo 10 as well.
Rgb PaletteColor(int index);

// Tick positions at 1, 2 or 5 times a power of ten (Heckbert, "Nice numbers
// for graph labels", Graphics Gems 1990) inside [low, high], about
// `target_count` of them. Requires low < high, both finite.
std::vector<double> NiceTicks(double low, double high, int target_count = 5);

// A tick label with as many decimals as the tick spacing `step` needs
// (e.g. 0.25 with step 0.05 -> "0.25", 1500 with step 500 -> "1500").
std::string FormatTick(double value, double step);

// Pixel geometry of one rendered Axes: data (x, y) -> pixel (column, row).
struct AxesLayout {
  cv::Rect plot_area;  // the data rectangle inside the panel, in image pixels
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;

  cv::Point2d ToPixel(double x, double y) const;
};

class Axes {
 public:
  void SetTitle(std::string title) { title_ = std::move(title); }
  void SetXLabel(std::string label) { x_label_ = std::move(label); }
  void SetYLabel(std::string label) { y_label_ = std::move(label); }
  // Fixed limits (low < high); otherwise they cover all data plus a margin of
  // 0.04 times their range on each side.
  void SetXLimits(double low, double high);
  void SetYLimits(double low, double high);
  // One data unit is as long on screen in x as in y (for geometric data such
  // as a latent space); the shorter range is widened about its centre.
  void SetEqualAspect(bool equal) { equal_aspect_ = equal; }
  void SetLegend(bool show) { show_legend_ = show; }

  // Filled dots of `radius_px` at (x[i], y[i]); x and y have equal sizes.
  // A non-empty label adds a legend entry.
  void Scatter(const Eigen::VectorXd& x, const Eigen::VectorXd& y, Rgb color,
               const std::string& label = "", int radius_px = 2);
  // A polyline through (x[i], y[i]) in order, broken at non-finite values.
  void Line(const Eigen::VectorXd& x, const Eigen::VectorXd& y, Rgb color,
            const std::string& label = "", int thickness_px = 2);
  // The `sigmas`-sigma contour of a 2-D Gaussian: the ellipse
  // (p - center)^T covariance^-1 (p - center) = sigmas^2, drawn in data
  // coordinates (correct under unequal axis scales). covariance must be
  // symmetric positive semi-definite.
  void Ellipse(const Eigen::Vector2d& center, const Eigen::Matrix2d& covariance, double sigmas,
               Rgb color, const std::string& label = "", int thickness_px = 2);

  // Nothing was drawn or labelled: Figure leaves such a panel white (a grid
  // with fewer plots than cells).
  bool IsBlank() const {
    return items_.empty() && title_.empty() && x_label_.empty() && y_label_.empty();
  }

  // Where the data go when this Axes fills `panel` (a rectangle of an image).
  AxesLayout Layout(const cv::Rect& panel) const;
  // Draws into `image` (CV_8UC3, BGR) inside `panel`.
  void Render(cv::Mat& image, const cv::Rect& panel) const;

 private:
  enum class Kind { kScatter, kLine, kEllipse };
  struct Item {
    Kind kind;
    Eigen::VectorXd x, y;  // for ellipses: the contour, already sampled
    Rgb color;
    std::string label;
    int size_px;
  };
  void DataBounds(double* x_min, double* x_max, double* y_min, double* y_max) const;
  void DrawLegend(cv::Mat& image, const AxesLayout& layout) const;

  std::string title_, x_label_, y_label_;
  bool has_x_limits_ = false, has_y_limits_ = false;
  double x_low_ = 0, x_high_ = 1, y_low_ = 0, y_high_ = 1;
  bool equal_aspect_ = false;
  bool show_legend_ = true;
  std::vector<Item> items_;
};

// rows x cols panels of equal size under an optional figure title.
class Figure {
 public:
  Figure(int rows, int cols, int panel_width_px = 480, int panel_height_px = 400);

  Axes& panel(int row, int col);
  const Axes& panel(int row, int col) const;
  void SetTitle(std::string title) { title_ = std::move(title); }

  // The pixel rectangle of panel (row, col) in the rendered image.
  cv::Rect PanelRect(int row, int col) const;
  // White background, CV_8UC3 in OpenCV's BGR order.
  cv::Mat Render() const;
  // Renders and writes a PNG atomically; throws llctrack::Error naming the
  // path when it cannot be written.
  void SavePng(const std::filesystem::path& path) const;

 private:
  int TitleHeight() const;

  int rows_, cols_, panel_width_, panel_height_;
  std::string title_;
  std::vector<Axes> panels_;
};

}  // namespace llctrack::plot
