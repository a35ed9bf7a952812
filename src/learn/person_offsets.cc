#include "llctrack/learn/person_offsets.h"

#include <algorithm>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {

bool SamePerson(const Skeleton& a, const Skeleton& b) {
  constexpr double kToleranceMm = 1e-6;
  if (a.joints.size() != b.joints.size()) return false;
  for (size_t j = 0; j < a.joints.size(); ++j) {
    const Joint& ja = a.joints[j];
    const Joint& jb = b.joints[j];
    if (ja.name != jb.name || ja.parent != jb.parent) return false;
    if ((ja.offset_mm - jb.offset_mm).lpNorm<Eigen::Infinity>() > kToleranceMm) return false;
  }
  return true;
}

}  // namespace

std::vector<int> PersonOfEachClip(const std::vector<MotionClip>& clips) {
  std::vector<int> person(clips.size(), -1);
  std::vector<size_t> first_clip;  // per person, the clip that named it
  for (size_t c = 0; c < clips.size(); ++c) {
    for (size_t p = 0; p < first_clip.size() && person[c] < 0; ++p) {
      if (SamePerson(clips[first_clip[p]].motion.skeleton, clips[c].motion.skeleton)) {
        person[c] = static_cast<int>(p);
      }
    }
    if (person[c] < 0) {
      person[c] = static_cast<int>(first_clip.size());
      first_clip.push_back(c);
    }
  }
  return person;
}

std::vector<int> ClusterPersons(const std::vector<int>& frame_cluster,
                                const std::vector<int>& frame_person, int clusters) {
  LLCTRACK_CHECK(frame_cluster.size() == frame_person.size() && clusters >= 0);
  const int persons =
      frame_person.empty() ? 1 : *std::max_element(frame_person.begin(), frame_person.end()) + 1;
  std::vector<std::vector<int>> frames(clusters, std::vector<int>(persons, 0));
  for (size_t n = 0; n < frame_cluster.size(); ++n) {
    LLCTRACK_CHECK(frame_cluster[n] >= 0 && frame_cluster[n] < clusters && frame_person[n] >= 0);
    ++frames[frame_cluster[n]][frame_person[n]];
  }
  std::vector<int> person(clusters, 0);
  for (int s = 0; s < clusters; ++s) {
    // max_element returns the first maximum: the lower person on a tie.
    person[s] =
        static_cast<int>(std::max_element(frames[s].begin(), frames[s].end()) - frames[s].begin());
  }
  return person;
}

std::vector<Eigen::VectorXd> PersonPostureOffsets(const PoseParameterization& pose,
                                                  const std::vector<MotionClip>& clips) {
  const std::vector<int> person = PersonOfEachClip(clips);
  const int persons = person.empty() ? 0 : *std::max_element(person.begin(), person.end()) + 1;
  if (persons < 2) return {};
  const int dims = pose.Dims();
  std::vector<Eigen::VectorXd> sum(persons, Eigen::VectorXd::Zero(dims));
  std::vector<double> frames(persons, 0.0);
  for (size_t c = 0; c < clips.size(); ++c) {
    const Eigen::MatrixXd poses = pose.PoseMatrix(clips[c].motion);  // frames x D
    sum[person[c]] += poses.colwise().sum().transpose();
    frames[person[c]] += static_cast<double>(poses.rows());
  }
  std::vector<Eigen::VectorXd> mean(persons);
  Eigen::VectorXd common = Eigen::VectorXd::Zero(dims);
  for (int p = 0; p < persons; ++p) {
    LLCTRACK_CHECK(frames[p] > 0);
    mean[p] = sum[p] / frames[p];
    common += mean[p] / persons;
  }
  std::vector<Eigen::VectorXd> offsets;
  for (size_t c = 0; c < clips.size(); ++c) offsets.push_back(common - mean[person[c]]);
  return offsets;
}

}  // namespace llctrack
