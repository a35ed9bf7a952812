// The latent model of the bundled CMU walks (07 trains, 39 validates):
// y -> g -> y by Eq. 6 and by projection on the markers.
#include "llctrack/learn/round_trip.h"

#include <gtest/gtest.h>

#include "llctrack/body/body_model.h"
#include "llctrack/body/subject.h"
#include "llctrack/learn/latent_projection.h"
#include "llctrack/learn/learner.h"
#include "llctrack/learn/training_data.h"
#include "test_paths.h"

namespace llctrack {
namespace {

using testing::AssetPath;

// All five 07 walks at 30 fps (394 frames), the paper's S = 10, d = d' = 3.
class CmuRoundTrip : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::vector<std::string> paths;
    for (const char* clip : {"01", "02", "09", "10", "11"}) {
      paths.push_back(AssetPath(std::string("cmu/amc/07/07_") + clip + ".amc"));
    }
    train_ = new std::vector<MotionClip>(ReadMotionClips(paths, 30.0));
    validate_ = new std::vector<MotionClip>(ReadMotionClips(
        {AssetPath("cmu/amc/39/39_01.amc"), AssetPath("cmu/amc/39/39_09.amc")}, 30.0));
    pose_ = new PoseParameterization(ParameterizeClips(*train_));
    model_ = new LatentModel(LearnLatentModel(StackPoses(*pose_, *train_), LearnOptions{}));
  }
  static void TearDownTestSuite() {
    delete train_;
    delete validate_;
    delete pose_;
    delete model_;
  }
  static RoundTripError Evaluate(const std::vector<MotionClip>& clips, LatentMapping mapping) {
    std::vector<RoundTripError> parts;
    for (const MotionClip& clip : clips) {
      parts.push_back(EvaluateRoundTrip(*model_, *pose_, clip.motion, mapping, clip.path));
    }
    return CombineRoundTrips(parts);
  }
  static std::vector<MotionClip>* train_;
  static std::vector<MotionClip>* validate_;
  static PoseParameterization* pose_;
  static LatentModel* model_;
};
std::vector<MotionClip>* CmuRoundTrip::train_ = nullptr;
std::vector<MotionClip>* CmuRoundTrip::validate_ = nullptr;
PoseParameterization* CmuRoundTrip::pose_ = nullptr;
LatentModel* CmuRoundTrip::model_ = nullptr;

// Measured (this build, seed 1): train 9.7 mm (Eq. 6: 12.4 mm); 39_01 and
// 39_09 31.3 mm (Eq. 6: 57 mm). The best any 07 training pose does on these
// 39 frames, chosen knowing the truth, is 30.5 mm: the bounds leave a margin
// of about a third and sit well below what a mean pose gives (90 mm).
TEST_F(CmuRoundTrip, TrainingWalksComeBackWithinAFewCentimetres) {
  const RoundTripError projected = Evaluate(*train_, LatentMapping::kMarkerProjection);
  const RoundTripError eq6 = Evaluate(*train_, LatentMapping::kEquation6);
  EXPECT_EQ(projected.frames, 394);
  EXPECT_LT(projected.marker_mm, 15.0);
  EXPECT_LT(eq6.marker_mm, 18.0);
  EXPECT_LT(eq6.rms_deg, 3.0);
}

TEST_F(CmuRoundTrip, AnotherSubjectsWalksComeBackThroughTheMarkerProjection) {
  const RoundTripError projected = Evaluate(*validate_, LatentMapping::kMarkerProjection);
  const RoundTripError eq6 = Evaluate(*validate_, LatentMapping::kEquation6);
  EXPECT_LT(projected.marker_mm, 40.0);
  // The projection minimises the marker distance Eq. 6 ignores.
  EXPECT_LT(projected.marker_mm, eq6.marker_mm);
  for (double mm : projected.per_frame_marker_mm) EXPECT_TRUE(std::isfinite(mm));
}

// Independent check of the projection: a pose the model can produce exactly
// (the reconstruction of a latent point) projects to a latent point that
// reproduces its markers, whatever the start.
TEST_F(CmuRoundTrip, ProjectionRecoversPosesOnTheManifold) {
  const Motion& motion = (*validate_)[0].motion;
  const BodyModel body(motion.skeleton, *pose_, DefaultSubject(motion.skeleton));
  std::vector<PoseState> states = pose_->PoseStates(motion);
  const Eigen::MatrixXd latent = model_->Embed(StackPoses(*pose_, {(*train_)[0]}));
  for (int n = 0; n < 10; ++n) {
    PoseState state = states[n];
    state.y = model_->Reconstruct(latent.row(5 * n)).row(0).transpose();
    const Eigen::VectorXd g = ProjectToLatent(*model_, body, state);
    PoseState back = state;
    back.y = model_->Reconstruct(g.transpose()).row(0).transpose();
    Markers want, got;
    body.Pose(state, nullptr, &want);
    body.Pose(back, nullptr, &got);
    for (int m = 0; m < kNumMarkers; ++m) {
      EXPECT_LT((want.positions_mm[m] - got.positions_mm[m]).norm(), 1.0) << "frame " << n;
    }
  }
}

TEST_F(CmuRoundTrip, BatchProjectionEqualsOneAtATime) {
  const Motion& motion = (*validate_)[1].motion;
  const BodyModel body(motion.skeleton, *pose_, DefaultSubject(motion.skeleton));
  std::vector<PoseState> states = pose_->PoseStates(motion);
  states.resize(16);
  const Eigen::MatrixXd batch = ProjectToLatent(*model_, body, states);
  for (size_t n = 0; n < states.size(); ++n) {
    EXPECT_EQ(batch.row(n), ProjectToLatent(*model_, body, states[n]).transpose());
  }
}

}  // namespace
}  // namespace llctrack
