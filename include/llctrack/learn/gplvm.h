// Gaussian Process Latent Variable Model (GPLVM; Lawrence, NIPS 2003 and JMLR
// 2005) for the GPLVM particle-filter baseline the paper compares against
// (Tian, Li & Sclaroff 2005, the paper's ref. [24], Sec. 4): a low-dimensional
// latent space the particles live in, and a smooth GP mapping back to poses.
//
// Model. Training poses y_n (rows of Y, N x D, radians; body/pose_vector.h)
// are centred and optionally scaled, y~_n = (y_n - mean) ./ scale, and every
// column of Y~ is a draw from a GP over latent points x_n (rows of X, N x q):
//     y~_:d ~ N(0, K + w I),   K_nm = a exp(-g/2 |x_n - x_m|^2) + b       (1)
// i.e. the kernel k(x, x') = a exp(-g/2 |x - x'|^2) + b + delta(x, x') w
// (RBF + bias + white noise). X has the prior N(0, I) per point.
//
// Sparse approximation. The full GP costs O(N^3) per objective evaluation;
// instead K is replaced by the DTC / projected-process approximation (Seeger
// et al. 2003; Lawrence, "Learning for larger datasets with the GPLVM", 2007)
//     K ~= K_fu K_uu^-1 K_uf                                              (2)
// through an active set U = X[I] (M x q): the latent points of M training
// frames I, chosen by farthest-point selection on the initial latents, so an
// evaluation costs O(N M^2). The active points move with X. Tying them to
// data matters: free inducing inputs let DTC drift them off the data, where
// the fit stays good but Q underestimates K and the predictive variance at
// the data becomes meaningless (docs/decisions/learn_gplvm_active_set.md).
//
// Training minimises the negative log posterior of X and the log kernel
// parameters (ln a, ln g, ln b, ln(w - w_floor)):
//     F = D/2 ln|Q + wI| + 1/2 tr((Q + wI)^-1 Y~ Y~^T) + ND/2 ln 2pi
//         + 1/2 sum_n |x_n|^2,        Q = K_fu K_uu^-1 K_uf              (3)
// by L-BFGS from a probabilistic-PCA initialisation of X (Lawrence 2005,
// Sec. 3). w_floor = 1e-6 x the mean per-component variance of Y~ keeps the
// noise variance positive.
//
// Scaling. By default scale = 1: every component of y is an angle in radians,
// so squared errors are commensurate across components and the tracker's
// error is measured in those units. Scaling each component to unit variance
// would give a near-constant channel the weight of the hip swing and make the
// isotropic noise w mean different angles per channel
// (docs/decisions/learn_gplvm_scaling.md).
// GplvmOptions::scale_to_unit_variance turns it on for data whose components have
// different units.
//
// Time. Rows are frames; sequence_lengths (TrainGplvm) says where one clip ends and the next
// starts, so the latent dynamics statistics (LatentDynamics) never pair frames of different
// clips. Displacements are per frame at the data's frame rate (for the trackers at 30 fps). The
// GPLVM keeps dissimilar poses apart but not similar poses together (Lawrence &
// Quinonero-Candela 2006): a walk's smooth latent loop can tear into pieces as training goes
// on. GplvmOptions::back_constraint_width > 0 keeps it whole (tests/learn/gplvm_test.cc,
// FitsCmuWalkingAndGeneralisesToAnotherClip; docs/decisions/learn_gplvm_back_constraints.md).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace llctrack {

// k(x, x') = rbf_variance * exp(-inverse_width / 2 * |x - x'|^2) + bias
//            + [x == x'] * noise_variance      (all in scaled pose units^2)
struct GplvmKernel {
  double rbf_variance = 1;    // a
  double inverse_width = 1;   // g, 1 / length_scale^2 in latent units
  double bias = 0;            // b
  double noise_variance = 0;  // w; rad^2 when the pose scale is 1
};

struct GplvmOptions {
  // q, the latent dimension (Tian et al. 2005: 3).
  int latent_dim = 3;
  // M, the number of active (inducing) training frames of the DTC
  // approximation (Eq. 2); in [1, training frames]. Training costs O(N M^2)
  // per evaluation (docs/decisions/learn_gplvm_active_set.md).
  int active_set = 100;
  // L-BFGS iterations at most (Lawrence's GPLVM code runs 1000 by default).
  int iterations = 1000;
  // Seeds the choice of the first active frame (the rest follow by
  // farthest-point selection); everything else is deterministic.
  std::uint64_t seed = 0;
  // See "Scaling" above. false: scale = 1.
  bool scale_to_unit_variance = false;
  // Back constraints (Lawrence & Quinonero-Candela, ICML 2006). 0: off, the
  // plain GPLVM of Tian et al. > 0: X = K_y A, K_y an RBF kernel on the
  // scaled poses whose length scale is this fraction of the data's RMS
  // distance between two poses, sqrt(2 tr Cov(Y~)); similar poses then get
  // nearby latent points. The plain GPLVM tears a walk's latent trajectory
  // into pieces (see "Time" above); costs N x N memory (8 N^2 bytes).
  double back_constraint_width = 0;

  bool Check(std::string* error) const;
};

struct GplvmSummary {
  // Eq. 3 at the PCA initialisation and at the end (nats, whole data set).
  double initial_objective = 0;
  double final_objective = 0;
  int iterations = 0;
  int evaluations = 0;
  // The optimiser met a tolerance before the iteration limit.
  bool converged = false;
  std::string message;
  // sqrt(mean over all N x D entries of (MeanPose(X) - Y)^2), in Y's units.
  double reconstruction_rms = 0;
  // sqrt(mean over all entries of (Y - mean)^2): the error of predicting the
  // mean pose, for comparison.
  double data_rms = 0;
  double seconds = 0;
};

// Frame-to-frame statistics of the training latent trajectory, for a particle
// filter's latent dynamics. Over every pair of consecutive frames t, t+1 of
// the same sequence, d_t = x_{t+1} - x_t (per frame); over every triple of the
// same sequence, the constant-velocity residual a_t = x_{t+1} - 2 x_t + x_{t-1}.
// Covariances are maximum-likelihood (divide by the count). A count of 0 (no
// sequence long enough) leaves the mean and covariance zero.
struct LatentDynamics {
  Eigen::VectorXd displacement_mean;        // q
  Eigen::MatrixXd displacement_covariance;  // q x q
  int displacement_count = 0;
  Eigen::VectorXd acceleration_mean;        // q
  Eigen::MatrixXd acceleration_covariance;  // q x q
  int acceleration_count = 0;
};

// `latent` is N x q with rows in time order; `sequence_lengths` (each >= 1)
// must sum to N (LLCTRACK_CHECK: callers validate user input first).
LatentDynamics ComputeLatentDynamics(const Eigen::MatrixXd& latent,
                                     const std::vector<int>& sequence_lengths);

class Gplvm;

// The layout version of Gplvm::ToJson's object, also the standalone file's
// "version", and the section name for embedding a GPLVM in the model file
// (learn/model_file.h):
//   file.Set({kGplvmSectionName, kGplvmJsonVersion, gplvm.ToJson()});
//   Gplvm::FromJson(file.Require(kGplvmSectionName, kGplvmJsonVersion, path).content, path);
inline constexpr const char* kGplvmSectionName = "gplvm";
inline constexpr int kGplvmJsonVersion = 1;

// Trains on Y (N x D, finite, N >= options.active_set, D >= latent_dim,
// not constant). The first form treats Y as one sequence. Deterministic for a
// given seed. Throws llctrack::Error for invalid options or data, or when
// sequence_lengths does not partition the N rows. Polls StopRequested()
// (util/signals.h) between objective evaluations.
Gplvm TrainGplvm(const Eigen::MatrixXd& Y, const GplvmOptions& options,
                 GplvmSummary* summary = nullptr);
Gplvm TrainGplvm(const Eigen::MatrixXd& Y, const std::vector<int>& sequence_lengths,
                 const GplvmOptions& options, GplvmSummary* summary = nullptr);

// A trained GPLVM. Latent arguments are B x q (one latent point per row),
// pose arguments and results B x D in the training data's units (radians).
class Gplvm {
 public:
  Gplvm() = default;  // empty: LatentDims() == 0

  int LatentDims() const { return static_cast<int>(latent_.cols()); }
  int PoseDims() const { return static_cast<int>(pose_mean_.size()); }
  int NumTrainingPoints() const { return static_cast<int>(latent_.rows()); }
  int ActiveSetSize() const { return static_cast<int>(active_set_.rows()); }

  // GP predictive mean: row b = mean + scale .* (k_u(x_b)^T weights), where
  // k_u(x) = [k(x, u_m)]_m. B x q -> B x D.
  Eigen::MatrixXd MeanPose(const Eigen::MatrixXd& latent) const;

  // sigma^2(x_b) = a + b - k_u^T (K_uu^-1 - (K_uu + K_uf K_fu / w)^-1) k_u + w
  // (DTC predictive variance, noise included): the variance of every scaled
  // pose component, so component d has variance pose_scale(d)^2 sigma^2.
  // About w at the training data, rising to a + b + w far from it; always
  // >= w. B x q -> B.
  Eigen::VectorXd PredictiveVariance(const Eigen::MatrixXd& latent) const;

  // -ln p(y_b | x_b) under N(MeanPose(x_b), diag(scale^2) sigma^2(x_b)), in
  // nats (the latent prior 1/2 |x|^2 is not included). B x q, B x D -> B.
  Eigen::VectorXd NegLogLikelihood(const Eigen::MatrixXd& latent,
                                   const Eigen::MatrixXd& poses) const;

  // The latent point that best explains `pose` (D): minimises
  // -ln p(pose | x) + 1/2 |x|^2 by L-BFGS from the training latent point whose
  // mean pose is closest. For initialising a tracker from a known pose.
  Eigen::VectorXd ProjectPose(const Eigen::VectorXd& pose) const;

  // Training latent points X, N x q, row n = frame n of the training data.
  const Eigen::MatrixXd& latent_points() const { return latent_; }
  // Active latent points U = latent_points()[active_indices()], M x q.
  const Eigen::MatrixXd& active_set() const { return active_set_; }
  // I: the training frames of the active set, M distinct indices < N.
  const std::vector<int>& active_indices() const { return active_indices_; }
  const Eigen::VectorXd& pose_mean() const { return pose_mean_; }    // D
  const Eigen::VectorXd& pose_scale() const { return pose_scale_; }  // D, > 0
  const GplvmKernel& kernel() const { return kernel_; }
  const LatentDynamics& dynamics() const { return dynamics_; }

  // Exact (bit-for-bit) serialisation of every member; FromJson throws
  // llctrack::Error "source: problem" for a missing, mistyped, non-finite or
  // inconsistently sized member. For embedding in another JSON file.
  nlohmann::json ToJson() const;
  static Gplvm FromJson(const nlohmann::json& json, const std::string& source);

  // A standalone file (docs/formats/gplvm.md): JSON with a format name, a
  // version and a CRC-32 of the model, written atomically. Load throws
  // llctrack::Error naming the path for a missing or malformed file, another
  // format or version, a checksum mismatch (corruption) or an invalid model.
  void Save(const std::string& path) const;
  static Gplvm Load(const std::string& path);

 private:
  friend Gplvm TrainGplvm(const Eigen::MatrixXd&, const std::vector<int>&, const GplvmOptions&,
                          GplvmSummary*);

  // k(x_b, u_m) without the noise term, B x M.
  Eigen::MatrixXd CrossCovariance(const Eigen::MatrixXd& latent) const;
  void CheckLatentArgument(const Eigen::MatrixXd& latent) const;

  Eigen::MatrixXd latent_;      // N x q
  Eigen::MatrixXd active_set_;  // M x q
  std::vector<int> active_indices_;
  // (K_uu + K_uf K_fu / w)^-1 K_uf Y~ / w, M x D: the mean's weights.
  Eigen::MatrixXd weights_;
  // K_uu^-1 - (K_uu + K_uf K_fu / w)^-1, M x M, positive semi-definite.
  Eigen::MatrixXd variance_reduction_;
  Eigen::VectorXd pose_mean_;
  Eigen::VectorXd pose_scale_;
  GplvmKernel kernel_;
  LatentDynamics dynamics_;
};

}  // namespace llctrack
