// A body for a person whose skeleton was not measured: bone lengths from a
// person height and average adult proportions, radii from DefaultSubject.
//
// Proportions come from reference skeletons of the same layout (e.g. the
// people a model was learned from, never the person being tracked): each is
// scaled to unit rest stature and their bone vectors are averaged, joint by
// joint, so the result has the average person's proportions and bone
// directions. SkeletonForHeight then scales it uniformly so that its rest
// stature is kRestStaturePerHeight x the person's height.
//
// Scaling is about the root: every joint offset and end site is multiplied,
// channels, axes and limits are kept, so a pose vector made for the layout
// fits every scaled skeleton (PoseParameterization::Matches).
#pragma once

#include <string>
#include <vector>

#include "llctrack/body/subject.h"
#include "llctrack/mocap/skeleton.h"

namespace llctrack {

// RestStatureMm (body/subject.h) over the person's standing height, in
// (0, 1]: a CMU skeleton's head bone ends below the crown and its toes above
// the sole. Default: docs/decisions/body_rest_stature.md.
inline constexpr double kRestStaturePerHeight = 0.87;

// Default person height (mm) when none is given: an average adult.
inline constexpr double kDefaultPersonHeightMm = 1700.0;

// The joint-by-joint mean of the reference skeletons' bone vectors (offsets
// and end sites), each skeleton first scaled to unit rest stature; names,
// channels, axes and limits from the first. Throws llctrack::Error when the
// list is empty, a skeleton has zero height, or the layouts differ (joint
// names, parents, channels, end sites).
Skeleton AverageSkeleton(const std::vector<Skeleton>& references);

// `skeleton` with every offset and end site multiplied by scale (> 0).
Skeleton ScaledSkeleton(const Skeleton& skeleton, double scale);

// `skeleton` scaled so that RestStatureMm = kRestStaturePerHeight x
// height_mm. Throws llctrack::Error for a height outside [500, 2500] mm (a
// flag value) or a skeleton of zero height.
Skeleton SkeletonForHeight(const Skeleton& skeleton, double height_mm);

// `subject` for `skeleton` scaled by `scale`: bone lengths of the scaled
// skeleton, every radius times scale. The subject must match `skeleton`.
Subject ScaledSubject(const Subject& subject, const Skeleton& skeleton, double scale);

}  // namespace llctrack
