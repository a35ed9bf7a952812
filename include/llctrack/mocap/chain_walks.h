// Long walks from short clips: chaining mocap clips of one subject into one
// continuous walk that stays inside a bounded square area (a CMU walk lasts a
// few seconds, while the paper tracks 400+ frames; `llctrack synth --concat`,
// `llctrack experiment --long`).
//
// How clips are joined. Every clip is first resampled to ChainOptions::fps
// (mocap/resample.h). Consecutive clips A, B overlap by T =
// round(transition_s * fps) frames: A's last T frames are blended with T
// frames of B starting at B's frame s, where s (within B's first
// match_window_s) is the frame whose joint rotations best match A's first
// overlapping frame, so the two gaits are in phase. In the overlap, frame k
// (0 <= k < T) weighs B by w_k = smoothstep((k + 1) / (T + 1)): joint
// rotations are slerped (InterpolatePoses), the root's tilt relative to its
// heading is slerped, the root height is interpolated.
//
// How the walker moves. The root's ground position and heading are not
// copied but integrated: each output frame advances by its source frame's
// ground step and heading change, both expressed relative to the source's
// heading (blended in overlaps), rotated into the output's current heading.
// So the root never jumps, and outside overlaps the walk is a rigid motion
// (rotation about +Y plus translation) of its clip. The first clip keeps its
// own coordinates. At each junction the walk additionally turns by an angle
// spread over the overlap with the same weights (w_k - w_{k-1}).
//
// Heading: the yaw about world +Y of the root's +Z axis,
// atan2((R e_z).x, (R e_z).z) — the same angle as PoseState::heading_rad.
// Positive turns are to the walker's left (counter-clockwise seen from +Y).
//
// Turn rule (staying in the area). The area is a square of half-size H whose
// sides are parallel and perpendicular to the first clip's travel, placed so
// the first clip's chord (start to end on the ground, length L_1) runs
// min(L_1 / 2, H) to the right of the centre, parallel to a side: with the
// centre on the walker's left, left turns of 90 deg walk around the square. At
// each junction the turn is the candidate nearest turn_deg, among turn_deg + j
// * 15 deg (j = 0, -1, +1, -2, +2, ... up to +-180 deg), for which the next
// clip's pelvis path (predicted as a rigid copy from the junction) stays inside
// the square; when none fits, the candidate whose path leaves it least.
#pragma once

#include <string>
#include <vector>

#include "llctrack/mocap/motion_io.h"
#include "llctrack/mocap/skeleton.h"

namespace llctrack {

struct ChainOptions {
  double fps = 30.0;  // frame rate of the chained walk; clips are resampled to it
  // 0: every clip once, in order. > 0: after every clip once, the list is
  // cycled again from the first until the walk has at least min_frames
  // frames; the walk ends where its last clip ends (never mid-step).
  int min_frames = 0;
  double transition_s = 0.4;    // overlap of consecutive clips, seconds (> 0)
  double match_window_s = 1.2;  // where in the next clip to look for its start (>= 0), s
  double turn_deg = 90.0;       // preferred heading change per junction; + = left
  // Half-size H of the square area, mm; 0 = automatic: half the longest
  // clip's ground travel plus 600 mm (room for the body and the sway).
  double area_half_size_mm = 0.0;
  // Names of the clips (file names) for error messages and the report;
  // empty = "clip 1", "clip 2", ...
  std::vector<std::string> clip_names;

  // False (with a reason) for a non-positive fps or transition, a negative
  // frame count, window or area, or a non-finite turn.
  bool Check(std::string* error) const;
};

// One piece of the walk: output frames [first_frame, first_frame + frames)
// show clip `clip` (resampled) from its frame `first_source_frame` on; the
// first `blend_frames` of them are the overlap with the previous piece.
struct ChainSegment {
  int clip = 0;  // index into the input clips
  std::string name;
  int first_frame = 0;
  int frames = 0;
  int first_source_frame = 0;
  int blend_frames = 0;
  double turn_deg = 0.0;  // turn made entering this piece (0 for the first)
};

struct ChainReport {
  std::vector<ChainSegment> segments;
  // The square area, on the ground plane (y is 0 in both vectors).
  Eigen::Vector3d area_center_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d area_forward = Eigen::Vector3d::UnitZ();  // unit, one pair of sides
  double area_half_size_mm = 0.0;
  int transition_frames = 0;
};

// The chained walk at options.fps (see the file comment). All clips must have
// the same skeleton (joint names, parents, channels, axes, and offsets within
// 0.01 mm: one subject); the result has that skeleton. Throws llctrack::Error
// naming the clip when: the options fail Check, there are no clips, a clip's
// skeleton differs from the first's, the root lacks X/Y/Z position and three
// rotation channels, a clip has fewer than 2 * transition + 2 frames after
// resampling, or the walk would exceed 10^7 frames. `report` (optional)
// receives the pieces and the area.
Motion ChainWalks(const std::vector<Motion>& clips, const ChainOptions& options,
                  ChainReport* report = nullptr);

// Reads every file (ReadMotionFile with `read`; read.target_fps is ignored)
// and chains them, named by their paths unless options.clip_names is set.
// A missing or malformed file throws llctrack::Error naming it.
Motion ReadAndChainWalks(const std::vector<std::string>& paths, const MotionReadOptions& read,
                         ChainOptions options, ChainReport* report = nullptr);

// True when `a` and `b` are the same skeleton in the sense above; otherwise
// false with a one-line reason in *why (when non-null).
bool SameSkeleton(const Skeleton& a, const Skeleton& b, std::string* why);

// Heading of the root's rotation (radians), as defined above.
double RootHeading(const Eigen::Matrix3d& world_from_root);

}  // namespace llctrack
