#include "llctrack/render/overlay.h"

#include <algorithm>
#include <array>
#include <opencv2/imgproc.hpp>

#include "llctrack/body/markers.h"
#include "llctrack/util/error.h"

namespace llctrack {

namespace {

struct Limb {
  MarkerId from, to;
  BodyPart part;
};

// The marker pairs that carry each cylinder of the tracker's body model.
constexpr std::array<Limb, 10> kLimbs = {{
    {MarkerId::kPelvis, MarkerId::kThorax, BodyPart::kTorso},
    {MarkerId::kThorax, MarkerId::kHead, BodyPart::kHead},
    {MarkerId::kLeftShoulder, MarkerId::kLeftElbow, BodyPart::kLeftUpperArm},
    {MarkerId::kLeftElbow, MarkerId::kLeftWrist, BodyPart::kLeftLowerArm},
    {MarkerId::kRightShoulder, MarkerId::kRightElbow, BodyPart::kRightUpperArm},
    {MarkerId::kRightElbow, MarkerId::kRightWrist, BodyPart::kRightLowerArm},
    {MarkerId::kLeftHip, MarkerId::kLeftKnee, BodyPart::kLeftUpperLeg},
    {MarkerId::kLeftKnee, MarkerId::kLeftAnkle, BodyPart::kLeftLowerLeg},
    {MarkerId::kRightHip, MarkerId::kRightKnee, BodyPart::kRightUpperLeg},
    {MarkerId::kRightKnee, MarkerId::kRightAnkle, BodyPart::kRightLowerLeg},
}};

// Left parts warm, right parts cool, torso and head neutral: a reader tells
// the sides apart at a glance (the usual convention in pose figures).
cv::Scalar PartColor(BodyPart part) {
  switch (part) {
    case BodyPart::kTorso:
      return {60, 180, 60};
    case BodyPart::kHead:
      return {80, 220, 220};
    case BodyPart::kLeftUpperArm:
    case BodyPart::kLeftUpperLeg:
      return {40, 40, 230};
    case BodyPart::kLeftLowerArm:
    case BodyPart::kLeftLowerLeg:
    case BodyPart::kLeftFoot:
      return {60, 140, 255};
    case BodyPart::kRightUpperArm:
    case BodyPart::kRightUpperLeg:
      return {230, 60, 40};
    default:
      return {255, 180, 60};
  }
}

const Eigen::Vector3d& At(const MarkerPositions& markers, MarkerId id) {
  return markers[static_cast<size_t>(id)];
}

void CheckMarkers(const MarkerPositions& markers) {
  if (markers.size() != static_cast<size_t>(kNumMarkers))
    throw Error("overlay: expected " + std::to_string(kNumMarkers) + " markers, got " +
                std::to_string(markers.size()));
}

void BlendLabels(const cv::Mat& labels, double opacity, cv::Mat* image) {
  for (int v = 0; v < labels.rows; ++v) {
    const uint8_t* label = labels.ptr<uint8_t>(v);
    cv::Vec3b* pixel = image->ptr<cv::Vec3b>(v);
    for (int u = 0; u < labels.cols; ++u) {
      if (label[u] == 0) continue;
      const cv::Scalar color = PartColor(static_cast<BodyPart>(label[u] - 1));
      for (int c = 0; c < 3; ++c)
        pixel[u][c] =
            cv::saturate_cast<uint8_t>((1.0 - opacity) * pixel[u][c] + opacity * color[c]);
    }
  }
}

void DrawMarkersInImage(const Camera& camera, const MarkerPositions& markers, cv::Mat* image) {
  for (const Eigen::Vector3d& m : markers) {
    if ((camera.R * m + camera.t).z() <= 0) continue;
    const Eigen::Vector2d p = camera.ProjectPinhole(m);
    cv::circle(*image, cv::Point(cvRound(p.x()), cvRound(p.y())), 3, {255, 255, 255}, cv::FILLED,
               cv::LINE_AA);
    cv::circle(*image, cv::Point(cvRound(p.x()), cvRound(p.y())), 3, {0, 0, 0}, 1, cv::LINE_AA);
  }
}

// Side view: world Z to the right, world Y up, centred on the pelvis, so the
// walking motion (mostly along the world's horizontal axes) stays readable.
void DrawSidePanel(const MarkerPositions& estimate, const MarkerPositions* truth,
                   const OverlayOptions& options, cv::Mat* panel) {
  panel->setTo(cv::Scalar(245, 245, 245));
  const Eigen::Vector3d centre = At(estimate, MarkerId::kPelvis);
  const double scale = panel->rows / options.panel_span_mm;
  auto to_pixel = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d d = p - centre;
    return cv::Point(cvRound(panel->cols / 2.0 + d.z() * scale),
                     cvRound(panel->rows * 0.55 - d.y() * scale));
  };
  const int ground = to_pixel(Eigen::Vector3d(0, 0, 0)).y;
  cv::line(*panel, {0, ground}, {panel->cols, ground}, {180, 180, 180}, 1);
  auto draw_figure = [&](const MarkerPositions& markers, bool is_truth) {
    for (const Limb& limb : kLimbs) {
      const cv::Scalar color = is_truth ? cv::Scalar(150, 150, 150) : PartColor(limb.part);
      cv::line(*panel, to_pixel(At(markers, limb.from)), to_pixel(At(markers, limb.to)), color,
               is_truth ? 2 : 3, cv::LINE_AA);
    }
    cv::line(*panel, to_pixel(At(markers, MarkerId::kLeftShoulder)),
             to_pixel(At(markers, MarkerId::kRightShoulder)), {100, 100, 100}, 1, cv::LINE_AA);
    cv::line(*panel, to_pixel(At(markers, MarkerId::kLeftHip)),
             to_pixel(At(markers, MarkerId::kRightHip)), {100, 100, 100}, 1, cv::LINE_AA);
  };
  if (truth) draw_figure(*truth, true);
  draw_figure(estimate, false);
  cv::putText(*panel, truth ? "side view (grey: truth)" : "side view", {8, 20},
              cv::FONT_HERSHEY_SIMPLEX, 0.5, {60, 60, 60}, 1, cv::LINE_AA);
}

}  // namespace

BodyGeometry CylindersFromMarkers(const MarkerPositions& markers, const Subject& subject) {
  CheckMarkers(markers);
  BodyGeometry body;
  for (const Limb& limb : kLimbs) {
    TaperedCylinder c;
    c.start_mm = At(markers, limb.from);
    c.end_mm = At(markers, limb.to);
    c.start_radius_mm = subject.Radii(limb.part).start_mm;
    c.end_radius_mm = subject.Radii(limb.part).end_mm;
    c.part = limb.part;
    body.parts.push_back(c);
  }
  return body;
}

cv::Mat DrawOverlayFrame(const cv::Mat& frame, const Camera& camera, Renderer& renderer,
                         const MarkerPositions& estimate, const MarkerPositions* truth,
                         const Subject& subject, const OverlayOptions& options) {
  CheckMarkers(estimate);
  if (truth) CheckMarkers(*truth);
  LLCTRACK_CHECK(frame.type() == CV_8UC3 && frame.cols == camera.width &&
                 frame.rows == camera.height)
      << "overlay frame must be BGR at the camera's size";
  cv::Mat image = frame.clone();
  const RenderedView view =
      renderer.Render(CylindersFromMarkers(estimate, subject), camera, camera.width, camera.height);
  BlendLabels(view.labels, options.opacity, &image);
  DrawMarkersInImage(camera, estimate, &image);
  if (!options.crop.empty()) {
    LLCTRACK_CHECK((options.crop & cv::Rect(0, 0, frame.cols, frame.rows)) == options.crop)
        << "overlay crop must lie inside the frame";
    cv::Mat scaled;
    cv::resize(image(options.crop), scaled, frame.size(), 0, 0, cv::INTER_LINEAR);
    image = scaled;
  }
  const int panel_width = options.panel_width > 0 ? options.panel_width : frame.rows;
  cv::Mat panel(frame.rows, panel_width, CV_8UC3);
  DrawSidePanel(estimate, truth, options, &panel);
  cv::Mat combined;
  cv::hconcat(image, panel, combined);
  return combined;
}

cv::Mat ContactSheet(const std::vector<cv::Mat>& images, int columns) {
  LLCTRACK_CHECK(!images.empty() && columns > 0);
  const int rows = (static_cast<int>(images.size()) + columns - 1) / columns;
  const cv::Size cell = images.front().size();
  cv::Mat sheet(rows * cell.height, std::min<int>(columns, images.size()) * cell.width, CV_8UC3,
                cv::Scalar(255, 255, 255));
  for (size_t i = 0; i < images.size(); ++i) {
    const cv::Rect where(static_cast<int>(i % columns) * cell.width,
                         static_cast<int>(i / columns) * cell.height, cell.width, cell.height);
    images[i].copyTo(sheet(where));
  }
  return sheet;
}

}  // namespace llctrack
