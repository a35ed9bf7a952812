// Acclaim ASF (skeleton) / AMC (motion) files, the native format of the CMU
// motion capture database, read into the representation of
// llctrack/mocap/skeleton.h.
//
// Conversion (see docs/formats/mocap.md):
//  * One joint per bone plus "root" (index 0), depth-first in :hierarchy order.
//    A joint sits at the start of its bone, so a bone's children have
//    offset = direction * length of that bone, the root's children offset 0,
//    and a leaf bone gets end_site_mm = direction * length.
//  * Lengths: `:units length L` means 1 unit = 25.4 / L mm (CMU: L = 0.45),
//    also for the AMC root translation; L = 1 (inches) when absent. Angles in
//    degrees (`angle rad` / AMC `:RADIANS` are converted).
//  * `axis ax ay az XYZ` gives axis_from_rest = Rz(az) * Ry(ay) * Rx(ax) (the
//    order letters name the rotation applied first). The root's
//    `orientation` with the :root `axis` order gives the root's
//    axis_from_rest (identity in CMU files).
//  * AMC's `dof rx ry rz` means M = Rz * Ry * Rx, so the joint's channels are
//    listed [Z, Y, X] (BVH semantics: first listed outermost) and the AMC
//    columns are reversed: in general a joint's rotation channels are the
//    file's rotation dofs in reverse order, translations keep their slots.
//    Root: the 6 channels of `:root order` (CMU: TX TY TZ RX RY RZ ->
//    Xposition Yposition Zposition Zrotation Yrotation Xrotation).
//  * Bones without `dof` get no channels. Bone translation/length dofs
//    (tx, ty, tz, l) are rejected as unsupported.
// Malformed input throws llctrack::Error "path:line: expected ..., got ...".
#pragma once

#include <string>

#include "llctrack/mocap/skeleton.h"

namespace llctrack {

// Reads an ASF skeleton. Needs the :root, :bonedata and :hierarchy sections;
// every bone needs name, direction and length.
Skeleton ReadAsf(const std::string& path);

// Reads an AMC motion for `skeleton` (as returned by ReadAsf). Every frame
// must give values for every bone that has channels, each exactly once;
// frame numbers must increase by one. AMC stores no frame rate: `fps` is it
// (CMU: 120).
Motion ReadAmc(const std::string& amc_path, const Skeleton& skeleton, double fps = 120);

// ReadAsf + ReadAmc. An empty `asf_path` means: the single *.asf file in the
// AMC's folder; when there are several, <subject>.asf named by the AMC's
// file-name prefix ("07_01.amc" -> "07.asf"). Throws llctrack::Error when no
// ASF or no unambiguous one is found.
Motion ReadAsfAmc(const std::string& amc_path, const std::string& asf_path = "");

// Writes `skeleton` as an ASF that ReadAsf reads back as the same skeleton
// (names, parents, offsets and end sites to rounding, channels, axes,
// limits), in millimetres (`length 25.4`), atomically. Needs ASF's shape: the
// root at the origin with no end site, only the root with translation
// channels, the root's children starting at the root, and all children of a
// joint starting at one point. Throws llctrack::Error otherwise or when the
// file cannot be written.
void WriteAsf(const std::string& path, const Skeleton& skeleton);

// The ASF ReadAsfAmc would use for `amc_path` (the rule above).
std::string FindAsfForAmc(const std::string& amc_path);

}  // namespace llctrack
