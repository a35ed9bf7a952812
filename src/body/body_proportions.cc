#include "llctrack/body/body_proportions.h"

#include <cmath>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {

void CheckSameLayout(const Skeleton& a, const Skeleton& b) {
  const std::string label = "skeleton '" + b.name + "'";
  if (a.joints.size() != b.joints.size())
    ThrowFileError(label, "has " + std::to_string(b.joints.size()) + " joints, the first " +
                              std::to_string(a.joints.size()) + ": not the same layout");
  for (size_t j = 0; j < a.joints.size(); ++j) {
    const Joint &ja = a.joints[j], &jb = b.joints[j];
    if (ja.name != jb.name || ja.parent != jb.parent || ja.channels != jb.channels ||
        ja.end_site_mm.has_value() != jb.end_site_mm.has_value())
      ThrowFileError(label, "joint " + std::to_string(j) + " ('" + jb.name +
                                "') differs from the first skeleton's ('" + ja.name + "')");
  }
}

}  // namespace

Skeleton ScaledSkeleton(const Skeleton& skeleton, double scale) {
  LLCTRACK_CHECK(scale > 0 && std::isfinite(scale));
  Skeleton scaled = skeleton;
  for (Joint& joint : scaled.joints) {
    joint.offset_mm *= scale;
    if (joint.end_site_mm) *joint.end_site_mm *= scale;
  }
  return scaled;
}

Skeleton AverageSkeleton(const std::vector<Skeleton>& references) {
  if (references.empty()) throw Error("average skeleton: no reference skeletons");
  Skeleton mean = references.front();
  for (Joint& joint : mean.joints) {
    joint.offset_mm.setZero();
    if (joint.end_site_mm) joint.end_site_mm->setZero();
  }
  const double weight = 1.0 / static_cast<double>(references.size());
  for (const Skeleton& reference : references) {
    CheckSameLayout(references.front(), reference);
    const double stature = RestStatureMm(reference);
    if (!(stature > 0))
      ThrowFileError("skeleton '" + reference.name + "'", "has zero height at rest");
    const Skeleton unit = ScaledSkeleton(reference, 1.0 / stature);
    for (size_t j = 0; j < mean.joints.size(); ++j) {
      mean.joints[j].offset_mm += weight * unit.joints[j].offset_mm;
      if (mean.joints[j].end_site_mm)
        *mean.joints[j].end_site_mm += weight * *unit.joints[j].end_site_mm;
    }
  }
  mean.name = "average";
  return mean;
}

Skeleton SkeletonForHeight(const Skeleton& skeleton, double height_mm) {
  if (!(height_mm >= 500 && height_mm <= 2500))
    throw Error("--person-height: expected a height in mm in [500, 2500], got " +
                std::to_string(height_mm));
  const double stature = RestStatureMm(skeleton);
  if (!(stature > 0)) ThrowFileError("skeleton '" + skeleton.name + "'", "has zero height at rest");
  return ScaledSkeleton(skeleton, kRestStaturePerHeight * height_mm / stature);
}

Subject ScaledSubject(const Subject& subject, const Skeleton& skeleton, double scale) {
  std::string why;
  LLCTRACK_CHECK(subject.Matches(skeleton, &why)) << why;
  Subject scaled = subject;
  scaled.bone_lengths_mm = BoneLengthsMm(ScaledSkeleton(skeleton, scale));
  for (PartRadii& radii : scaled.radii) {
    radii.start_mm *= scale;
    radii.end_mm *= scale;
  }
  return scaled;
}

}  // namespace llctrack
