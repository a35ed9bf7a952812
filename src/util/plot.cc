#include "llctrack/util/plot.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "llctrack/util/atomic_file.h"
#include "llctrack/util/error.h"

namespace llctrack::plot {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTickFontScale = 0.4;
constexpr double kLabelFontScale = 0.45;
constexpr double kTitleFontScale = 0.55;
// Panel margins (pixels) around the data rectangle: room for tick labels,
// axis labels and the title.
constexpr int kMarginLeft = 64, kMarginRight = 14, kMarginTop = 28, kMarginBottom = 44;
constexpr int kEllipseSamples = 96;

const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kGrid(225, 225, 225);

cv::Scalar Bgr(Rgb c) { return cv::Scalar(c.b, c.g, c.r); }

cv::Point Round(const cv::Point2d& p) {
  return cv::Point(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
}

// Text of `scale` whose anchor is (x, y): align -1 left, 0 centre, 1 right of
// x; the text's vertical centre sits at y.
void PutText(cv::Mat& image, const std::string& text, int x, int y, double scale, int align,
             const cv::Scalar& color = kBlack, int thickness = 1) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, kFont, scale, thickness, &baseline);
  const int left = align < 0 ? x : align == 0 ? x - size.width / 2 : x - size.width;
  cv::putText(image, text, cv::Point(left, y + size.height / 2), kFont, scale, color, thickness,
              cv::LINE_AA);
}

// Text turned 90 degrees counter-clockwise, centred on (x, y).
void PutVerticalText(cv::Mat& image, const std::string& text, int x, int y, double scale) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, kFont, scale, 1, &baseline);
  cv::Mat strip(size.height + baseline + 4, size.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(strip, text, cv::Point(2, size.height + 2), kFont, scale, kBlack, 1, cv::LINE_AA);
  cv::Mat turned;
  cv::rotate(strip, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
  cv::Rect target(x - turned.cols / 2, y - turned.rows / 2, turned.cols, turned.rows);
  target &= cv::Rect(0, 0, image.cols, image.rows);
  if (target.area() <= 0) return;
  // Darkest pixel wins, so the text does not erase what lies below it.
  cv::Mat region = image(target);
  cv::min(region,
          turned(cv::Rect(target.x - (x - turned.cols / 2), target.y - (y - turned.rows / 2),
                          target.width, target.height)),
          region);
}

// Widens a degenerate or empty range so that it can be drawn.
void WidenIfDegenerate(double* low, double* high) {
  if (!std::isfinite(*low) || !std::isfinite(*high)) {
    *low = 0;
    *high = 1;
  } else if (*high - *low <= 1e-12 * std::max(1.0, std::abs(*low))) {
    const double half = std::max(0.5, 0.05 * std::abs(*low));
    *low -= half;
    *high += half;
  }
}

bool Finite(double x, double y) { return std::isfinite(x) && std::isfinite(y); }

}  // namespace

Rgb PaletteColor(int index) {
  static const Rgb kTab10[10] = {{31, 119, 180},  {255, 127, 14}, {44, 160, 44},   {214, 39, 40},
                                 {148, 103, 189}, {140, 86, 75},  {227, 119, 194}, {127, 127, 127},
                                 {188, 189, 34},  {23, 190, 207}};
  return kTab10[((index % 10) + 10) % 10];
}

std::vector<double> NiceTicks(double low, double high, int target_count) {
  LLCTRACK_CHECK(std::isfinite(low) && std::isfinite(high) && low < high);
  target_count = std::max(target_count, 2);
  const double raw = (high - low) / (target_count - 1);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double fraction = raw / magnitude;
  const double nice = fraction < 1.5 ? 1 : fraction < 3 ? 2 : fraction < 7 ? 5 : 10;
  const double step = nice * magnitude;
  std::vector<double> ticks;
  const double tolerance = 1e-9 * step;
  for (double k = std::ceil(low / step - 1e-9); k * step <= high + tolerance; k += 1) {
    const double tick = k * step;
    ticks.push_back(std::abs(tick) < tolerance ? 0.0 : tick);  // no "-0"
  }
  return ticks;
}

std::string FormatTick(double value, double step) {
  const int decimals =
      step > 0 ? std::clamp(static_cast<int>(std::ceil(-std::log10(step) - 1e-9)), 0, 9) : 0;
  char text[64];
  std::snprintf(text, sizeof(text), "%.*f", decimals, value);
  return text;
}

cv::Point2d AxesLayout::ToPixel(double x, double y) const {
  const double u = (x - x_min) / (x_max - x_min);
  const double v = (y - y_min) / (y_max - y_min);
  return cv::Point2d(plot_area.x + u * (plot_area.width - 1),
                     plot_area.y + (1.0 - v) * (plot_area.height - 1));
}

void Axes::SetXLimits(double low, double high) {
  LLCTRACK_CHECK(std::isfinite(low) && std::isfinite(high) && low < high);
  has_x_limits_ = true;
  x_low_ = low;
  x_high_ = high;
}

void Axes::SetYLimits(double low, double high) {
  LLCTRACK_CHECK(std::isfinite(low) && std::isfinite(high) && low < high);
  has_y_limits_ = true;
  y_low_ = low;
  y_high_ = high;
}

void Axes::Scatter(const Eigen::VectorXd& x, const Eigen::VectorXd& y, Rgb color,
                   const std::string& label, int radius_px) {
  LLCTRACK_CHECK(x.size() == y.size()) << "scatter: " << x.size() << " x vs " << y.size() << " y";
  items_.push_back({Kind::kScatter, x, y, color, label, std::max(radius_px, 1)});
}

void Axes::Line(const Eigen::VectorXd& x, const Eigen::VectorXd& y, Rgb color,
                const std::string& label, int thickness_px) {
  LLCTRACK_CHECK(x.size() == y.size()) << "line: " << x.size() << " x vs " << y.size() << " y";
  items_.push_back({Kind::kLine, x, y, color, label, std::max(thickness_px, 1)});
}

void Axes::Ellipse(const Eigen::Vector2d& center, const Eigen::Matrix2d& covariance, double sigmas,
                   Rgb color, const std::string& label, int thickness_px) {
  LLCTRACK_CHECK(center.allFinite() && covariance.allFinite() && sigmas >= 0);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(0.5 *
                                                             (covariance + covariance.transpose()));
  // p = center + sigmas * V diag(sqrt(lambda)) [cos t; sin t] traces the contour.
  const Eigen::Matrix2d axes =
      sigmas * eigen.eigenvectors() * eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  Item item{Kind::kEllipse,
            Eigen::VectorXd(kEllipseSamples + 1),
            Eigen::VectorXd(kEllipseSamples + 1),
            color,
            label,
            std::max(thickness_px, 1)};
  for (int i = 0; i <= kEllipseSamples; ++i) {
    const double t = 2.0 * M_PI * i / kEllipseSamples;
    const Eigen::Vector2d p = center + axes * Eigen::Vector2d(std::cos(t), std::sin(t));
    item.x[i] = p.x();
    item.y[i] = p.y();
  }
  items_.push_back(std::move(item));
}

void Axes::DataBounds(double* x_min, double* x_max, double* y_min, double* y_max) const {
  *x_min = *y_min = std::numeric_limits<double>::infinity();
  *x_max = *y_max = -std::numeric_limits<double>::infinity();
  for (const Item& item : items_) {
    for (Eigen::Index i = 0; i < item.x.size(); ++i) {
      if (!Finite(item.x[i], item.y[i])) continue;
      *x_min = std::min(*x_min, item.x[i]);
      *x_max = std::max(*x_max, item.x[i]);
      *y_min = std::min(*y_min, item.y[i]);
      *y_max = std::max(*y_max, item.y[i]);
    }
  }
}

AxesLayout Axes::Layout(const cv::Rect& panel) const {
  AxesLayout layout;
  layout.plot_area = cv::Rect(panel.x + kMarginLeft, panel.y + kMarginTop,
                              std::max(panel.width - kMarginLeft - kMarginRight, 10),
                              std::max(panel.height - kMarginTop - kMarginBottom, 10));
  double x_min, x_max, y_min, y_max;
  DataBounds(&x_min, &x_max, &y_min, &y_max);
  WidenIfDegenerate(&x_min, &x_max);
  WidenIfDegenerate(&y_min, &y_max);
  const double x_margin = 0.04 * (x_max - x_min), y_margin = 0.04 * (y_max - y_min);
  layout.x_min = has_x_limits_ ? x_low_ : x_min - x_margin;
  layout.x_max = has_x_limits_ ? x_high_ : x_max + x_margin;
  layout.y_min = has_y_limits_ ? y_low_ : y_min - y_margin;
  layout.y_max = has_y_limits_ ? y_high_ : y_max + y_margin;
  if (equal_aspect_) {
    // Data units per pixel must agree; widen the axis that has fewer.
    const double x_per_px = (layout.x_max - layout.x_min) / layout.plot_area.width;
    const double y_per_px = (layout.y_max - layout.y_min) / layout.plot_area.height;
    if (x_per_px < y_per_px) {
      const double half = 0.5 * y_per_px * layout.plot_area.width;
      const double centre = 0.5 * (layout.x_min + layout.x_max);
      layout.x_min = centre - half;
      layout.x_max = centre + half;
    } else {
      const double half = 0.5 * x_per_px * layout.plot_area.height;
      const double centre = 0.5 * (layout.y_min + layout.y_max);
      layout.y_min = centre - half;
      layout.y_max = centre + half;
    }
  }
  return layout;
}

void Axes::Render(cv::Mat& image, const cv::Rect& panel) const {
  LLCTRACK_CHECK(image.type() == CV_8UC3);
  const AxesLayout layout = Layout(panel);
  const cv::Rect& area = layout.plot_area;

  // Grid and tick labels first, so the data draw over them.
  const std::vector<double> x_ticks = NiceTicks(layout.x_min, layout.x_max);
  const std::vector<double> y_ticks = NiceTicks(layout.y_min, layout.y_max);
  const double x_step = x_ticks.size() > 1 ? x_ticks[1] - x_ticks[0] : 1.0;
  const double y_step = y_ticks.size() > 1 ? y_ticks[1] - y_ticks[0] : 1.0;
  for (double tick : x_ticks) {
    const int column = Round(layout.ToPixel(tick, layout.y_min)).x;
    cv::line(image, {column, area.y}, {column, area.y + area.height - 1}, kGrid, 1);
    cv::line(image, {column, area.y + area.height}, {column, area.y + area.height + 4}, kBlack, 1);
    PutText(image, FormatTick(tick, x_step), column, area.y + area.height + 13, kTickFontScale, 0);
  }
  for (double tick : y_ticks) {
    const int row = Round(layout.ToPixel(layout.x_min, tick)).y;
    cv::line(image, {area.x, row}, {area.x + area.width - 1, row}, kGrid, 1);
    cv::line(image, {area.x - 5, row}, {area.x - 1, row}, kBlack, 1);
    PutText(image, FormatTick(tick, y_step), area.x - 7, row, kTickFontScale, 1);
  }

  // Data, clipped to the plot area.
  cv::Mat clipped = image(area);
  const cv::Point2d origin(area.x, area.y);
  for (const Item& item : items_) {
    const cv::Scalar color = Bgr(item.color);
    if (item.kind == Kind::kScatter) {
      for (Eigen::Index i = 0; i < item.x.size(); ++i) {
        if (!Finite(item.x[i], item.y[i])) continue;
        cv::circle(clipped, Round(layout.ToPixel(item.x[i], item.y[i]) - origin), item.size_px,
                   color, cv::FILLED, cv::LINE_AA);
      }
      continue;
    }
    std::vector<cv::Point> piece;
    auto flush = [&] {
      if (piece.size() >= 2) cv::polylines(clipped, piece, false, color, item.size_px, cv::LINE_AA);
      piece.clear();
    };
    for (Eigen::Index i = 0; i < item.x.size(); ++i) {
      if (!Finite(item.x[i], item.y[i])) {
        flush();
        continue;
      }
      piece.push_back(Round(layout.ToPixel(item.x[i], item.y[i]) - origin));
    }
    flush();
  }

  cv::rectangle(image, area, kBlack, 1);
  if (!title_.empty()) {
    PutText(image, title_, area.x + area.width / 2, panel.y + kMarginTop / 2, kLabelFontScale, 0);
  }
  if (!x_label_.empty()) {
    PutText(image, x_label_, area.x + area.width / 2, area.y + area.height + 32, kLabelFontScale,
            0);
  }
  if (!y_label_.empty()) {
    PutVerticalText(image, y_label_, panel.x + 10, area.y + area.height / 2, kLabelFontScale);
  }
  if (show_legend_) DrawLegend(image, layout);
}

void Axes::DrawLegend(cv::Mat& image, const AxesLayout& layout) const {
  std::vector<const Item*> entries;
  int text_width = 0;
  for (const Item& item : items_) {
    if (item.label.empty()) continue;
    entries.push_back(&item);
    int baseline = 0;
    text_width = std::max(text_width,
                          cv::getTextSize(item.label, kFont, kTickFontScale, 1, &baseline).width);
  }
  if (entries.empty()) return;
  constexpr int kRow = 16, kSwatch = 20, kPad = 6;
  const cv::Rect box(layout.plot_area.x + layout.plot_area.width - text_width - kSwatch - 3 * kPad,
                     layout.plot_area.y + kPad, text_width + kSwatch + 3 * kPad,
                     static_cast<int>(entries.size()) * kRow + kPad);
  cv::rectangle(image, box, cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(image, box, cv::Scalar(160, 160, 160), 1);
  for (size_t i = 0; i < entries.size(); ++i) {
    const int row = box.y + kPad / 2 + kRow / 2 + static_cast<int>(i) * kRow;
    const int left = box.x + kPad;
    const cv::Scalar color = Bgr(entries[i]->color);
    if (entries[i]->kind == Kind::kScatter) {
      cv::circle(image, {left + kSwatch / 2, row}, 4, color, cv::FILLED, cv::LINE_AA);
    } else {
      cv::line(image, {left, row}, {left + kSwatch, row}, color, 2, cv::LINE_AA);
    }
    PutText(image, entries[i]->label, left + kSwatch + kPad, row, kTickFontScale, -1);
  }
}

Figure::Figure(int rows, int cols, int panel_width_px, int panel_height_px)
    : rows_(rows), cols_(cols), panel_width_(panel_width_px), panel_height_(panel_height_px) {
  LLCTRACK_CHECK(rows >= 1 && cols >= 1);
  LLCTRACK_CHECK(panel_width_px >= 100 && panel_height_px >= 100)
      << "panels need at least 100 x 100 pixels for their margins";
  panels_.resize(static_cast<size_t>(rows) * cols);
}

Axes& Figure::panel(int row, int col) {
  LLCTRACK_CHECK(row >= 0 && row < rows_ && col >= 0 && col < cols_);
  return panels_[static_cast<size_t>(row) * cols_ + col];
}

const Axes& Figure::panel(int row, int col) const {
  LLCTRACK_CHECK(row >= 0 && row < rows_ && col >= 0 && col < cols_);
  return panels_[static_cast<size_t>(row) * cols_ + col];
}

int Figure::TitleHeight() const { return title_.empty() ? 0 : 30; }

cv::Rect Figure::PanelRect(int row, int col) const {
  return cv::Rect(col * panel_width_, TitleHeight() + row * panel_height_, panel_width_,
                  panel_height_);
}

cv::Mat Figure::Render() const {
  cv::Mat image(TitleHeight() + rows_ * panel_height_, cols_ * panel_width_, CV_8UC3,
                cv::Scalar(255, 255, 255));
  if (!title_.empty()) PutText(image, title_, image.cols / 2, 15, kTitleFontScale, 0, kBlack, 1);
  for (int row = 0; row < rows_; ++row) {
    for (int col = 0; col < cols_; ++col) {
      if (!panel(row, col).IsBlank()) panel(row, col).Render(image, PanelRect(row, col));
    }
  }
  return image;
}

void Figure::SavePng(const std::filesystem::path& path) const {
  const cv::Mat image = Render();
  WriteAtomicallyWith(path, [&](const std::filesystem::path& temporary) {
    bool written = false;
    try {
      written = cv::imwrite(temporary.string(), image);
    } catch (const cv::Exception& e) {
      ThrowFileError(path.string(), std::string("cannot write PNG: ") + e.what());
    }
    if (!written) ThrowFileError(path.string(), "cannot write PNG");
  });
}

}  // namespace llctrack::plot
