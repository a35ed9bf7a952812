#include "llctrack/mocap/resample.h"

#include <cmath>
#include <string>

#include "llctrack/util/error.h"

namespace llctrack {

namespace {

int NumRotationChannels(const Joint& joint) {
  int n = 0;
  for (ChannelType type : joint.channels) n += IsRotation(type) ? 1 : 0;
  return n;
}

// Angle equivalent to `angle` (deg) nearest `reference`.
double NearestEquivalent(double angle, double reference) {
  return angle + 360.0 * std::round((reference - angle) / 360.0);
}

}  // namespace

Eigen::VectorXd InterpolatePoses(const Skeleton& skeleton, const Eigen::VectorXd& a,
                                 const Eigen::VectorXd& b, double w) {
  Eigen::VectorXd b_near = b;  // b's angles moved next to a's (no 360 deg detours)
  int offset = 0;
  for (const Joint& joint : skeleton.joints) {
    for (size_t c = 0; c < joint.channels.size(); ++c)
      if (IsRotation(joint.channels[c]))
        b_near[offset + c] = NearestEquivalent(b[offset + c], a[offset + c]);
    offset += static_cast<int>(joint.channels.size());
  }
  Eigen::VectorXd out = (1.0 - w) * a + w * b_near;
  offset = 0;
  for (const Joint& joint : skeleton.joints) {
    if (NumRotationChannels(joint) == 3) {
      const Eigen::Quaterniond qa(JointLocalRotation(joint, a.data() + offset));
      const Eigen::Quaterniond qb(JointLocalRotation(joint, b.data() + offset));
      const Eigen::VectorXd linear = out.segment(offset, joint.channels.size());
      SetJointLocalRotationNear(joint, qa.slerp(w, qb).toRotationMatrix(), linear.data(),
                                out.data() + offset);
    }
    offset += static_cast<int>(joint.channels.size());
  }
  return out;
}

Motion ResampleMotion(const Motion& motion, double target_fps) {
  if (!(target_fps > 0) || !std::isfinite(target_fps))
    throw Error("resampling: target frame rate must be positive, got " +
                std::to_string(target_fps));
  if (!(motion.fps > 0) || !std::isfinite(motion.fps))
    throw Error("resampling: source frame rate must be positive, got " +
                std::to_string(motion.fps));
  const int source_frames = motion.NumFrames();
  const double ratio = motion.fps / target_fps;  // source frames per output frame
  // ceil, tolerant of rounding in frames / ratio (316 / 4 must give 79, not 80).
  const double exact_count = source_frames / ratio;
  const double count = std::ceil(exact_count - 1e-9 * std::max(1.0, exact_count));
  if (count > 1e8) throw Error("resampling: " + std::to_string(count) + " frames is too many");
  Motion out;
  out.skeleton = motion.skeleton;
  out.fps = target_fps;
  out.frames.resize(static_cast<Eigen::Index>(count), motion.frames.cols());
  for (int k = 0; k < out.NumFrames(); ++k) {
    const double source_time = k * ratio;  // in source frames
    const double nearest = std::round(source_time);
    if (std::abs(source_time - nearest) <= 1e-9 * std::max(1.0, source_time)) {
      out.frames.row(k) =
          motion.frames.row(std::min<int>(static_cast<int>(nearest), source_frames - 1));
      continue;
    }
    const int before = std::min(static_cast<int>(std::floor(source_time)), source_frames - 1);
    if (before == source_frames - 1) {  // past the last frame: hold it
      out.frames.row(k) = motion.frames.row(before);
      continue;
    }
    const int after = before + 1;
    const double w = source_time - before;
    out.frames.row(k) = InterpolatePoses(motion.skeleton, motion.frames.row(before).transpose(),
                                         motion.frames.row(after).transpose(), w)
                            .transpose();
  }
  return out;
}

void UnwrapAngles(Motion* motion) {
  int column = 0;
  for (const Joint& joint : motion->skeleton.joints) {
    for (ChannelType type : joint.channels) {
      if (IsRotation(type))
        for (int f = 1; f < motion->NumFrames(); ++f)
          motion->frames(f, column) =
              NearestEquivalent(motion->frames(f, column), motion->frames(f - 1, column));
      ++column;
    }
  }
}

}  // namespace llctrack
