// A subject's body shape: the radii of the tapered cylinders and the
// skeleton they were made for (subject.json, docs/formats/subject.md).
//
// Cylinder lengths come from the skeleton's bones (body_model.h); the radii
// live here. A Subject records its skeleton's name and bone lengths so that
// using it with another skeleton is detected (Matches) rather than silently
// giving a body of the wrong shape.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "llctrack/body/cylinder.h"
#include "llctrack/mocap/skeleton.h"

namespace llctrack {

// Radii (mm) at a cylinder's proximal (start) and distal (end) caps.
struct PartRadii {
  double start_mm = 0.0;
  double end_mm = 0.0;
};

// Human ranges that a subject file must keep (ReadSubjectJson): every
// radius in [kMinRadiusMm, kMaxRadiusMm], every bone at most kMaxBoneLengthMm.
inline constexpr double kMinRadiusMm = 5.0;
inline constexpr double kMaxRadiusMm = 500.0;
inline constexpr double kMaxBoneLengthMm = 2000.0;

struct Subject {
  std::string skeleton_name;
  // The skeleton's bone lengths (mm), as BoneLengthsMm gives them; from a
  // version-1 file, JointOffsetLengthsMm's instead (legacy_offset_keys).
  std::vector<std::pair<std::string, double>> bone_lengths_mm;
  // True when read from a version-1 subject.json, whose keys name each joint
  // with the distance from its parent joint (the parent's bone): Matches
  // compares them as such, and SubjectToJson writes version 1 again.
  bool legacy_offset_keys = false;
  // Indexed by BodyPart; every entry > 0. Foot radii are kept (and checked)
  // even when include_feet is false.
  std::array<PartRadii, kNumBodyParts> radii;
  bool include_feet = true;  // whether the body has the two foot cylinders
  // The head cylinder's length over the skeleton's neck-to-head-end distance.
  // A CMU head bone ends below the crown, and hair adds more: a measured
  // subject (track/subject_calibration.h) has 1.1-1.3. Shapes the cylinder
  // only; the head marker stays at the bone's end. In (0, 3].
  double head_length_scale = 1.0;

  const PartRadii& Radii(BodyPart part) const { return radii[static_cast<int>(part)]; }
  PartRadii& Radii(BodyPart part) { return radii[static_cast<int>(part)]; }

  // True when `skeleton` has this subject's name and bone lengths (to
  // tolerance_mm); otherwise false with a one-line reason in *why.
  bool Matches(const Skeleton& skeleton, std::string* why, double tolerance_mm = 1e-3) const;
};

// The bone lengths (mm) of `skeleton` by bone name, in skeleton order. A
// joint's bone runs from the joint to where its children start, or to its
// end site. Key "<joint>": that length, when its children (or its end site)
// all start at one point, as in every ASF (the ASF bone's `length`, in mm);
// "<joint>-><child>" for each child (and "<joint>->end" for an end site)
// when they start at different points (BVH's branching joints); a joint with
// neither: 0. The root's own offset is no bone and is left out.
std::vector<std::pair<std::string, double>> BoneLengthsMm(const Skeleton& skeleton);

// Version 1's keys: per joint, in skeleton order, the distance (mm) from its
// parent joint (root: from the origin), plus "<joint>.end" for an end site.
std::vector<std::pair<std::string, double>> JointOffsetLengthsMm(const Skeleton& skeleton);

// The subject with bone_lengths_mm keyed by bone (BoneLengthsMm of
// `skeleton`); the subject must match `skeleton`.
Subject WithBoneLengthsOf(Subject subject, const Skeleton& skeleton);

// Height (mm) of the skeleton at rest (every channel zero): the vertical
// extent of all joints and end sites. Less than the person's stature (a CMU
// skeleton's head bone ends below the crown, its toes above the sole): CMU
// adults measure 1.4-1.7 m, about 0.87 of their stature.
double RestStatureMm(const Skeleton& skeleton);

// A subject for `skeleton` with default radii: fixed fractions of
// RestStatureMm from average adult proportions (the fractions are listed in
// docs/formats/subject.md, "Defaults"; docs/decisions/body_default_radii.md).
// Derived from the skeleton only. Feet included.
Subject DefaultSubject(const Skeleton& skeleton);

// JSON (docs/formats/subject.md). SubjectFromJson throws llctrack::Error
// "source: problem" for missing keys, wrong types or sizes, unknown parts,
// non-finite or non-positive radii.
nlohmann::json SubjectToJson(const Subject& subject);
Subject SubjectFromJson(const nlohmann::json& json, const std::string& source);
Subject ReadSubjectJson(const std::string& path);
void WriteSubjectJson(const std::string& path, const Subject& subject);  // atomic

}  // namespace llctrack
