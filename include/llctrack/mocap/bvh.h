// BVH (Biovision Hierarchy) motion files: reading into and writing out of the
// representation of llctrack/mocap/skeleton.h.
//
// Reader: any BVH with one ROOT — LF, CRLF or CR line endings; any channel
// order; 0 to 6 channels per joint (each of X/Y/Z position/rotation);
// "End Site" blocks; names made of several words. Rotation channels compose in
// their listed order (BVH's rule, see skeleton.h); all joints get the identity
// axis_from_rest. Offsets and translation channels are scaled to millimetres.
// Malformed input throws llctrack::Error "path:line: expected ..., got ...".
#pragma once

#include <string>

#include "llctrack/mocap/skeleton.h"

namespace llctrack {

struct BvhReadOptions {
  // Millimetres per BVH length unit. 0 (default) auto-detects: among mm (1),
  // cm (10), m (1000), inch (25.4) and the CMU ASF unit (25.4 / 0.45, used by
  // the CMU cgspeed BVH conversion), the unit that brings the rest-pose
  // height — the largest extent of the bounding box of all joints and end
  // sites with every channel at zero — closest (by ratio) to 1.7 m. A skeleton
  // of zero extent is read as millimetres. Pass a value > 0 to skip the guess,
  // e.g. 1 to read back any file written by WriteBvh exactly.
  double unit_mm = 0;
};

// Reads a BVH file. Motion::fps = 1 / "Frame Time", snapped to the nearest
// integer when within 1e-4 relative of it (".0083333" -> 120 fps).
Motion ReadBvh(const std::string& path, const BvhReadOptions& options = {});

// Millimetres per unit that BvhReadOptions::unit_mm = 0 picks for a skeleton
// whose offsets are in file units (exposed for tests and diagnostics).
double DetectBvhUnitMm(const Skeleton& skeleton_in_file_units);

// Writes `motion` as BVH in millimetres, atomically (util/atomic_file.h).
// Joints whose rotation BVH cannot state as is — a non-identity
// axis_from_rest (ASF axis) or 1 or 2 rotation channels — are written with
// three channels "Zrotation Yrotation Xrotation" holding the same local
// rotation (SetJointLocalRotationNear, continuous over frames), so the file
// has identity axes and reproduces the same joint positions. Leaf joints get
// an "End Site" (their end_site_mm, else a zero offset). Loads in Blender.
// Throws llctrack::Error when the folder is not writable.
void WriteBvh(const std::string& path, const Motion& motion);

// The skeleton and frames WriteBvh writes: `motion` with every joint
// converted as described above (same joint positions for every frame).
Motion ToBvhCompatible(const Motion& motion);

}  // namespace llctrack
