#include "llctrack/likelihood/background_subtraction.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <random>

#include "llctrack/util/error.h"
#include "test_paths.h"

namespace llctrack {
namespace {

// A textured background (smoothed noise around mid-grey).
cv::Mat TexturedBackground(cv::Size size, std::mt19937_64* rng) {
  cv::Mat noise(size, CV_8UC3);
  std::uniform_int_distribution<int> value(60, 200);
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      noise.at<cv::Vec3b>(y, x) = cv::Vec3b(value(*rng), value(*rng), value(*rng));
    }
  }
  cv::GaussianBlur(noise, noise, cv::Size(7, 7), 2.0);
  return noise;
}

// The background with a "person" (a saturated blob) at `person`, a shadow
// (the background darkened to 70 %) beside it, a distractor blob and pixel noise.
cv::Mat SceneFrame(const cv::Mat& background, const cv::Rect& person, std::mt19937_64* rng) {
  cv::Mat frame = background.clone();
  const cv::Rect shadow(person.x + person.width, person.y + person.height - 20, 40, 20);
  cv::Mat shadow_region = frame(shadow & cv::Rect(0, 0, frame.cols, frame.rows));
  shadow_region.convertTo(shadow_region, -1, 0.7);
  cv::ellipse(
      frame,
      cv::RotatedRect(cv::Point2f(person.x + person.width / 2.0f, person.y + person.height / 2.0f),
                      cv::Size2f(person.width, person.height), 0.0f),
      cv::Scalar(20, 30, 230), cv::FILLED);
  cv::circle(frame, cv::Point(15, 15), 2, cv::Scalar(250, 250, 250), cv::FILLED);  // distractor
  std::normal_distribution<double> noise(0.0, 3.0);
  for (int y = 0; y < frame.rows; ++y) {
    for (int x = 0; x < frame.cols; ++x) {
      for (int c = 0; c < 3; ++c) {
        uchar& v = frame.at<cv::Vec3b>(y, x)[c];
        v = cv::saturate_cast<uchar>(v + noise(*rng));
      }
    }
  }
  return frame;
}

cv::Mat PersonMask(cv::Size size, const cv::Rect& person) {
  cv::Mat mask(size, CV_8UC1, cv::Scalar(0));
  cv::ellipse(
      mask,
      cv::RotatedRect(cv::Point2f(person.x + person.width / 2.0f, person.y + person.height / 2.0f),
                      cv::Size2f(person.width, person.height), 0.0f),
      cv::Scalar(255), cv::FILLED);
  return mask;
}

double Iou(const cv::Mat& a, const cv::Mat& b) {
  const double intersection = cv::countNonZero(a & b);
  const double union_area = cv::countNonZero(a | b);
  return union_area > 0 ? intersection / union_area : 1.0;
}

TEST(SilhouetteExtractor, BackgroundImageFindsThePersonAndOptionallySuppressesTheShadow) {
  std::mt19937_64 rng(5);
  const cv::Size size(160, 120);
  const cv::Mat background = TexturedBackground(size, &rng);
  const cv::Rect person(60, 20, 24, 80);
  const cv::Mat frame = SceneFrame(background, person, &rng);
  SilhouetteOptions suppression;
  suppression.suppress_shadows = true;
  SilhouetteExtractor extractor = SilhouetteExtractor::FromBackgroundImage(background, suppression);
  const cv::Mat silhouette = extractor.Extract(frame);
  ASSERT_EQ(silhouette.type(), CV_8UC1);
  EXPECT_GT(Iou(silhouette, PersonMask(size, person)), 0.95);
  EXPECT_EQ(silhouette.at<uchar>(15, 15), 0);  // the distractor is gone

  // By default (no shadow suppression) the shadow joins the person.
  SilhouetteExtractor naive = SilhouetteExtractor::FromBackgroundImage(background, {});
  const cv::Mat with_shadow = naive.Extract(frame);
  EXPECT_GT(cv::countNonZero(with_shadow), cv::countNonZero(silhouette) + 400);
}

// A greyscale video (decoded to BGR with B = G = R) against the colour
// background image: the person is found, not the whole frame.
TEST(SilhouetteExtractor, GreyscaleFramesAreComparedWithTheBackgroundsGrey) {
  std::mt19937_64 rng(7);
  const cv::Size size(160, 120);
  const cv::Mat background = TexturedBackground(size, &rng);
  const cv::Rect person(60, 20, 24, 80);
  const cv::Mat colour = SceneFrame(background, person, &rng);
  cv::Mat grey, frame;
  cv::cvtColor(colour, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(grey, frame, cv::COLOR_GRAY2BGR);
  SilhouetteExtractor extractor = SilhouetteExtractor::FromBackgroundImage(background, {});
  const cv::Mat silhouette = extractor.Extract(frame);
  EXPECT_LT(cv::countNonZero(silhouette), size.area() / 4);  // person and shadow, no more
  EXPECT_GT(Iou(silhouette, extractor.Extract(colour)), 0.8);
}

// What suppression costs: a dark grey part of the person (a shoe) on a grey
// floor has the floor's chromaticity at 60 % of its brightness, exactly what
// the shadow rule looks for.
TEST(SilhouetteExtractor, DefaultKeepsTheDarkGreyPartsThatShadowSuppressionDrops) {
  const cv::Mat floor(120, 160, CV_8UC3, cv::Scalar(140, 140, 140));
  cv::Mat frame = floor.clone();
  const cv::Rect body(60, 10, 24, 80), shoe(58, 90, 30, 10);
  frame(body).setTo(cv::Scalar(20, 30, 230));
  frame(shoe).setTo(cv::Scalar(84, 84, 84));
  SilhouetteOptions suppression;
  suppression.suppress_shadows = true;
  const cv::Mat dropped =
      SilhouetteExtractor::FromBackgroundImage(floor, suppression).Extract(frame);
  const cv::Mat kept = SilhouetteExtractor::FromBackgroundImage(floor, {}).Extract(frame);
  EXPECT_EQ(cv::countNonZero(dropped(shoe)), 0);
  // (The clean-up's opening rounds off a rectangle's corner pixels.)
  EXPECT_GE(cv::countNonZero(kept(shoe)), shoe.area() - 4);
  EXPECT_GE(cv::countNonZero(kept(body)), body.area() - 4);
}

TEST(SilhouetteExtractor, LearnedModelsFindTheMovingPerson) {
  for (BackgroundModelKind kind : {BackgroundModelKind::kMog2, BackgroundModelKind::kMedian}) {
    std::mt19937_64 rng(9);
    const cv::Size size(160, 120);
    const cv::Mat background = TexturedBackground(size, &rng);
    std::vector<cv::Mat> training;
    for (int i = 0; i < 45; ++i) {  // the person walks across the image
      training.push_back(SceneFrame(background, cv::Rect(3 * i - 10, 20, 24, 80), &rng));
    }
    SilhouetteOptions options;
    options.suppress_shadows = true;  // the scene has a shadow
    SilhouetteExtractor extractor = SilhouetteExtractor::LearnedFromFrames(training, kind, options);
    const cv::Rect person(70, 22, 24, 80);
    const cv::Mat silhouette = extractor.Extract(SceneFrame(background, person, &rng));
    EXPECT_GT(Iou(silhouette, PersonMask(size, person)), 0.85)
        << (kind == BackgroundModelKind::kMog2 ? "mog2" : "median");
    // Frozen model: extracting the same frame again gives the same mask.
    const cv::Mat frame = SceneFrame(background, person, &rng);
    const cv::Mat first = extractor.Extract(frame);
    extractor.Extract(training.front());
    EXPECT_EQ(cv::countNonZero(first != extractor.Extract(frame)), 0);
  }
}

TEST(SilhouetteExtractor, EmptySceneGivesAnEmptySilhouette) {
  std::mt19937_64 rng(2);
  const cv::Mat background = TexturedBackground(cv::Size(80, 60), &rng);
  SilhouetteExtractor extractor = SilhouetteExtractor::FromBackgroundImage(background, {});
  EXPECT_EQ(cv::countNonZero(extractor.Extract(background)), 0);
}

TEST(CleanSilhouette, KeepsTheLargestComponentsAndFillsHoles) {
  cv::Mat raw(100, 100, CV_8UC1, cv::Scalar(0));
  raw(cv::Rect(10, 10, 30, 60)).setTo(255);
  raw.at<uchar>(40, 25) = 0;                 // a hole
  raw(cv::Rect(60, 10, 20, 40)).setTo(255);  // second, big enough
  raw(cv::Rect(90, 90, 5, 5)).setTo(255);    // too small relative to the largest
  SilhouetteOptions options;
  const cv::Mat clean = CleanSilhouette(raw, options);
  EXPECT_EQ(clean.at<uchar>(40, 25), 255);
  EXPECT_EQ(clean.at<uchar>(30, 70), 255);
  EXPECT_EQ(clean.at<uchar>(92, 92), 0);
  options.max_components = 1;
  EXPECT_EQ(CleanSilhouette(raw, options).at<uchar>(30, 70), 0);
}

// A forearm of a person 7-8 m away is 3-6 frame pixels wide; the default
// clean-up keeps a 3-pixel limb and removes a 2-pixel-wide speckle.
TEST(CleanSilhouette, DefaultKeepsAThreePixelLimbAndRemovesSpeckle) {
  cv::Mat raw(100, 100, CV_8UC1, cv::Scalar(0));
  raw(cv::Rect(20, 20, 30, 60)).setTo(255);  // torso
  raw(cv::Rect(50, 40, 25, 3)).setTo(255);   // forearm, 3 px wide
  raw(cv::Rect(20, 85, 2, 2)).setTo(255);    // speckle next to the body
  const cv::Mat clean = CleanSilhouette(raw, {});
  EXPECT_EQ(cv::countNonZero(clean(cv::Rect(52, 40, 21, 3))), 21 * 3);
  EXPECT_EQ(cv::countNonZero(clean(cv::Rect(18, 83, 6, 6))), 0);
  SilhouetteOptions wider;
  wider.morphology_radius_px = 2;
  EXPECT_EQ(cv::countNonZero(CleanSilhouette(raw, wider)(cv::Rect(52, 40, 21, 3))), 0);
}

std::string TempPath(const std::string& name) {
  static const testing::ProcessScratch scratch("llctrack_background_subtraction_test");
  return scratch.File(name);
}

// A video of `background` with two "people" (saturated blobs) walking across
// it in opposite directions, one frame per 4 px of travel. FFV1 (lossless)
// when the writer has it, else MJPG.
std::string WalkersVideo(const cv::Mat& background, int frames) {
  std::string path = TempPath("walkers.avi");
  cv::VideoWriter writer(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('F', 'F', 'V', '1'), 10.0,
                         background.size());
  if (!writer.isOpened()) {
    writer.open(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0,
                background.size());
  }
  EXPECT_TRUE(writer.isOpened());
  for (int f = 0; f < frames; ++f) {
    cv::Mat frame = background.clone();
    cv::rectangle(frame, cv::Rect(4 * f - 20, 30, 22, 60), cv::Scalar(20, 30, 230), cv::FILLED);
    cv::rectangle(frame, cv::Rect(150 - 4 * f, 50, 22, 60), cv::Scalar(230, 40, 20), cv::FILLED);
    writer.write(frame);
  }
  return path;
}

// Pixels whose BGR values differ from `truth` by more than 25 in a channel.
int WrongPixels(const cv::Mat& estimate, const cv::Mat& truth) {
  cv::Mat difference;
  cv::absdiff(estimate, truth, difference);
  cv::Mat wrong;
  cv::inRange(difference, cv::Scalar(0, 0, 0), cv::Scalar(25, 25, 25), wrong);
  return static_cast<int>(wrong.total()) - cv::countNonZero(wrong);
}

TEST(MedianBackgroundFromVideo, RecoversTheSceneBehindPeoplePassing) {
  std::mt19937_64 rng(3);
  const cv::Mat background = TexturedBackground({160, 120}, &rng);
  const std::string video = WalkersVideo(background, 45);
  const cv::Mat estimate = MedianBackgroundFromVideo(video, 63);
  ASSERT_EQ(estimate.size(), background.size());
  ASSERT_EQ(estimate.type(), CV_8UC3);
  EXPECT_EQ(WrongPixels(estimate, background), 0);
  EXPECT_LT(cv::norm(estimate, background, cv::NORM_L1) / background.total() / 3.0, 3.0);
  // Any one frame holds both people: the median is what removes them.
  cv::VideoCapture capture(video);
  cv::Mat frame;
  ASSERT_TRUE(capture.read(frame) && capture.read(frame) && capture.read(frame) &&
              capture.read(frame) && capture.read(frame) && capture.read(frame));
  EXPECT_GT(WrongPixels(frame, background), 2 * 22 * 60 / 2);
  // The median of one frame is that frame (the first), people (720 pixels in view) included.
  EXPECT_EQ(WrongPixels(MedianBackgroundFromVideo(video, 1), background), 2 * 60 + 10 * 60);
  EXPECT_THROW(MedianBackgroundFromVideo(video, 0), Error);
  EXPECT_THROW(MedianBackgroundFromVideo(video, kMaxMedianBackgroundFrames + 1), Error);
  EXPECT_THROW(MedianBackgroundFromVideo(TempPath("missing.avi"), 63), Error);
}

TEST(SilhouetteExtractor, RejectsBadInput) {
  const cv::Mat background(60, 80, CV_8UC3, cv::Scalar(100, 100, 100));
  EXPECT_THROW(SilhouetteExtractor::FromBackgroundImage(cv::Mat(), {}), Error);
  EXPECT_THROW(SilhouetteExtractor::FromBackgroundImage(cv::Mat(60, 80, CV_8UC1), {}), Error);
  SilhouetteOptions bad;
  bad.max_components = 0;
  EXPECT_THROW(SilhouetteExtractor::FromBackgroundImage(background, bad), Error);
  SilhouetteExtractor extractor = SilhouetteExtractor::FromBackgroundImage(background, {});
  EXPECT_THROW(extractor.Extract(cv::Mat(61, 80, CV_8UC3, cv::Scalar(0))), Error);
  EXPECT_THROW(SilhouetteExtractor::LearnedFromFrames({}, BackgroundModelKind::kMog2, {}), Error);
  EXPECT_THROW(SilhouetteExtractor::LearnedFromVideo("/nonexistent/video.mp4",
                                                     BackgroundModelKind::kMog2, {}),
               Error);
  EXPECT_THROW(ParseBackgroundModelKind("knn", "--background-model"), Error);
  EXPECT_EQ(ParseBackgroundModelKind("median", "x"), BackgroundModelKind::kMedian);
}

}  // namespace
}  // namespace llctrack
