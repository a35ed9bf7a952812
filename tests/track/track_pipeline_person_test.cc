// TrackVideo's start frame and person region (track/person_region.h) on a
// clip the test writes (CMU 39, one camera, 160 x 120, 14 frames, stored
// losslessly so a cut copy decodes to the same pixels; tracked at 80 x 60):
// a track started at frame 10 is numbered from 10 and equals the track of
// the video cut at frame 10; with the walker's box, a second "person" pasted
// into the frames away from the walker changes nothing (without the box it
// does); pelvis_px is cv::projectPoints of the pelvis marker; the kept
// silhouettes are the likelihood's.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "llctrack/body/init_pose.h"
#include "llctrack/body/subject.h"
#include "llctrack/eval/marker_table.h"
#include "llctrack/learn/model_file.h"
#include "llctrack/mocap/asf_amc.h"
#include "llctrack/synth/synthesize.h"
#include "llctrack/track/track_pipeline.h"
#include "llctrack/util/error.h"
#include "llctrack/util/video_io.h"
#include "test_paths.h"
#include "tiny_walk_scene.h"

namespace llctrack {
namespace {

using testing::LearnTinyTrackingModel;
using testing::SynthTinyWalk;

constexpr int kFrames = 14;
constexpr int kStart = 10;
constexpr int kTracked = 3;

// Frames as an FFV1 AVI (lossless): decoding gives back the same pixels.
void WriteLossless(const std::string& path, const std::vector<cv::Mat>& frames, double fps) {
  cv::VideoWriter writer(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('F', 'F', 'V', '1'), fps,
                         frames.front().size());
  ASSERT_TRUE(writer.isOpened()) << "no FFV1 encoder for " << path;
  for (const cv::Mat& frame : frames) writer.write(frame);
}

struct Crowd {
  TrackingModel model;
  std::unique_ptr<BodyModel> body;
  PoseState init;              // frame kStart's: frame 0's pose at the truth pelvis of kStart
  VideoInput full, cut, blob;  // the clip; from kStart on; with a second "person"
  cv::Rect blob_px;            // where the second person is
  cv::Rect2d walker_box_px;    // the walker's box in frame kStart (truth markers, grown)
};

const Crowd& GetCrowd() {
  static const testing::ProcessScratch scratch("llctrack_track_pipeline_person_test");
  static const std::unique_ptr<Crowd> crowd = [] {
    auto c = std::make_unique<Crowd>();
    const std::string clip = scratch.File("clip");
    SynthSummary summary;
    const Motion walk = SynthTinyWalk(kFrames, clip, &summary);
    c->model = LearnTinyTrackingModel(scratch.File("model.json"));
    c->body = std::make_unique<BodyModel>(walk.skeleton, c->model.pose,
                                          ReadSubjectJson(clip + "/subject.json"));
    const MarkerTable truth = ReadMarkerCsv(clip + "/truth_markers.csv");
    c->init = ReadInitJson(clip + "/init.json", c->model.pose);
    c->init.pelvis_mm = truth.positions[kStart][0];  // marker 0 is the pelvis

    VideoInput input;
    input.camera = ReadCameraYaml(clip + "/cam0/camera.yaml");
    input.background_path = clip + "/cam0/background.png";
    std::vector<cv::Mat> frames;
    VideoReader reader(clip + "/" + summary.videos[0]);
    for (cv::Mat frame; reader.Read(&frame);) frames.push_back(frame.clone());
    EXPECT_EQ(static_cast<int>(frames.size()), kFrames);

    // The walker's image box over the tracked frames, from the truth markers.
    std::vector<cv::Point> walker;
    for (int f = kStart; f < kStart + kTracked + 1; ++f) {
      for (const Eigen::Vector3d& m : truth.positions[f]) {
        const Eigen::Vector2d px = input.camera.Project(m);
        walker.emplace_back(static_cast<int>(std::floor(px.x())),
                            static_cast<int>(std::floor(px.y())));
      }
      if (f == kStart) {
        const cv::Rect2d markers = cv::boundingRect(walker);
        const double grow = 0.15 * markers.height;  // the head top and the feet below the markers
        c->walker_box_px = cv::Rect2d(markers.x - grow, markers.y - grow, markers.width + 2 * grow,
                                      markers.height + 2 * grow);
      }
    }
    const cv::Rect walked = cv::boundingRect(walker);
    const bool walker_left = walked.x + walked.width / 2 < 80;
    c->blob_px = cv::Rect(walker_left ? 144 : 2, 60, 14, 40);
    std::vector<cv::Mat> cut(frames.begin() + kStart, frames.end()), blob;
    for (const cv::Mat& frame : frames) {
      blob.push_back(frame.clone());
      cv::rectangle(blob.back(), c->blob_px, cv::Scalar(250, 250, 250), cv::FILLED);
    }
    c->full = c->cut = c->blob = input;
    c->full.video_path = scratch.File("full.avi");
    c->cut.video_path = scratch.File("cut.avi");
    c->blob.video_path = scratch.File("blob.avi");
    WriteLossless(c->full.video_path, frames, 30.0);
    WriteLossless(c->cut.video_path, cut, 30.0);
    WriteLossless(c->blob.video_path, blob, 30.0);
    return c;
  }();
  return *crowd;
}

TrackOptions SmallOptions(int start_frame) {
  TrackOptions options;
  options.SetResolution(80, 60);
  options.start_frame = start_frame;
  options.max_frames = kTracked;
  return options;
}

TrackResult Track(const TrackOptions& options, const VideoInput& input) {
  const Crowd& crowd = GetCrowd();
  return TrackVideo(options, crowd.model, *crowd.body, input, crowd.init);
}

TEST(TrackPipelinePersonTest, AStartFrameKeepsTheVideosNumbersAndEqualsTheCutVideo) {
  const Crowd& crowd = GetCrowd();
  const TrackResult started = Track(SmallOptions(kStart), crowd.full);
  const TrackResult cut = Track(SmallOptions(0), crowd.cut);
  EXPECT_EQ(started.start_frame, kStart);
  ASSERT_EQ(started.frames.size(), static_cast<size_t>(kTracked));
  ASSERT_EQ(cut.frames.size(), static_cast<size_t>(kTracked));
  for (int f = 0; f < kTracked; ++f) {
    EXPECT_EQ(started.frames[f].frame, kStart + f);
    EXPECT_EQ(cut.frames[f].frame, f);
    EXPECT_EQ(started.frames[f].markers.ToVector(), cut.frames[f].markers.ToVector()) << f;
  }
  // Tracked from frame 0 instead, the same frames' track differs.
  const TrackResult from_zero = Track(SmallOptions(0), crowd.full);
  EXPECT_NE(from_zero.frames[kTracked - 1].markers.ToVector(),
            started.frames[kTracked - 1].markers.ToVector());

  TrackOptions beyond = SmallOptions(kFrames);
  EXPECT_THROW(Track(beyond, crowd.full), Error);
}

TEST(TrackPipelinePersonTest, ThePersonRegionLeavesASecondPersonOut) {
  const Crowd& crowd = GetCrowd();
  TrackOptions boxed = SmallOptions(kStart);
  boxed.person.start_box_px = crowd.walker_box_px;
  boxed.keep_silhouettes = true;
  const TrackResult clean = Track(boxed, crowd.full);
  const TrackResult crowded = Track(boxed, crowd.blob);
  ASSERT_TRUE(crowded.person_region.has_value());
  ASSERT_EQ(crowded.frames.size(), static_cast<size_t>(kTracked));
  for (int f = 0; f < kTracked; ++f) {
    const FrameResult& frame = crowded.frames[f];
    ASSERT_TRUE(frame.person_region_px.has_value());
    // The premise: the region follows the walker and never reaches the blob.
    ASSERT_TRUE((*frame.person_region_px & crowd.blob_px).empty()) << f;
    EXPECT_TRUE(frame.person_present) << f;
    EXPECT_EQ(frame.markers.ToVector(), clean.frames[f].markers.ToVector()) << f;
    EXPECT_EQ(cv::countNonZero(frame.silhouette != clean.frames[f].silhouette), 0) << f;
  }
  // Without the region, the blob is part of the silhouette and moves the track.
  const TrackResult open_clean = Track(SmallOptions(kStart), crowd.full);
  const TrackResult open_crowded = Track(SmallOptions(kStart), crowd.blob);
  bool differs = false;
  for (int f = 1; f < kTracked; ++f) {
    differs = differs ||
              open_crowded.frames[f].markers.ToVector() != open_clean.frames[f].markers.ToVector();
  }
  EXPECT_TRUE(differs) << "the blob never reached the silhouette: the test shows nothing";
}

TEST(TrackPipelinePersonTest, PelvisPxIsTheCameraProjectionOfThePelvisMarker) {
  const Crowd& crowd = GetCrowd();
  TrackOptions options = SmallOptions(kStart);
  options.keep_silhouettes = true;
  const TrackResult result = Track(options, crowd.full);
  const Camera& camera = crowd.full.camera;
  cv::Mat K, dist, R;
  cv::eigen2cv(camera.K, K);
  cv::eigen2cv(Eigen::Matrix<double, 5, 1>(camera.distortion), dist);
  cv::eigen2cv(camera.R, R);
  cv::Mat rvec, tvec = (cv::Mat_<double>(3, 1) << camera.t.x(), camera.t.y(), camera.t.z());
  cv::Rodrigues(R, rvec);
  for (const FrameResult& frame : result.frames) {
    const Eigen::Vector3d& pelvis = frame.markers[MarkerId::kPelvis];
    std::vector<cv::Point2d> projected;
    cv::projectPoints(std::vector<cv::Point3d>{{pelvis.x(), pelvis.y(), pelvis.z()}}, rvec, tvec, K,
                      dist, projected);
    ASSERT_TRUE(frame.pelvis_px.has_value()) << frame.frame;
    EXPECT_NEAR(frame.pelvis_px->x(), projected[0].x, 1e-6) << frame.frame;
    EXPECT_NEAR(frame.pelvis_px->y(), projected[0].y, 1e-6) << frame.frame;
    // The likelihood's silhouette, and an estimate that overlaps it.
    EXPECT_EQ(frame.silhouette.size(), cv::Size(80, 60));
    ASSERT_TRUE(frame.silhouette_iou.has_value());
    EXPECT_GT(*frame.silhouette_iou, 0.3) << frame.frame;
    EXPECT_LE(*frame.silhouette_iou, 1.0) << frame.frame;
  }
}

}  // namespace
}  // namespace llctrack
