#include "llctrack/track/global_dynamics.h"

#include <algorithm>
#include <cmath>

#include "llctrack/track/sampling.h"
#include "llctrack/track/tracker.h"
#include "llctrack/util/angle.h"
#include "llctrack/util/error.h"
#include "llctrack/util/json_io.h"

namespace llctrack {
namespace {

constexpr const char* kComponentNames[GlobalDynamics::kMotionDims] = {"v_x", "v_y", "v_z", "w"};
// Noise floors per component: 1 mm/s for velocities, 0.001 rad/s for turning.
constexpr double kNoiseFloor[GlobalDynamics::kMotionDims] = {1.0, 1.0, 1.0, 1e-3};
constexpr double kMaxCoefficient = 0.999;

// Means fixed at zero rather than fitted: on flat ground a walker has no net
// vertical speed, and by left-right symmetry no net sideways speed or
// turning. A fitted mean would carry the training clips' accidents into
// every track (CMU 07's clips rise ~9 cm as the subject comes to a stand; its
// pelvis yaw is offset from its path), making tracks climb or veer; only the
// forward speed's mean is a property of walking. Forward is whichever
// horizontal axis of the heading frame has the larger mean speed (+z for CMU
// skeletons, which face +z at rest).
constexpr int kVerticalRow = 1, kTurnRow = 3;

// Least squares of x_{t+1} = c + a x_t (c = 0 when zero_mean) over every pair
// of consecutive columns of each sequence's row `row`.
Ar1Component FitAr1(const std::vector<Eigen::MatrixXd>& motions, int row, double noise_floor,
                    bool zero_mean) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const Eigen::MatrixXd& m : motions) {
    for (Eigen::Index t = 0; t + 1 < m.cols(); ++t) {
      const double x = m(row, t), y = m(row, t + 1);
      n += 1;
      sx += x;
      sy += y;
      sxx += x * x;
      sxy += x * y;
    }
  }
  const double mean_x = zero_mean ? 0.0 : sx / n, mean_y = zero_mean ? 0.0 : sy / n;
  const double var_x = sxx / n - mean_x * mean_x;
  const double cov_xy = sxy / n - mean_x * mean_y;
  Ar1Component component;
  // A constant series has no autocorrelation to measure: treat it as white.
  const double a = var_x > 1e-12 ? cov_xy / var_x : 0.0;
  component.coefficient = std::clamp(a, 0.0, kMaxCoefficient);
  const double c = mean_y - component.coefficient * mean_x;
  component.mean = c / (1.0 - component.coefficient);
  double residual_squares = 0;
  for (const Eigen::MatrixXd& m : motions) {
    for (Eigen::Index t = 0; t + 1 < m.cols(); ++t) {
      const double e = m(row, t + 1) - c - component.coefficient * m(row, t);
      residual_squares += e * e;
    }
  }
  component.noise_sd = std::max(std::sqrt(residual_squares / n), noise_floor);
  return component;
}

void RequireFinite(double value, const std::string& what, const std::string& source) {
  if (!std::isfinite(value)) ThrowFileError(source, what + " must be a finite number");
}

}  // namespace

double Ar1Component::StationarySd() const {
  return noise_sd / std::sqrt(1.0 - coefficient * coefficient);
}

Eigen::Matrix3d HeadingRotation(double heading_rad) {
  return Eigen::AngleAxisd(heading_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
}

GlobalDynamics::GlobalDynamics(std::array<Ar1Component, kMotionDims> components,
                               double frame_interval_s)
    : components_(components), frame_interval_s_(frame_interval_s) {
  LLCTRACK_CHECK(frame_interval_s > 0);
  for (const Ar1Component& c : components_) {
    LLCTRACK_CHECK(c.coefficient >= 0 && c.coefficient < 1 && c.noise_sd >= 0);
  }
}

GlobalDynamics GlobalDynamics::ForInterval(double frame_interval_s) const {
  LLCTRACK_CHECK(frame_interval_s > 0);
  const double ratio = frame_interval_s / frame_interval_s_;
  std::array<Ar1Component, kMotionDims> converted = components_;
  for (Ar1Component& c : converted) {
    const double stationary_sd = c.StationarySd();
    c.coefficient = std::min(std::pow(c.coefficient, ratio), kMaxCoefficient);
    c.noise_sd = stationary_sd * std::sqrt(1.0 - c.coefficient * c.coefficient);
  }
  return GlobalDynamics(converted, frame_interval_s);
}

Eigen::VectorXd GlobalDynamics::MeanMotion() const {
  Eigen::VectorXd mean(kMotionDims);
  for (int i = 0; i < kMotionDims; ++i) mean[i] = components_[i].mean;
  return mean;
}

double GlobalDynamics::HeadingAlong(const Eigen::Vector3d& displacement) const {
  // Ry(h) turns the horizontal direction of yaw a (atan2(x, z)) into yaw a + h.
  const double walk_yaw = std::atan2(components_[0].mean, components_[2].mean);
  return WrapAngle(std::atan2(displacement.x(), displacement.z()) - walk_yaw);
}

Eigen::VectorXd GlobalDynamics::NoiseSd() const {
  Eigen::VectorXd sd(kMotionDims);
  for (int i = 0; i < kMotionDims; ++i) sd[i] = components_[i].noise_sd;
  return sd;
}

void GlobalDynamics::Propagate(double noise_scale, std::mt19937_64& rng, Eigen::MatrixXd* states,
                               Eigen::MatrixXd* motion) const {
  LLCTRACK_CHECK(motion->rows() == kMotionDims && motion->cols() == states->cols());
  for (int i = 0; i < kMotionDims; ++i) {
    const Ar1Component& c = components_[i];
    motion->row(i) = (motion->row(i).array() - c.mean) * c.coefficient + c.mean;
  }
  if (noise_scale > 0) AddGaussianNoise(noise_scale * NoiseSd(), rng, motion);
  Integrate(*motion, states);
}

void GlobalDynamics::Integrate(const Eigen::MatrixXd& motion, Eigen::MatrixXd* states) const {
  LLCTRACK_CHECK(motion.rows() == kMotionDims && motion.cols() == states->cols());
  const double dt = frame_interval_s_;
  for (Eigen::Index k = 0; k < states->cols(); ++k) {
    const double heading = (*states)(kStateHeadingRow, k);
    const double next_heading = heading + motion(3, k) * dt;
    const Eigen::Vector3d step =
        HeadingRotation(0.5 * (heading + next_heading)) * motion.col(k).head<3>() * dt;
    states->col(k).segment<3>(kStatePelvisRow) += step;
    (*states)(kStateHeadingRow, k) = next_heading;
  }
}

Eigen::VectorXd GlobalDynamics::MeasureMotion(const Eigen::VectorXd& from,
                                              const Eigen::VectorXd& to) const {
  const double dt = frame_interval_s_;
  const double h0 = from[kStateHeadingRow], h1 = to[kStateHeadingRow];
  Eigen::VectorXd motion(kMotionDims);
  const Eigen::Vector3d step = to.segment<3>(kStatePelvisRow) - from.segment<3>(kStatePelvisRow);
  motion.head<3>() = HeadingRotation(0.5 * (h0 + h1)).transpose() * step / dt;
  motion[3] = (h1 - h0) / dt;
  return motion;
}

Eigen::MatrixXd MeasureMotionSequence(const std::vector<PoseState>& states, double dt) {
  const Eigen::Index steps =
      std::max<Eigen::Index>(0, static_cast<Eigen::Index>(states.size()) - 1);
  Eigen::MatrixXd motion(GlobalDynamics::kMotionDims, steps);
  for (Eigen::Index t = 0; t < steps; ++t) {
    const PoseState& a = states[t];
    const PoseState& b = states[t + 1];
    const double mid = 0.5 * (a.heading_rad + b.heading_rad);
    motion.col(t).head<3>() = HeadingRotation(mid).transpose() * (b.pelvis_mm - a.pelvis_mm) / dt;
    motion(3, t) = (b.heading_rad - a.heading_rad) / dt;
  }
  return motion;
}

GlobalDynamics FitGlobalDynamics(const std::vector<std::vector<PoseState>>& sequences,
                                 double mocap_fps, double frame_interval_s) {
  LLCTRACK_CHECK(mocap_fps > 0 && frame_interval_s > 0);
  const int stride = std::max(1, static_cast<int>(std::lround(frame_interval_s * mocap_fps)));
  const double dt = stride / mocap_fps;
  std::vector<Eigen::MatrixXd> motions;
  int steps = 0;
  for (const std::vector<PoseState>& sequence : sequences) {
    for (int phase = 0; phase < stride; ++phase) {
      std::vector<PoseState> subsampled;
      for (size_t f = phase; f < sequence.size(); f += stride) subsampled.push_back(sequence[f]);
      if (subsampled.size() < 3) continue;
      motions.push_back(MeasureMotionSequence(subsampled, dt));
      steps += static_cast<int>(motions.back().cols()) - 1;
    }
  }
  if (steps < 3) {
    throw Error("global dynamics: the motion capture has too few frames to fit (" +
                std::to_string(steps) + " steps at stride " + std::to_string(stride) + ")");
  }
  std::array<Ar1Component, GlobalDynamics::kMotionDims> components;
  for (int i = 0; i < GlobalDynamics::kMotionDims; ++i) {
    components[i] = FitAr1(motions, i, kNoiseFloor[i], i == kVerticalRow || i == kTurnRow);
  }
  const int lateral = std::abs(components[0].mean) < std::abs(components[2].mean) ? 0 : 2;
  components[lateral] = FitAr1(motions, lateral, kNoiseFloor[lateral], true);
  return GlobalDynamics(components, dt).ForInterval(frame_interval_s);
}

nlohmann::json GlobalDynamics::ToJson() const {
  nlohmann::json json;
  json["frame_interval_s"] = frame_interval_s_;
  json["components"] = nlohmann::json::array();
  for (int i = 0; i < kMotionDims; ++i) {
    json["components"].push_back({{"name", kComponentNames[i]},
                                  {"mean", components_[i].mean},
                                  {"coefficient", components_[i].coefficient},
                                  {"noise_sd", components_[i].noise_sd}});
  }
  return json;
}

GlobalDynamics GlobalDynamics::FromJson(const nlohmann::json& json, const std::string& source) {
  if (!json.is_object()) ThrowFileError(source, "global dynamics must be a JSON object");
  const auto interval = json.find("frame_interval_s");
  if (interval == json.end() || !interval->is_number() || !(interval->get<double>() > 0)) {
    ThrowFileError(source, "global dynamics: 'frame_interval_s' must be a positive number");
  }
  const auto list = json.find("components");
  if (list == json.end() || !list->is_array() || list->size() != kMotionDims) {
    ThrowFileError(source, "global dynamics: 'components' must be an array of 4 objects");
  }
  std::array<Ar1Component, kMotionDims> components;
  for (int i = 0; i < kMotionDims; ++i) {
    const nlohmann::json& item = (*list)[i];
    const std::string where = std::string("global dynamics component '") + kComponentNames[i] + "'";
    if (!HasString(item, "name", kComponentNames[i])) {
      ThrowFileError(source, where + " missing or out of order");
    }
    for (const char* key : {"mean", "coefficient", "noise_sd"}) {
      if (!item.contains(key) || !item[key].is_number()) {
        ThrowFileError(source, where + ": '" + key + "' must be a number");
      }
    }
    components[i].mean = item["mean"].get<double>();
    components[i].coefficient = item["coefficient"].get<double>();
    components[i].noise_sd = item["noise_sd"].get<double>();
    RequireFinite(components[i].mean, where + ": 'mean'", source);
    if (!(components[i].coefficient >= 0 && components[i].coefficient < 1)) {
      ThrowFileError(source, where + ": 'coefficient' must be in [0, 1)");
    }
    if (!(components[i].noise_sd >= 0) || !std::isfinite(components[i].noise_sd)) {
      ThrowFileError(source, where + ": 'noise_sd' must be a finite number >= 0");
    }
  }
  return GlobalDynamics(components, interval->get<double>());
}

GlobalDynamics AverageGlobalDynamics(const std::vector<GlobalDynamics>& dynamics) {
  LLCTRACK_CHECK(!dynamics.empty());
  const double interval = dynamics.front().frame_interval_s();
  std::array<Ar1Component, GlobalDynamics::kMotionDims> sum{};
  for (const GlobalDynamics& each : dynamics) {
    const GlobalDynamics converted = each.ForInterval(interval);
    for (int i = 0; i < GlobalDynamics::kMotionDims; ++i) {
      sum[i].mean += converted.components()[i].mean;
      sum[i].coefficient += converted.components()[i].coefficient;
      sum[i].noise_sd += converted.components()[i].noise_sd;
    }
  }
  const double count = static_cast<double>(dynamics.size());
  for (Ar1Component& c : sum) {
    c.mean /= count;
    c.coefficient /= count;
    c.noise_sd /= count;
  }
  return GlobalDynamics(sum, interval);
}

}  // namespace llctrack
