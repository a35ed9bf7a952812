// Overlay pictures of a tracked pose (the paper's Figs. 5-6): the video frame
// with the tracker's cylinder model drawn over it, semi-transparent and
// coloured by body part, the 15 markers, and beside it a panel with the 3-D
// pose seen from a fixed side view (and the ground truth in grey when given).
//
// The cylinders are rebuilt from the 15 markers (pelvis-thorax torso,
// thorax-head, shoulder-elbow-wrist, hip-knee-ankle) with the subject's
// radii, so any markers.csv can be drawn — whichever tracker wrote it — and
// rendered through the same OSMesa renderer as the likelihood.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "llctrack/body/cylinder.h"
#include "llctrack/body/subject.h"
#include "llctrack/camera/camera.h"
#include "llctrack/render/renderer.h"

namespace llctrack {

// 15 marker positions, world mm, in body/markers.h MarkerId order.
using MarkerPositions = std::vector<Eigen::Vector3d>;

// The cylinders of a pose given by its markers, radii from `subject`.
BodyGeometry CylindersFromMarkers(const MarkerPositions& markers, const Subject& subject);

struct OverlayOptions {
  double opacity = 0.45;          // of the coloured parts over the frame
  int panel_width = 0;            // side panel width in pixels; 0 = the frame's height
  double panel_span_mm = 2200.0;  // world extent shown vertically in the panel
  // Non-empty: only this part of the frame (inside it) is shown, scaled up to
  // the frame's size (render/overlay_framing.h).
  cv::Rect crop;
};

// BGR frame with the cylinder model and markers drawn, beside the side-view
// panel. `truth` may be null. The frame must have the camera's size.
cv::Mat DrawOverlayFrame(const cv::Mat& frame, const Camera& camera, Renderer& renderer,
                         const MarkerPositions& estimate, const MarkerPositions* truth,
                         const Subject& subject, const OverlayOptions& options = {});

// Images tiled left to right, top to bottom, `columns` per row.
cv::Mat ContactSheet(const std::vector<cv::Mat>& images, int columns);

}  // namespace llctrack
