// How a tracking method's pose coordinates (rows 4.. of the tracker state,
// track/tracker.h) become joint angles y, and back:
//   * JointAngleDecoder — the plain particle filters track y itself;
//   * LlcDecoder        — MHT tracks the LLC latent point g: y = E[y | g]
//                         (LatentModel::Reconstruct); g of a known pose by
//                         the marker projection (learn/latent_projection.h)
//                         when a body model is given, else Eq. (6);
//   * GplvmDecoder      — GPLVM-PF tracks the GPLVM latent x: y = GP mean
//                         (Gplvm::MeanPose), x = Gplvm::ProjectPose(y).
// Decoding is batched: k x N coordinates (one hypothesis per column) ->
// D x N joint angles in radians (body/pose_vector.h order).
// Decoders keep a reference to their model, which must outlive them.
#pragma once

#include <Eigen/Core>

#include "llctrack/body/body_model.h"
#include "llctrack/learn/gplvm.h"
#include "llctrack/learn/latent_model.h"

namespace llctrack {

class PoseDecoder {
 public:
  virtual ~PoseDecoder() = default;
  virtual int coordinate_dims() const = 0;  // k, the tracked pose dims
  virtual int pose_dims() const = 0;        // D
  // k x N -> D x N.
  virtual Eigen::MatrixXd Decode(const Eigen::MatrixXd& coordinates) const = 0;
  // The coordinates of a known pose y (D) — for initialisation from init.json.
  virtual Eigen::VectorXd Encode(const Eigen::VectorXd& y) const = 0;
};

class JointAngleDecoder : public PoseDecoder {
 public:
  explicit JointAngleDecoder(int pose_dims) : dims_(pose_dims) {}
  int coordinate_dims() const override { return dims_; }
  int pose_dims() const override { return dims_; }
  Eigen::MatrixXd Decode(const Eigen::MatrixXd& coordinates) const override;
  Eigen::VectorXd Encode(const Eigen::VectorXd& y) const override;

 private:
  int dims_;
};

class LlcDecoder : public PoseDecoder {
 public:
  // With `body` (built on the model's pose parameterisation; outliving the
  // decoder), Encode fits g to the pose's 15 body markers (ProjectToLatent,
  // learn/latent_projection.h; why: docs/decisions/track_llc_encoding.md).
  // Without a body, Encode is Eq. (6).
  explicit LlcDecoder(const LatentModel& model, const BodyModel* body = nullptr)
      : model_(model), body_(body) {}
  int coordinate_dims() const override { return model_.latent_dim(); }
  int pose_dims() const override { return model_.dim(); }
  Eigen::MatrixXd Decode(const Eigen::MatrixXd& coordinates) const override;
  Eigen::VectorXd Encode(const Eigen::VectorXd& y) const override;

 private:
  const LatentModel& model_;
  const BodyModel* body_;
};

class GplvmDecoder : public PoseDecoder {
 public:
  explicit GplvmDecoder(const Gplvm& model) : model_(model) {}
  int coordinate_dims() const override { return model_.LatentDims(); }
  int pose_dims() const override { return model_.PoseDims(); }
  Eigen::MatrixXd Decode(const Eigen::MatrixXd& coordinates) const override;
  Eigen::VectorXd Encode(const Eigen::VectorXd& y) const override;

 private:
  const Gplvm& model_;
};

}  // namespace llctrack
