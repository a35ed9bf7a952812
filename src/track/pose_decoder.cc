#include "llctrack/track/pose_decoder.h"

#include "llctrack/learn/latent_projection.h"
#include "llctrack/util/error.h"

namespace llctrack {

Eigen::MatrixXd JointAngleDecoder::Decode(const Eigen::MatrixXd& coordinates) const {
  LLCTRACK_CHECK(coordinates.rows() == dims_);
  return coordinates;
}

Eigen::VectorXd JointAngleDecoder::Encode(const Eigen::VectorXd& y) const {
  LLCTRACK_CHECK(y.size() == dims_);
  return y;
}

// The learn module works with one pose / latent point per ROW; the trackers
// with one hypothesis per column.
Eigen::MatrixXd LlcDecoder::Decode(const Eigen::MatrixXd& coordinates) const {
  LLCTRACK_CHECK(coordinates.rows() == model_.latent_dim());
  return model_.Reconstruct(coordinates.transpose()).transpose();
}

Eigen::VectorXd LlcDecoder::Encode(const Eigen::VectorXd& y) const {
  LLCTRACK_CHECK(y.size() == model_.dim());
  if (body_ == nullptr) return model_.Embed(y.transpose()).row(0).transpose();
  // Both bodies are placed by the same pelvis and heading, so the fit does
  // not depend on them.
  PoseState state;
  state.y = y;
  return ProjectToLatent(model_, *body_, state);
}

Eigen::MatrixXd GplvmDecoder::Decode(const Eigen::MatrixXd& coordinates) const {
  LLCTRACK_CHECK(coordinates.rows() == model_.LatentDims());
  return model_.MeanPose(coordinates.transpose()).transpose();
}

Eigen::VectorXd GplvmDecoder::Encode(const Eigen::VectorXd& y) const {
  LLCTRACK_CHECK(y.size() == model_.PoseDims());
  return model_.ProjectPose(y);
}

}  // namespace llctrack
