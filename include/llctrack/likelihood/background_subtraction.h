// The person's silhouette in a video frame, by background subtraction.
//
// Two background sources:
//  * a background image (e.g. background.png of a synthetic clip, or a frame
//    of the empty scene): a pixel is foreground when its colour is far from
//    the background's (and, with suppress_shadows, not a shadow of it);
//  * a background model learned over the video itself: OpenCV's MOG2
//    mixture of Gaussians, trained once on the given frames and then frozen
//    (learning rate 0), so that a frame's silhouette does not depend on which
//    frames were extracted before it; or the per-pixel temporal median of the
//    frames, used as a background image. (OpenCV's KNN subtractor is not
//    offered: it keeps updating its samples, with a global random generator,
//    even at learning rate 0, so it cannot be frozen.)
// Both then remove speckles and holes (morphological opening, then closing)
// and keep only the largest connected components (the person; a small
// distractor such as a moving leaf is dropped).
//
// Frames are CV_8UC3 BGR (as cv::VideoCapture and cv::imread give them);
// masks are CV_8UC1 with 255 = person, 0 = background, at the frame's size.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/video/background_segm.hpp>
#include <string>
#include <vector>

namespace llctrack {

enum class BackgroundModelKind { kMog2, kMedian };

// Parses "mog2" / "median"; throws llctrack::Error naming `source` otherwise.
BackgroundModelKind ParseBackgroundModelKind(const std::string& name, const std::string& source);

struct SilhouetteOptions {
  // Background image: Euclidean BGR distance (0..441) above which a pixel
  // differs from the background. 30 tolerates video compression noise.
  double color_threshold = 30.0;
  // Shadow suppression (Horprasert et al. 1999): a darker pixel of the same
  // chromaticity is a shadow, not the person. Brightness ratio I.B / B.B in
  // [shadow_min_brightness, shadow_max_brightness] and chromaticity
  // distortion |I - ratio*B| / |B| below shadow_max_chroma_distortion.
  // (MOG2: its own shadow detection.) Off by default: the rule cannot tell a
  // shadow from the person's own dark, neutral parts
  // (docs/decisions/likelihood_shadow_suppression.md). On for footage with
  // cast shadows (`track --camera auto` turns it on).
  bool suppress_shadows = false;
  double shadow_min_brightness = 0.5;
  double shadow_max_brightness = 0.95;
  double shadow_max_chroma_distortion = 0.06;
  // MOG2: OpenCV's history and variance threshold; the background ratio is
  // lowered from OpenCV's 0.9 so that a colour seen in up to 25 % of the
  // training frames at a pixel (the person walking through) is not taken
  // for background.
  int history = 500;
  double mog2_variance_threshold = 16.0;
  double mog2_background_ratio = 0.75;
  // Morphological clean-up: opening then closing with a disc of this radius
  // (frame pixels, >= 0; 0 disables). The opening removes what is narrower
  // than the disc: radius 1 clears one- and two-pixel speckle and keeps a
  // far person's forearms (docs/decisions/likelihood_morphology_radius.md).
  int morphology_radius_px = 1;
  // Connected components (8-connected): keep at most max_components, largest
  // first, each at least min_component_fraction of the largest one and at
  // least min_component_area_px pixels.
  int max_components = 2;
  double min_component_fraction = 0.15;
  int min_component_area_px = 20;

  bool Check(std::string* error) const;
};

class SilhouetteExtractor {
 public:
  // Subtraction against `background_bgr` (CV_8UC3). Throws llctrack::Error
  // when the options fail Check() or the image is empty / not 3-channel.
  static SilhouetteExtractor FromBackgroundImage(const cv::Mat& background_bgr,
                                                 const SilhouetteOptions& options);

  // A model learned from `training_frames` (the person should move, so each
  // background pixel is uncovered most of the time): MOG2 trained in order,
  // then frozen; or the median image. Throws llctrack::Error when there are no
  // frames or their sizes or types differ.
  static SilhouetteExtractor LearnedFromFrames(const std::vector<cv::Mat>& training_frames,
                                               BackgroundModelKind kind,
                                               const SilhouetteOptions& options);

  // The same, learned from up to max_training_frames frames spread evenly
  // over the video at `video_path` (the median uses at most 63 of them, as
  // MedianBackgroundFromVideo);
  // throws llctrack::Error "path: ..." when it cannot be read.
  static SilhouetteExtractor LearnedFromVideo(const std::string& video_path,
                                              BackgroundModelKind kind,
                                              const SilhouetteOptions& options,
                                              int max_training_frames = 200);

  // The silhouette of `frame_bgr` (CV_8UC1, 0/255, frame size). Throws
  // llctrack::Error when the frame's size or type differs from the background's.
  // A greyscale frame (B = G = R everywhere, e.g. a greyscale video decoded
  // to BGR) is compared with the background image's grey (ITU-R BT.601
  // luma), so a colour background does not make every pixel foreground.
  // Not thread-safe (OpenCV's subtractors keep scratch state); use one
  // extractor per thread.
  cv::Mat Extract(const cv::Mat& frame_bgr);
  // The silhouette of one person's `region` of the frame (pixels, clipped to
  // the frame): the foreground outside it is dropped before the cleaning
  // and the choice of components, so people elsewhere take no component's
  // place. Throws as Extract does.
  cv::Mat Extract(const cv::Mat& frame_bgr, const cv::Rect& region);

  cv::Size frame_size() const { return frame_size_; }

 private:
  SilhouetteExtractor(SilhouetteOptions options, cv::Size frame_size);
  cv::Mat RawForeground(const cv::Mat& frame_bgr);  // checked, before cleaning
  cv::Mat RawForegroundFromImage(const cv::Mat& frame_bgr, const cv::Mat& background) const;
  cv::Mat RawForegroundFromModel(const cv::Mat& frame_bgr);

  SilhouetteOptions options_;
  cv::Size frame_size_;
  cv::Mat background_;                       // CV_32FC3, when subtracting against an image
  cv::Mat background_grey_;                  // its luma in all 3 channels, for grey frames
  cv::Ptr<cv::BackgroundSubtractor> model_;  // when learned
};

// The empty scene of a static camera's video: the per-pixel, per-channel
// temporal median of up to `max_frames` frames spread evenly over the video
// (every ceil(count / max_frames)-th frame from the first). Robust to people
// passing: a pixel comes out right when the scene is uncovered there in more
// than half of those frames. CV_8UC3 BGR at the frame size. Throws
// llctrack::Error "path: problem" when the video cannot be read or has no
// frames, and when max_frames is outside [1, kMaxMedianBackgroundFrames].
// `frames_used`, when not null, receives how many frames the median took.
inline constexpr int kMaxMedianBackgroundFrames = 255;
cv::Mat MedianBackgroundFromVideo(const std::string& video_path, int max_frames,
                                  int* frames_used = nullptr);

// Morphological opening then closing (disc of radius_px), then the largest
// components as described in SilhouetteOptions. Input/output CV_8UC1 0/255.
cv::Mat CleanSilhouette(const cv::Mat& raw_foreground, const SilhouetteOptions& options);

}  // namespace llctrack
