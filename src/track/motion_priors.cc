#include "llctrack/track/motion_priors.h"

#include <cmath>

#include "llctrack/util/eigen_vector.h"
#include "llctrack/util/error.h"
#include "llctrack/util/json_io.h"

namespace llctrack {
namespace {

constexpr const char* kFormat = "llctrack.priors";
constexpr int kVersion = 1;

int StrideFor(double fps, double frame_interval_s) {
  return std::max(1, static_cast<int>(std::lround(frame_interval_s * fps)));
}

// sd of y_{t+stride} - y_t per component over all motions and phases; the
// motions' rows are unwrapped poses (PoseMatrix).
Eigen::VectorXd PoseStepSd(const std::vector<Eigen::MatrixXd>& poses,
                           const std::vector<int>& strides) {
  const Eigen::Index dims = poses.front().cols();
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(dims), sum_squares = Eigen::VectorXd::Zero(dims);
  double count = 0;
  for (size_t m = 0; m < poses.size(); ++m) {
    const Eigen::MatrixXd& y = poses[m];
    for (Eigen::Index t = 0; t + strides[m] < y.rows(); ++t) {
      const Eigen::VectorXd step = (y.row(t + strides[m]) - y.row(t)).transpose();
      sum += step;
      sum_squares += step.cwiseProduct(step);
      count += 1;
    }
  }
  if (count < 2) throw Error("motion priors: the training motions are too short");
  const Eigen::VectorXd mean = sum / count;
  return (sum_squares / count - mean.cwiseProduct(mean)).cwiseMax(0.0).cwiseSqrt();
}

Eigen::VectorXd NumberArray(const nlohmann::json& json, const char* key,
                            const std::string& source) {
  const auto it = json.find(key);
  if (it == json.end() || !it->is_array()) {
    ThrowFileError(source, std::string("motion priors: '") + key + "' must be an array of numbers");
  }
  Eigen::VectorXd values(static_cast<Eigen::Index>(it->size()));
  for (size_t i = 0; i < it->size(); ++i) {
    if (!(*it)[i].is_number() || !std::isfinite((*it)[i].get<double>())) {
      ThrowFileError(source, std::string("motion priors: '") + key + "' entry " +
                                 std::to_string(i) + " is not a finite number");
    }
    values[static_cast<Eigen::Index>(i)] = (*it)[i].get<double>();
  }
  return values;
}

}  // namespace

MotionPriors MotionPriors::ForInterval(double frame_interval_s) const {
  LLCTRACK_CHECK(frame_interval_s > 0);
  MotionPriors out = *this;
  out.frame_interval_s = frame_interval_s;
  out.dynamics = dynamics.ForInterval(frame_interval_s);
  out.pose_step_sd = pose_step_sd * (frame_interval_s / this->frame_interval_s);
  out.latent_flow = latent_flow.Scaled(frame_interval_s / this->frame_interval_s);
  return out;
}

nlohmann::json MotionPriors::ToJson() const {
  nlohmann::json json;
  json["format"] = kFormat;
  json["version"] = kVersion;
  json["frame_interval_s"] = frame_interval_s;
  json["global_dynamics"] = dynamics.ToJson();
  json["pose_components"] = component_names;
  json["pose_step_sd_rad"] = ToStdVector(pose_step_sd);
  if (!latent_flow.empty()) json["latent_flow"] = latent_flow.ToJson();
  return json;
}

MotionPriors MotionPriors::FromJson(const nlohmann::json& json, const std::string& source) {
  if (!HasString(json, "format", kFormat)) {
    ThrowFileError(source,
                   std::string("not a motion priors file (format must be '") + kFormat + "')");
  }
  if (!json.contains("version") || json["version"] != kVersion) {
    ThrowFileError(source, "motion priors: unsupported version (expected 1)");
  }
  MotionPriors priors;
  priors.frame_interval_s = RequireNumber(json, "frame_interval_s", source);
  if (!(priors.frame_interval_s > 0) || !std::isfinite(priors.frame_interval_s)) {
    ThrowFileError(source, "motion priors: 'frame_interval_s' must be positive");
  }
  priors.dynamics = GlobalDynamics::FromJson(RequireKey(json, "global_dynamics", source), source)
                        .ForInterval(priors.frame_interval_s);
  priors.pose_step_sd = NumberArray(json, "pose_step_sd_rad", source);
  if ((priors.pose_step_sd.array() < 0).any()) {
    ThrowFileError(source, "motion priors: 'pose_step_sd_rad' must be >= 0");
  }
  const nlohmann::json& names = RequireKey(json, "pose_components", source);
  if (!names.is_array() || names.size() != static_cast<size_t>(priors.pose_step_sd.size())) {
    ThrowFileError(source,
                   "motion priors: 'pose_components' must list one name per "
                   "'pose_step_sd_rad' entry");
  }
  for (const auto& name : names) {
    if (!name.is_string()) ThrowFileError(source, "motion priors: component names must be strings");
    priors.component_names.push_back(name.get<std::string>());
  }
  if (json.contains("latent_flow")) {
    priors.latent_flow = LatentFlow::FromJson(json["latent_flow"], source);
  }
  return priors;
}

MotionPriors FitMotionPriors(const std::vector<const Motion*>& motions,
                             const PoseParameterization& pose, double frame_interval_s,
                             const LatentModel* latent,
                             const std::vector<Eigen::VectorXd>& pose_offsets) {
  if (motions.empty()) throw Error("motion priors: no training motions");
  LLCTRACK_CHECK(frame_interval_s > 0);
  std::vector<std::vector<PoseState>> states;
  std::vector<Eigen::MatrixXd> poses;
  std::vector<int> strides;
  double fps = 0;
  for (const Motion* motion : motions) {
    std::string why;
    if (!pose.Matches(motion->skeleton, &why)) throw Error("motion priors: " + why);
    if (fps != 0 && motion->fps != fps) {
      throw Error("motion priors: the training motions have different frame rates");
    }
    fps = motion->fps;
    states.push_back(pose.PoseStates(*motion));
    poses.push_back(pose.PoseMatrix(*motion));
    strides.push_back(StrideFor(motion->fps, frame_interval_s));
  }
  MotionPriors priors;
  priors.frame_interval_s = frame_interval_s;
  priors.dynamics = FitGlobalDynamics(states, fps, frame_interval_s);
  // The pose step is measured at the stride's own interval, then scaled to
  // the requested one (they differ when the interval is not a whole number
  // of mocap frames).
  const double measured_interval = strides.front() / fps;
  priors.pose_step_sd = PoseStepSd(poses, strides) * (frame_interval_s / measured_interval);
  priors.component_names = pose.ComponentNames();
  if (latent) {
    priors.latent_flow = FitLatentFlow(motions, pose, *latent, frame_interval_s, pose_offsets);
  }
  return priors;
}

void SaveMotionPriors(const std::string& path, const MotionPriors& priors) {
  WriteJsonFile(path, priors.ToJson());
}

MotionPriors LoadMotionPriors(const std::string& path) {
  return MotionPriors::FromJson(ReadJsonFile(path), path);
}

void CheckPriorsMatch(const MotionPriors& priors, const PoseParameterization& pose,
                      const std::string& source) {
  if (priors.component_names != pose.ComponentNames()) {
    ThrowFileError(source, "motion priors were made for another pose parameterisation (" +
                               std::to_string(priors.component_names.size()) +
                               " components, the model has " + std::to_string(pose.Dims()) + ")");
  }
}

}  // namespace llctrack
