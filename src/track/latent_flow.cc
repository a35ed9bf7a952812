#include "llctrack/track/latent_flow.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "llctrack/util/eigen_vector.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

Eigen::MatrixXd MatrixFromJson(const nlohmann::json& json, const char* key, int rows,
                               const std::string& source) {
  const auto it = json.find(key);
  if (it == json.end() || !it->is_array()) {
    ThrowFileError(source, std::string("latent flow: '") + key + "' must be an array of rows");
  }
  Eigen::MatrixXd matrix(rows, static_cast<Eigen::Index>(it->size()));
  for (size_t n = 0; n < it->size(); ++n) {
    const nlohmann::json& row = (*it)[n];
    if (!row.is_array() || row.size() != static_cast<size_t>(rows)) {
      ThrowFileError(source, std::string("latent flow: '") + key + "' row " + std::to_string(n) +
                                 " must hold " + std::to_string(rows) + " numbers");
    }
    for (int k = 0; k < rows; ++k) {
      if (!row[k].is_number() || !std::isfinite(row[k].get<double>())) {
        ThrowFileError(source, std::string("latent flow: '") + key + "' row " + std::to_string(n) +
                                   " holds a non-finite value");
      }
      matrix(k, static_cast<Eigen::Index>(n)) = row[k].get<double>();
    }
  }
  return matrix;
}

nlohmann::json MatrixToJson(const Eigen::MatrixXd& matrix) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index n = 0; n < matrix.cols(); ++n) {
    rows.push_back(ToStdVector(matrix.col(n)));
  }
  return rows;
}

}  // namespace

LatentFlow::LatentFlow(Eigen::MatrixXd points, Eigen::MatrixXd steps)
    : points_(std::move(points)), steps_(std::move(steps)) {
  LLCTRACK_CHECK(points_.rows() == steps_.rows() && points_.cols() == steps_.cols());
}

Eigen::VectorXd LatentFlow::StepAt(const Eigen::VectorXd& g, int neighbors) const {
  if (empty()) return Eigen::VectorXd::Zero(g.size());
  LLCTRACK_CHECK(g.size() == points_.rows() && neighbors >= 1);
  const Eigen::VectorXd distances = (points_.colwise() - g).colwise().norm().transpose();
  std::vector<int> order(distances.size());
  std::iota(order.begin(), order.end(), 0);
  const int count = std::min<int>(neighbors, static_cast<int>(order.size()));
  std::partial_sort(order.begin(), order.begin() + count, order.end(), [&](int a, int b) {
    return distances[a] < distances[b] || (distances[a] == distances[b] && a < b);
  });
  // Bandwidth: the median neighbour distance, so the weights adapt to how
  // densely the training frames cover the neighbourhood; floored so a query
  // exactly on a training point does not divide by zero.
  const double bandwidth = std::max(distances[order[count / 2]], 1e-6);
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(g.size());
  double total = 0;
  for (int k = 0; k < count; ++k) {
    const double r = distances[order[k]] / bandwidth;
    const double weight = std::exp(-0.5 * r * r);
    sum += weight * steps_.col(order[k]);
    total += weight;
  }
  return sum / total;
}

LatentFlow LatentFlow::Scaled(double factor) const { return LatentFlow(points_, steps_ * factor); }

nlohmann::json LatentFlow::ToJson() const {
  nlohmann::json json;
  json["points"] = MatrixToJson(points_);
  json["steps"] = MatrixToJson(steps_);
  return json;
}

LatentFlow LatentFlow::FromJson(const nlohmann::json& json, const std::string& source) {
  if (!json.is_object()) ThrowFileError(source, "latent flow: must be an object");
  const auto points = json.find("points");
  if (points == json.end() || !points->is_array() || points->empty() || !(*points)[0].is_array() ||
      (*points)[0].empty()) {
    ThrowFileError(source, "latent flow: 'points' must be a non-empty array of rows");
  }
  const int dims = static_cast<int>((*points)[0].size());
  Eigen::MatrixXd p = MatrixFromJson(json, "points", dims, source);
  Eigen::MatrixXd s = MatrixFromJson(json, "steps", dims, source);
  if (p.cols() != s.cols()) {
    ThrowFileError(source, "latent flow: 'points' and 'steps' must have as many rows");
  }
  return LatentFlow(std::move(p), std::move(s));
}

LatentFlow FitLatentFlow(const std::vector<const Motion*>& motions,
                         const PoseParameterization& pose, const LatentModel& latent,
                         double frame_interval_s,
                         const std::vector<Eigen::VectorXd>& pose_offsets) {
  LLCTRACK_CHECK(frame_interval_s > 0);
  LLCTRACK_CHECK(pose_offsets.empty() || pose_offsets.size() == motions.size());
  std::vector<Eigen::VectorXd> points, steps;
  for (size_t m = 0; m < motions.size(); ++m) {
    const Motion* motion = motions[m];
    std::string why;
    if (!pose.Matches(motion->skeleton, &why)) throw Error("latent flow: " + why);
    const int stride = std::max(1, static_cast<int>(std::lround(frame_interval_s * motion->fps)));
    Eigen::MatrixXd poses = pose.PoseMatrix(*motion);
    if (!pose_offsets.empty()) poses.rowwise() += pose_offsets[m].transpose();
    const Eigen::MatrixXd g = latent.Embed(poses);  // N x d'
    // Scaled to the requested interval when it is not a whole number of
    // mocap frames.
    const double scale = frame_interval_s * motion->fps / stride;
    for (Eigen::Index t = 0; t + stride < g.rows(); ++t) {
      points.push_back(g.row(t).transpose());
      steps.push_back(scale * (g.row(t + stride) - g.row(t)).transpose());
    }
  }
  if (points.empty()) {
    throw Error("latent flow: the training motions are shorter than one frame interval");
  }
  Eigen::MatrixXd p(points.front().size(), static_cast<Eigen::Index>(points.size()));
  Eigen::MatrixXd s(p.rows(), p.cols());
  for (size_t n = 0; n < points.size(); ++n) {
    p.col(static_cast<Eigen::Index>(n)) = points[n];
    s.col(static_cast<Eigen::Index>(n)) = steps[n];
  }
  return LatentFlow(std::move(p), std::move(s));
}

}  // namespace llctrack
