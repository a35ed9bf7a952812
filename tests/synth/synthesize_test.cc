#include "llctrack/synth/synthesize.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "llctrack/body/body_model.h"
#include "llctrack/body/init_pose.h"
#include "llctrack/body/subject.h"
#include "llctrack/mocap/asf_amc.h"
#include "llctrack/mocap/bvh.h"
#include "llctrack/render/renderer.h"
#include "llctrack/synth/clip_manifest.h"
#include "llctrack/util/atomic_file.h"
#include "llctrack/util/error.h"
#include "llctrack/util/json_io.h"
#include "test_paths.h"

namespace llctrack {
namespace {

namespace fs = std::filesystem;
using testing::AssetPath;

const Motion& Walk39() {
  static const Motion motion = ReadAsfAmc(AssetPath("cmu/amc/39/39_01.amc"));
  return motion;
}

SynthOptions SmallOptions(int frames, int width, int height) {
  SynthOptions options;
  options.max_frames = frames;
  options.rig.width = width;
  options.rig.height = height;
  options.seed = 7;
  return options;
}

// |frame - background| > threshold in any channel, cleaned by an opening
// (isolated noise) and a closing (small holes): what a tracker's background
// subtraction would see.
cv::Mat SubtractBackground(const cv::Mat& frame, const cv::Mat& background) {
  cv::Mat difference;
  cv::absdiff(frame, background, difference);
  std::vector<cv::Mat> channels;
  cv::split(difference, channels);
  cv::Mat largest = cv::max(cv::max(channels[0], channels[1]), channels[2]);
  cv::Mat mask = largest > 30;
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3));
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN, kernel);
  cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, kernel);
  return mask;
}

double IoU(const cv::Mat& a, const cv::Mat& b) {
  const double both = cv::countNonZero(a & b);
  const double either = cv::countNonZero(a | b);
  return either > 0 ? both / either : 0.0;
}

std::vector<Eigen::Vector3d> FrameMarkers(const MarkerTable& table, int frame) {
  return table.positions[frame];
}

std::string TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() /
                       ("llctrack_synth_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir.string();
}

TEST(SynthSceneTest, FullClipHasTheVideoFrameCountAndEveryoneInView) {
  SynthOptions options;  // defaults: 4 cameras, 640x480, 30 fps
  const SynthScene scene = PrepareScene(Walk39(), options);
  // 378 frames at 120 fps -> ceil(378 * 30 / 120) = 95 at 30 fps.
  EXPECT_EQ(scene.NumFrames(), 95);
  ASSERT_EQ(scene.cameras.size(), 4u);
  const MarkerTable truth = TruthMarkers(scene);
  ASSERT_EQ(truth.NumFrames(), 95);
  ASSERT_EQ(truth.NumMarkers(), 15);
  for (const Camera& camera : scene.cameras) {
    EXPECT_EQ(camera.width, 640);
    const double lens = camera.CenterInWorld().y();
    EXPECT_GT(lens, 1300.0);
    EXPECT_LT(lens, 1400.0);
    for (int f = 0; f < truth.NumFrames(); ++f)
      EXPECT_TRUE(AllPointsInView(camera, FrameMarkers(truth, f), 20.0))
          << camera.name << " frame " << f;
  }
  // The mocap's walk: subject 39 walks about 4.7 m; the cameras stand a
  // sensible distance away, not kilometres.
  for (const Camera& camera : scene.cameras) {
    const double distance = (camera.CenterInWorld() - truth.positions[47][0]).norm();
    EXPECT_GT(distance, 2500.0);
    EXPECT_LT(distance, 12000.0);
  }
}

// One small clip shared by the tests below (rendering is the slow part).
class SynthClipTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    clip_ = new SynthClip(GenerateClip(Walk39(), SmallOptions(10, 320, 240)));
  }
  static void TearDownTestSuite() {
    delete clip_;
    clip_ = nullptr;
  }
  static SynthClip* clip_;
};
SynthClip* SynthClipTest::clip_ = nullptr;

TEST_F(SynthClipTest, FramesHaveTheRightCountAndSize) {
  ASSERT_EQ(clip_->frames.size(), 4u);
  for (const auto& camera_frames : clip_->frames) {
    ASSERT_EQ(camera_frames.size(), 10u);
    for (const cv::Mat& frame : camera_frames) {
      EXPECT_EQ(frame.type(), CV_8UC3);
      EXPECT_EQ(frame.size(), cv::Size(320, 240));
    }
  }
}

TEST_F(SynthClipTest, WholeBodyInViewInEveryFrame) {
  ClipRenderer renderer(clip_->scene, SmallOptions(10, 320, 240));
  for (size_t c = 0; c < clip_->scene.cameras.size(); ++c) {
    const Camera& camera = clip_->scene.cameras[c];
    for (int f = 0; f < clip_->scene.NumFrames(); f += 3) {
      EXPECT_TRUE(AllPointsInView(camera, FrameMarkers(clip_->truth_markers, f), 5.0));
      // The drawn person, not only the markers, stays off the image border.
      const cv::Mat coverage = renderer.RenderLayers(static_cast<int>(c), f).coverage;
      const cv::Rect inner(2, 2, coverage.cols - 4, coverage.rows - 4);
      cv::Mat border = coverage.clone();
      border(inner).setTo(0);
      EXPECT_EQ(cv::countNonZero(border), 0) << camera.name << " frame " << f;
      EXPECT_GT(cv::countNonZero(coverage > 0.5), 500);
    }
  }
}

TEST_F(SynthClipTest, BackgroundSubtractionFindsThePerson) {
  ClipRenderer renderer(clip_->scene, SmallOptions(10, 320, 240));
  for (size_t c = 0; c < clip_->scene.cameras.size(); ++c) {
    const Camera& camera = clip_->scene.cameras[c];
    for (int f : {0, 4, 9}) {
      const cv::Mat observed = SubtractBackground(clip_->frames[c][f], clip_->backgrounds[c]);
      const cv::Mat exact = renderer.RenderLayers(static_cast<int>(c), f).coverage > 0.5;
      EXPECT_GE(IoU(observed, exact), 0.8) << camera.name << " frame " << f;
      // The truth markers fall on the person seen in the image.
      cv::Mat grown;
      cv::dilate(observed, grown, cv::Mat(), cv::Point(-1, -1), 2);
      for (const Eigen::Vector3d& marker : FrameMarkers(clip_->truth_markers, f)) {
        const Eigen::Vector2d px = camera.Project(marker);
        EXPECT_GT(grown.at<unsigned char>(static_cast<int>(std::lround(px.y())),
                                          static_cast<int>(std::lround(px.x()))),
                  0)
            << camera.name << " frame " << f << " marker at " << px.transpose();
      }
    }
  }
}

// The tracker's own model (cylinders, DefaultSubject) of the truth pose
// covers much the same pixels as the differently shaped synthetic person.
TEST_F(SynthClipTest, SilhouetteMatchesTheTrackerCylinderModel) {
  const Skeleton& skeleton = clip_->scene.motion.skeleton;
  const BodyModel model(skeleton, PoseParameterization::ForSkeleton(skeleton),
                        DefaultSubject(skeleton));
  GlContext context;
  Renderer renderer(context);
  for (size_t c = 0; c < clip_->scene.cameras.size(); ++c) {
    const Camera& camera = clip_->scene.cameras[c];
    for (int f : {0, 9}) {
      BodyGeometry body;
      model.PoseChannels(clip_->scene.motion.frames.row(f).transpose(), &body, nullptr);
      const cv::Mat cylinders =
          renderer.Render(body, camera, camera.width, camera.height).silhouette > 0;
      const cv::Mat observed = SubtractBackground(clip_->frames[c][f], clip_->backgrounds[c]);
      // About 0.8 measured; the shapes differ by design (hands, shoes, hair, jitter).
      EXPECT_GE(IoU(observed, cylinders), 0.7) << camera.name << " frame " << f;
    }
  }
}

TEST_F(SynthClipTest, BackgroundIsStaticAndNoiseIsAdded) {
  // Far from the person the frame is the background plus noise and flicker only.
  const cv::Mat& background = clip_->backgrounds[0];
  const cv::Rect corner(0, 0, 40, 30);
  for (int f : {0, 9}) {
    cv::Mat diff;
    cv::absdiff(clip_->frames[0][f](corner), background(corner), diff);
    const double mean = cv::mean(diff.reshape(1))[0];
    EXPECT_GT(mean, 0.5);   // sensor noise is there
    EXPECT_LT(mean, 12.0);  // but the scene did not change
  }
}

TEST_F(SynthClipTest, SameSeedSameFramesOtherSeedOtherPerson) {
  const SynthOptions options = SmallOptions(10, 320, 240);
  ClipRenderer renderer(clip_->scene, options);
  EXPECT_EQ(cv::norm(renderer.RenderFrame(0, 0), clip_->frames[0][0], cv::NORM_INF), 0.0);
  const SynthScene again = PrepareScene(Walk39(), options);
  EXPECT_TRUE(again.cameras[2].R.isApprox(clip_->scene.cameras[2].R, 0.0));
  EXPECT_EQ(again.shape.thigh_top_radius, clip_->scene.shape.thigh_top_radius);
  SynthOptions other = options;
  other.seed = 8;
  const SynthScene different = PrepareScene(Walk39(), other);
  EXPECT_NE(different.shape.thigh_top_radius, clip_->scene.shape.thigh_top_radius);
}

TEST_F(SynthClipTest, MotionBlurSoftensMovingEdges) {
  SynthOptions sharp = SmallOptions(10, 320, 240);
  sharp.supersample = 1;
  SynthOptions blurred = sharp;
  blurred.motion_blur = true;
  ClipRenderer sharp_renderer(clip_->scene, sharp);
  ClipRenderer blurred_renderer(clip_->scene, blurred);
  const cv::Mat a = sharp_renderer.RenderLayers(0, 5).coverage;
  const cv::Mat b = blurred_renderer.RenderLayers(0, 5).coverage;
  const auto partial = [](const cv::Mat& m) { return cv::countNonZero((m > 0.05) & (m < 0.95)); };
  EXPECT_EQ(partial(a), 0);  // no supersampling, no blur: every pixel in or out
  EXPECT_GT(partial(b), 100);
  // The blurred person is still where the sharp one is.
  EXPECT_GT(IoU(a > 0.5, b > 0.5), 0.8);
}

TEST_F(SynthClipTest, ShadowDarkensTheGroundOnly) {
  SynthOptions options = SmallOptions(10, 320, 240);
  options.shadow = true;
  ClipRenderer renderer(clip_->scene, options);
  const ClipRenderer::Layers layers = renderer.RenderLayers(1, 3);
  const cv::Mat& background = renderer.Background(1);
  cv::Mat darker;
  cv::Mat ratio;
  cv::cvtColor(layers.clean_bgr, darker, cv::COLOR_BGR2GRAY);
  cv::Mat bg_gray;
  cv::cvtColor(background, bg_gray, cv::COLOR_BGR2GRAY);
  const cv::Mat outside = layers.coverage < 0.01;
  const cv::Mat shadowed = (darker < 0.85 * bg_gray) & outside;
  EXPECT_GT(cv::countNonZero(shadowed), 100);
  // Never brighter than the empty scene, and only below the person's waist.
  EXPECT_EQ(cv::countNonZero((darker > bg_gray + 1e-4) & outside), 0);
  int lowest_person_row = 0;
  for (int r = 0; r < layers.coverage.rows; ++r)
    if (cv::countNonZero(layers.coverage.row(r) > 0.5) > 0) lowest_person_row = r;
  int highest_shadow_row = layers.coverage.rows;
  for (int r = layers.coverage.rows - 1; r >= 0; --r)
    if (cv::countNonZero(shadowed.row(r)) > 0) highest_shadow_row = r;
  EXPECT_GT(highest_shadow_row, lowest_person_row - 60);
}

TEST_F(SynthClipTest, DistortedCameraDrawsThePersonWhereProjectSaysSo) {
  Camera camera = clip_->scene.cameras[0];
  camera.name = "wide";
  camera.distortion << -0.25, 0.05, 0.0, 0.0, 0.0;
  SynthOptions options = SmallOptions(10, 320, 240);
  options.cameras = {camera};
  const SynthScene scene = PrepareScene(Walk39(), options);
  EXPECT_TRUE(scene.partial_view_cameras.empty());  // barrel distortion pulls points inwards
  ClipRenderer renderer(scene, options);
  const cv::Mat coverage = renderer.RenderLayers(0, 2).coverage > 0.3;
  cv::Mat grown;
  cv::dilate(coverage, grown, cv::Mat(), cv::Point(-1, -1), 1);
  const MarkerTable truth = TruthMarkers(scene);
  for (const Eigen::Vector3d& marker : FrameMarkers(truth, 2)) {
    const Eigen::Vector2d distorted = camera.Project(marker);
    EXPECT_GT(grown.at<unsigned char>(static_cast<int>(std::lround(distorted.y())),
                                      static_cast<int>(std::lround(distorted.x()))),
              0);
  }
}

TEST(SynthFilesTest, WritesEveryFileAndIsDeterministic) {
  SynthOptions options = SmallOptions(6, 160, 120);
  options.rig.num_cameras = 2;
  options.source_path = "39_01.amc";
  const std::string dir_a = TempDir("a"), dir_b = TempDir("b");
  const SynthSummary summary = SynthesizeClip(Walk39(), options, dir_a);
  SynthesizeClip(Walk39(), options, dir_b);
  ASSERT_EQ(summary.num_frames, 6);
  ASSERT_EQ(summary.camera_folders, (std::vector<std::string>{"cam0", "cam1"}));

  const nlohmann::json manifest = ReadJsonFile(dir_a + "/manifest.json");
  EXPECT_EQ(manifest["num_frames"], 6);
  EXPECT_EQ(manifest["fps"], 30.0);
  EXPECT_EQ(manifest["seed"], 7);
  // Source paths are made absolute (track reads the skeleton from any folder).
  EXPECT_EQ(manifest["source"]["mocap"],
            (std::filesystem::current_path() / "39_01.amc").lexically_normal().string());
  EXPECT_EQ(manifest["source"]["frames"], 378);
  EXPECT_FALSE(manifest["llctrack_version"].get<std::string>().empty());
  // The typed reader covers every key the writer wrote.
  EXPECT_EQ(ReadClipManifest(dir_a + "/manifest.json").ToJson(), manifest);
  ASSERT_EQ(manifest["cameras"].size(), 2u);
  for (int c = 0; c < 2; ++c) {
    const nlohmann::json& entry = manifest["cameras"][c];
    const std::string video = dir_a + "/" + entry["video"].get<std::string>();
    cv::VideoCapture capture(video);
    ASSERT_TRUE(capture.isOpened()) << video;
    int frames = 0;
    cv::Mat frame;
    while (capture.read(frame)) {
      EXPECT_EQ(frame.size(), cv::Size(160, 120));
      ++frames;
    }
    EXPECT_EQ(frames, 6) << video;
    const Camera camera = ReadCameraYaml(dir_a + "/" + entry["camera"].get<std::string>());
    EXPECT_EQ(camera.width, 160);
    const cv::Mat background = cv::imread(dir_a + "/" + entry["background"].get<std::string>());
    EXPECT_EQ(background.size(), cv::Size(160, 120));
  }
  const MarkerTable truth = ReadMarkerCsv(dir_a + "/truth_markers.csv");
  EXPECT_EQ(truth.NumFrames(), 6);
  EXPECT_EQ(truth.marker_names, MarkerNames());
  EXPECT_EQ(ReadBvh(dir_a + "/poses.bvh").NumFrames(), 6);
  const Subject subject = ReadSubjectJson(dir_a + "/subject.json");
  std::string why;
  EXPECT_TRUE(subject.Matches(Walk39().skeleton, &why)) << why;
  const PoseParameterization pose = PoseParameterization::ForSkeleton(Walk39().skeleton);
  const PoseState init = ReadInitJson(dir_a + "/init.json", pose);
  EXPECT_TRUE(init.pelvis_mm.isApprox(truth.positions[0][0], 1e-3));  // marker 0 = pelvis

  for (const char* file : {"truth_markers.csv", "truth_pose.csv", "init.json", "subject.json",
                           "poses.bvh", "manifest.json", "cam1/camera.yaml", "cam1/background.png"})
    EXPECT_EQ(ReadFileToString(dir_a + "/" + file), ReadFileToString(dir_b + "/" + file)) << file;
  cv::Mat first_a, first_b;
  cv::VideoCapture(dir_a + "/cam0/video.mp4").read(first_a);
  cv::VideoCapture(dir_b + "/cam0/video.mp4").read(first_b);
  ASSERT_FALSE(first_a.empty());
  EXPECT_EQ(cv::norm(first_a, first_b, cv::NORM_INF), 0.0);
  fs::remove_all(dir_a);
  fs::remove_all(dir_b);
}

TEST(SynthFilesTest, BadInputLeavesNoOutputFolder) {
  const std::string dir = TempDir("missing");
  EXPECT_THROW(SynthesizeMocapFile(AssetPath("cmu/amc/39/no_such.amc"), "", SynthOptions(), dir),
               Error);
  EXPECT_FALSE(fs::exists(dir));

  // A truncated AMC (the last frame cut in the middle of a line).
  const std::string broken_dir = TempDir("broken_input");
  fs::create_directories(broken_dir);
  fs::copy_file(AssetPath("cmu/amc/39/39.asf"), broken_dir + "/39.asf");
  const std::string amc = ReadFileToString(AssetPath("cmu/amc/39/39_01.amc"));
  std::ofstream(broken_dir + "/39_01.amc") << amc.substr(0, amc.size() / 2) << "lfoot abc\n";
  EXPECT_THROW(SynthesizeMocapFile(broken_dir + "/39_01.amc", "", SynthOptions(), dir), Error);
  EXPECT_FALSE(fs::exists(dir));

  Motion empty = Walk39();
  empty.frames.resize(0, empty.frames.cols());
  EXPECT_THROW(SynthesizeClip(empty, SynthOptions(), dir), Error);
  EXPECT_FALSE(fs::exists(dir));

  // An existing output folder survives a failed run untouched.
  fs::create_directories(dir);
  std::ofstream(dir + "/keep.txt") << "old";
  SynthOptions bad;
  bad.fps = -1;
  EXPECT_THROW(SynthesizeClip(Walk39(), bad, dir), Error);
  EXPECT_EQ(ReadFileToString(dir + "/keep.txt"), "old");
  for (const auto& entry : fs::directory_iterator(fs::path(dir).parent_path()))
    EXPECT_EQ(entry.path().filename().string().find(".llctrack_synth_test_missing"),
              std::string::npos)
        << "staging left behind: " << entry.path();
  fs::remove_all(dir);
  fs::remove_all(broken_dir);
}

TEST(SynthFilesTest, GivenCameraThatMissesThePersonIsReported) {
  SynthOptions options = SmallOptions(3, 96, 72);
  Camera narrow = LookAtCamera(Eigen::Vector3d(0, 1350, -3000), Eigen::Vector3d(0, 900, 0), 96, 72,
                               10.0);  // a telephoto that sees a hand's width
  narrow.name = "narrow";
  options.cameras = {narrow};
  EXPECT_EQ(PrepareScene(Walk39(), options).partial_view_cameras,
            std::vector<std::string>{"narrow"});
}

TEST(SynthFilesTest, OptionsAreChecked) {
  std::string why;
  SynthOptions options;
  EXPECT_TRUE(options.Check(&why)) << why;
  options.supersample = 9;
  EXPECT_FALSE(options.Check(&why));
  options = SynthOptions();
  Camera one =
      LookAtCamera(Eigen::Vector3d(0, 1300, -5000), Eigen::Vector3d(0, 900, 0), 64, 48, 50);
  one.name = "same";
  options.cameras = {one, one};
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("same"), std::string::npos);
  options.cameras = {one};
  options.cameras[0].name = "../up";
  EXPECT_FALSE(options.Check(&why));
}

}  // namespace
}  // namespace llctrack
