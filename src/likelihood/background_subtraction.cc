#include "llctrack/likelihood/background_subtraction.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <opencv2/video.hpp>
#include <opencv2/videoio.hpp>

#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"
#include "llctrack/util/video_io.h"

namespace llctrack {
namespace {

// B = G = R at every pixel (CV_8UC3); stops at the first colour pixel.
bool IsGreyscale(const cv::Mat& frame_bgr) {
  for (int y = 0; y < frame_bgr.rows; ++y) {
    const cv::Vec3b* row = frame_bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < frame_bgr.cols; ++x) {
      if (row[x][0] != row[x][1] || row[x][1] != row[x][2]) return false;
    }
  }
  return true;
}

// MOG2 marks shadow pixels with this value (and the person with 255).
constexpr uchar kOpenCvShadowValue = 127;

constexpr int kMaxMedianFrames = 63;

cv::Ptr<cv::BackgroundSubtractorMOG2> MakeMog2(const SilhouetteOptions& options) {
  auto mog2 = cv::createBackgroundSubtractorMOG2(options.history, options.mog2_variance_threshold,
                                                 options.suppress_shadows);
  mog2->setBackgroundRatio(options.mog2_background_ratio);
  return mog2;
}

// Per-pixel, per-channel median of 8-bit frames of one size and type.
cv::Mat MedianImage(const std::vector<cv::Mat>& frames) {
  const cv::Mat& first = frames.front();
  cv::Mat median(first.size(), first.type());
  const size_t values_per_row = static_cast<size_t>(first.cols) * first.channels();
  std::vector<uchar> samples(frames.size());
  const size_t middle = frames.size() / 2;
  for (int y = 0; y < first.rows; ++y) {
    uchar* out = median.ptr<uchar>(y);
    for (size_t v = 0; v < values_per_row; ++v) {
      for (size_t f = 0; f < frames.size(); ++f) samples[f] = frames[f].ptr<uchar>(y)[v];
      std::nth_element(samples.begin(), samples.begin() + middle, samples.end());
      out[v] = samples[middle];
    }
  }
  return median;
}

void CheckFrame(const cv::Mat& frame, cv::Size expected_size, const char* what) {
  if (frame.empty()) throw Error(std::string(what) + " is empty");
  if (frame.type() != CV_8UC3) throw Error(std::string(what) + " must be an 8-bit BGR image");
  if (expected_size.area() > 0 && frame.size() != expected_size) {
    throw Error(std::string(what) + " is " + std::to_string(frame.cols) + "x" +
                std::to_string(frame.rows) + ", the background is " +
                std::to_string(expected_size.width) + "x" + std::to_string(expected_size.height));
  }
}

void CheckOptions(const SilhouetteOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw Error("silhouette options: " + error);
}

// Calls visit(frame) on up to `wanted` frames spread over the whole video
// (every ceil(count / wanted)-th from the first, count as the container
// reports it: a person walking through uncovers every background pixel in most
// of them); returns the frame size. Throws llctrack::Error "path: ..." when
// the video cannot be read, has no frames or changes size.
cv::Size ForEachSpreadFrame(const std::string& video_path, int wanted,
                            const std::function<void(const cv::Mat&)>& visit) {
  cv::VideoCapture capture = OpenVideo(video_path);
  const double reported_count = capture.get(cv::CAP_PROP_FRAME_COUNT);
  const int stride =
      reported_count > wanted ? static_cast<int>(std::ceil(reported_count / wanted)) : 1;
  cv::Size size;
  int used = 0;
  cv::Mat frame;
  for (int index = 0; used < wanted && capture.read(frame); ++index) {
    if (index % stride != 0) continue;
    try {
      CheckFrame(frame, size, "training frame");
    } catch (const Error& e) {
      ThrowFileError(video_path, e.what());
    }
    size = frame.size();
    visit(frame);
    ++used;
  }
  if (used == 0) ThrowFileError(video_path, "video has no readable frames");
  return size;
}

}  // namespace

BackgroundModelKind ParseBackgroundModelKind(const std::string& name, const std::string& source) {
  if (name == "mog2") return BackgroundModelKind::kMog2;
  if (name == "median") return BackgroundModelKind::kMedian;
  throw Error(source + ": unknown background model '" + name + "' (expected mog2 or median)");
}

bool SilhouetteOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  if (!(color_threshold > 0.0)) return fail("color_threshold must be positive");
  if (!(shadow_min_brightness > 0.0 && shadow_min_brightness < shadow_max_brightness &&
        shadow_max_brightness <= 1.0)) {
    return fail("need 0 < shadow_min_brightness < shadow_max_brightness <= 1");
  }
  if (!(shadow_max_chroma_distortion >= 0.0)) return fail("shadow_max_chroma_distortion < 0");
  if (history < 1) return fail("history must be at least 1");
  if (!(mog2_variance_threshold > 0.0)) return fail("mog2_variance_threshold must be positive");
  if (!(mog2_background_ratio > 0.0 && mog2_background_ratio <= 1.0)) {
    return fail("mog2_background_ratio must be in (0, 1]");
  }
  if (morphology_radius_px < 0) return fail("morphology_radius_px must be >= 0");
  if (max_components < 1) return fail("max_components must be >= 1");
  if (!(min_component_fraction >= 0.0 && min_component_fraction <= 1.0)) {
    return fail("min_component_fraction must be in [0, 1]");
  }
  if (min_component_area_px < 1) return fail("min_component_area_px must be >= 1");
  return true;
}

SilhouetteExtractor::SilhouetteExtractor(SilhouetteOptions options, cv::Size frame_size)
    : options_(std::move(options)), frame_size_(frame_size) {}

SilhouetteExtractor SilhouetteExtractor::FromBackgroundImage(const cv::Mat& background_bgr,
                                                             const SilhouetteOptions& options) {
  CheckOptions(options);
  CheckFrame(background_bgr, cv::Size(), "background image");
  SilhouetteExtractor extractor(options, background_bgr.size());
  background_bgr.convertTo(extractor.background_, CV_32FC3);
  cv::Mat grey, grey_bgr;
  cv::cvtColor(background_bgr, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(grey, grey_bgr, cv::COLOR_GRAY2BGR);
  grey_bgr.convertTo(extractor.background_grey_, CV_32FC3);
  return extractor;
}

SilhouetteExtractor SilhouetteExtractor::LearnedFromFrames(
    const std::vector<cv::Mat>& training_frames, BackgroundModelKind kind,
    const SilhouetteOptions& options) {
  CheckOptions(options);
  if (training_frames.empty()) throw Error("background model: no training frames");
  for (const cv::Mat& frame : training_frames) {
    CheckFrame(frame, training_frames.front().size(), "training frame");
  }
  if (kind == BackgroundModelKind::kMedian) {
    return FromBackgroundImage(MedianImage(training_frames), options);
  }
  SilhouetteExtractor extractor(options, training_frames.front().size());
  extractor.model_ = MakeMog2(options);
  cv::Mat ignored;
  for (const cv::Mat& frame : training_frames) {
    extractor.model_->apply(frame, ignored, /*learningRate=*/-1.0);  // automatic 1/min(2n, history)
  }
  return extractor;
}

SilhouetteExtractor SilhouetteExtractor::LearnedFromVideo(const std::string& video_path,
                                                          BackgroundModelKind kind,
                                                          const SilhouetteOptions& options,
                                                          int max_training_frames) {
  if (max_training_frames < 1) throw Error(video_path + ": max_training_frames must be >= 1");
  CheckOptions(options);
  if (kind == BackgroundModelKind::kMedian) {
    return FromBackgroundImage(
        MedianBackgroundFromVideo(video_path, std::min(max_training_frames, kMaxMedianFrames)),
        options);
  }
  cv::Ptr<cv::BackgroundSubtractorMOG2> mog2 = MakeMog2(options);
  cv::Mat ignored;
  // MOG2 learns while reading.
  const cv::Size size = ForEachSpreadFrame(
      video_path, max_training_frames,
      [&](const cv::Mat& frame) { mog2->apply(frame, ignored, /*learningRate=*/-1.0); });
  SilhouetteExtractor extractor(options, size);
  extractor.model_ = mog2;
  return extractor;
}

cv::Mat MedianBackgroundFromVideo(const std::string& video_path, int max_frames, int* frames_used) {
  if (max_frames < 1 || max_frames > kMaxMedianBackgroundFrames) {
    ThrowFileError(video_path, "the median needs 1 to " +
                                   std::to_string(kMaxMedianBackgroundFrames) + " frames, not " +
                                   std::to_string(max_frames));
  }
  std::vector<cv::Mat> kept;
  ForEachSpreadFrame(video_path, max_frames,
                     [&](const cv::Mat& frame) { kept.push_back(frame.clone()); });
  if (frames_used) *frames_used = static_cast<int>(kept.size());
  return MedianImage(kept);
}

cv::Mat SilhouetteExtractor::RawForegroundFromImage(const cv::Mat& frame_bgr,
                                                    const cv::Mat& background_image) const {
  cv::Mat raw(frame_bgr.size(), CV_8UC1);
  const double threshold2 = options_.color_threshold * options_.color_threshold;
  for (int y = 0; y < frame_bgr.rows; ++y) {
    const cv::Vec3b* image = frame_bgr.ptr<cv::Vec3b>(y);
    const cv::Vec3f* background = background_image.ptr<cv::Vec3f>(y);
    uchar* out = raw.ptr<uchar>(y);
    for (int x = 0; x < frame_bgr.cols; ++x) {
      const cv::Vec3f pixel(image[x][0], image[x][1], image[x][2]);
      const cv::Vec3f& b = background[x];
      const cv::Vec3f difference = pixel - b;
      out[x] = 0;
      if (difference.dot(difference) <= threshold2) continue;
      if (options_.suppress_shadows) {
        const double b2 = b.dot(b);
        if (b2 > 1.0) {
          const double brightness = pixel.dot(b) / b2;
          const cv::Vec3f chroma = pixel - static_cast<float>(brightness) * b;
          const double chroma_distortion = std::sqrt(chroma.dot(chroma) / b2);
          if (brightness >= options_.shadow_min_brightness &&
              brightness <= options_.shadow_max_brightness &&
              chroma_distortion <= options_.shadow_max_chroma_distortion) {
            continue;
          }
        }
      }
      out[x] = 255;
    }
  }
  return raw;
}

cv::Mat SilhouetteExtractor::RawForegroundFromModel(const cv::Mat& frame_bgr) {
  cv::Mat mask;
  model_->apply(frame_bgr, mask, /*learningRate=*/0.0);  // frozen: order-independent
  cv::Mat raw;
  cv::threshold(mask, raw, kOpenCvShadowValue, 255, cv::THRESH_BINARY);  // drop shadows
  return raw;
}

cv::Mat SilhouetteExtractor::RawForeground(const cv::Mat& frame_bgr) {
  CheckFrame(frame_bgr, frame_size_, "frame");
  return model_ ? RawForegroundFromModel(frame_bgr)
                : RawForegroundFromImage(frame_bgr,
                                         IsGreyscale(frame_bgr) ? background_grey_ : background_);
}

cv::Mat SilhouetteExtractor::Extract(const cv::Mat& frame_bgr) {
  return CleanSilhouette(RawForeground(frame_bgr), options_);
}

cv::Mat SilhouetteExtractor::Extract(const cv::Mat& frame_bgr, const cv::Rect& region) {
  const cv::Mat raw = RawForeground(frame_bgr);
  cv::Mat cut = cv::Mat::zeros(raw.size(), CV_8UC1);
  const cv::Rect inside = region & cv::Rect(cv::Point(0, 0), raw.size());
  if (inside.area() > 0) raw(inside).copyTo(cut(inside));
  return CleanSilhouette(cut, options_);
}

cv::Mat CleanSilhouette(const cv::Mat& raw_foreground, const SilhouetteOptions& options) {
  LLCTRACK_CHECK(raw_foreground.type() == CV_8UC1);
  cv::Mat cleaned = raw_foreground.clone();
  if (options.morphology_radius_px > 0) {
    const int size = 2 * options.morphology_radius_px + 1;
    const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(size, size));
    cv::morphologyEx(cleaned, cleaned, cv::MORPH_OPEN, disc);
    cv::morphologyEx(cleaned, cleaned, cv::MORPH_CLOSE, disc);
  }
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(cleaned, labels, stats, centroids, 8, CV_32S);
  std::vector<int> components(std::max(0, count - 1));
  std::iota(components.begin(), components.end(), 1);  // label 0 is the background
  auto area = [&](int label) { return stats.at<int>(label, cv::CC_STAT_AREA); };
  // Ties broken by label, so the choice is deterministic.
  std::sort(components.begin(), components.end(),
            [&](int a, int b) { return area(a) != area(b) ? area(a) > area(b) : a < b; });
  std::vector<uchar> keep(count, 0);
  for (size_t i = 0; i < components.size() && static_cast<int>(i) < options.max_components; ++i) {
    const int label = components[i];
    if (area(label) < options.min_component_area_px) break;
    if (area(label) < options.min_component_fraction * area(components.front())) break;
    keep[label] = 255;
  }
  cv::Mat silhouette(cleaned.size(), CV_8UC1);
  for (int y = 0; y < labels.rows; ++y) {
    const int* label = labels.ptr<int>(y);
    uchar* out = silhouette.ptr<uchar>(y);
    for (int x = 0; x < labels.cols; ++x) out[x] = keep[label[x]];
  }
  return silhouette;
}

}  // namespace llctrack
