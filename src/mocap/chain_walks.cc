#include "llctrack/mocap/chain_walks.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "llctrack/mocap/resample.h"
#include "llctrack/util/angle.h"
#include "llctrack/util/check_failure.h"
#include "llctrack/util/error.h"

namespace llctrack {

namespace {

constexpr double kTurnStepDeg = 15.0;
constexpr double kAutoAreaMarginMm = 600.0;
constexpr double kMinTravelMm = 100.0;
constexpr double kOffsetToleranceMm = 0.01;
constexpr double kAxisTolerance = 1e-6;
constexpr int kMaxFrames = 10'000'000;

double DegToRad(double degrees) { return degrees * M_PI / 180.0; }

Eigen::Matrix3d YawRotation(double radians) {
  return Eigen::AngleAxisd(radians, Eigen::Vector3d::UnitY()).toRotationMatrix();
}

// A ground-plane vector (x, z) rotated about +Y: the (x, z) part of Ry * (x, 0,
// z).
Eigen::Vector2d RotateGround(const Eigen::Vector2d& xz, double radians) {
  const double c = std::cos(radians), s = std::sin(radians);
  return Eigen::Vector2d(c * xz.x() + s * xz.y(), -s * xz.x() + c * xz.y());
}

Eigen::Vector3d OnGround(const Eigen::Vector2d& xz) { return Eigen::Vector3d(xz.x(), 0, xz.y()); }

// Where the root's channels are in a frame (the root's slice starts at 0).
struct RootChannels {
  int position[3] = {-1, -1, -1};  // X, Y, Z translation
  int rotations = 0;
};

RootChannels FindRootChannels(const Skeleton& skeleton, const std::string& name) {
  if (skeleton.joints.empty()) throw Error(name + ": the skeleton has no joints");
  RootChannels root;
  const std::vector<ChannelType>& channels = skeleton.joints[0].channels;
  for (size_t c = 0; c < channels.size(); ++c) {
    if (IsRotation(channels[c]))
      ++root.rotations;
    else
      root.position[ChannelAxis(channels[c])] = static_cast<int>(c);
  }
  if (root.rotations != 3 || root.position[0] < 0 || root.position[1] < 0 || root.position[2] < 0)
    throw Error(name + ": the root joint '" + skeleton.joints[0].name +
                "' needs X/Y/Z position and three rotation channels to be chained");
  return root;
}

// A clip at the chain's frame rate, with its root split into ground position,
// height, heading and the tilt left after removing the heading.
struct ClipTrack {
  std::string name;
  Motion motion;
  std::vector<Eigen::Vector2d> ground_mm;  // root world (x, z)
  std::vector<double> height_mm;           // root world y
  std::vector<double> heading_rad;
  std::vector<Eigen::Quaterniond> tilt;  // Ry(-heading) * world_from_root

  int NumFrames() const { return motion.NumFrames(); }

  // Ground step into frame f and heading change, in the heading frame of
  // the frame before (frame 0 borrows frame 1's step).
  void Step(int f, Eigen::Vector2d* step_mm, double* turn_rad) const {
    const int to = std::max(f, 1);
    *step_mm = RotateGround(ground_mm[to] - ground_mm[to - 1], -heading_rad[to - 1]);
    *turn_rad = WrapAngle(heading_rad[to] - heading_rad[to - 1]);
  }
};

ClipTrack MakeClipTrack(const Motion& clip, const std::string& name, double fps) {
  ClipTrack track;
  track.name = name;
  track.motion = ResampleMotion(clip, fps);
  const Joint& root = track.motion.skeleton.joints[0];
  const RootChannels channels = FindRootChannels(track.motion.skeleton, name);
  for (int f = 0; f < track.NumFrames(); ++f) {
    const Eigen::VectorXd frame = track.motion.frames.row(f).transpose();
    Eigen::Vector3d position = root.offset_mm;
    for (int axis = 0; axis < 3; ++axis) position[axis] += frame[channels.position[axis]];
    const Eigen::Matrix3d world_from_root = JointLocalRotation(root, frame.data());
    const double heading = RootHeading(world_from_root);
    track.ground_mm.emplace_back(position.x(), position.z());
    track.height_mm.push_back(position.y());
    track.heading_rad.push_back(heading);
    track.tilt.emplace_back(YawRotation(-heading) * world_from_root);
  }
  return track;
}

// How different two frames' joint rotations are (the root excluded): the
// sum of squared Frobenius distances of the local rotations.
double PoseDistance(const Skeleton& skeleton, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double sum = 0.0;
  for (size_t j = 1; j < skeleton.joints.size(); ++j) {
    const Joint& joint = skeleton.joints[j];
    if (joint.channels.empty()) continue;
    const int offset = skeleton.ChannelOffset(static_cast<int>(j));
    sum += (JointLocalRotation(joint, a.data() + offset) -
            JointLocalRotation(joint, b.data() + offset))
               .squaredNorm();
  }
  return sum;
}

// The frame of `next` (within the window, leaving room for the overlap and
// one more frame) that best matches `previous` frame `frame`.
int MatchStart(const ClipTrack& previous, int frame, const ClipTrack& next, int window,
               int transition) {
  const Eigen::VectorXd target = previous.motion.frames.row(frame).transpose();
  const int last = std::min(window, next.NumFrames() - 2 * transition - 2);
  int best = 0;
  double best_distance = std::numeric_limits<double>::infinity();
  for (int s = 0; s <= last; ++s) {
    const double d =
        PoseDistance(next.motion.skeleton, target, next.motion.frames.row(s).transpose());
    if (d < best_distance) {
      best_distance = d;
      best = s;
    }
  }
  return best;
}

// The square area: centre, unit forward side direction, half-size.
struct Area {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Eigen::Vector2d forward = Eigen::Vector2d(0, 1);  // (x, z)
  double half_size = 0.0;

  // How far a ground point lies outside the square (<= 0 inside).
  double Excursion(const Eigen::Vector2d& point) const {
    const Eigen::Vector2d d = point - center;
    const Eigen::Vector2d left = RotateGround(forward, M_PI / 2);
    return std::max(std::abs(d.dot(forward)), std::abs(d.dot(left))) - half_size;
  }
};

double GroundTravel(const ClipTrack& track) {
  return (track.ground_mm.back() - track.ground_mm.front()).norm();
}

Area PlaceArea(const std::vector<ClipTrack>& tracks, double half_size_mm) {
  double longest = 0.0;
  for (const ClipTrack& track : tracks) longest = std::max(longest, GroundTravel(track));
  Area area;
  area.half_size = half_size_mm > 0 ? half_size_mm : 0.5 * longest + kAutoAreaMarginMm;
  const ClipTrack& first = tracks.front();
  const Eigen::Vector2d chord = first.ground_mm.back() - first.ground_mm.front();
  area.forward = chord.norm() >= kMinTravelMm
                     ? Eigen::Vector2d(chord.normalized())
                     : RotateGround(Eigen::Vector2d(0, 1), first.heading_rad.front());
  const Eigen::Vector2d middle = 0.5 * (first.ground_mm.back() + first.ground_mm.front());
  const Eigen::Vector2d left = RotateGround(area.forward, M_PI / 2);
  area.center = middle + std::min(0.5 * chord.norm(), area.half_size) * left;
  return area;
}

// One output frame to make: clip a's frame, blended with clip b's by w.
struct PlannedFrame {
  const ClipTrack* a = nullptr;
  int frame_a = 0;
  const ClipTrack* b = nullptr;  // null: a alone
  int frame_b = 0;
  double w = 0.0;
  double extra_turn_rad = 0.0;  // part of the junction's turn made in this frame
};

double Smoothstep(double x) { return x * x * (3.0 - 2.0 * x); }

// Weight of the next clip in overlap frame k of `transition`.
double BlendWeight(int k, int transition) { return Smoothstep((k + 1.0) / (transition + 1.0)); }

// Overlap frame k of the junction from `previous` (overlap starting at its
// frame `overlap_start`) into `next` (from its frame `start`), turning by
// `turn` over the overlap.
PlannedFrame OverlapFrame(const ClipTrack& previous, int overlap_start, const ClipTrack& next,
                          int start, int transition, double turn, int k) {
  const double w = BlendWeight(k, transition);
  const double w_before = k > 0 ? BlendWeight(k - 1, transition) : 0.0;
  return {&previous, overlap_start + k, &next, start + k, w, turn * (w - w_before)};
}

// The rest of a junction's turn, made in the first frame after the overlap.
double TurnLeftAfterOverlap(double turn, int transition) {
  return turn * (1.0 - BlendWeight(transition - 1, transition));
}

// The walker's ground position and heading, advanced frame by frame by the
// source frames' own steps (see the file comment).
struct RootState {
  Eigen::Vector2d position_mm = Eigen::Vector2d::Zero();
  double heading_rad = 0.0;

  void Advance(const PlannedFrame& plan) {
    Eigen::Vector2d step;
    double turn;
    plan.a->Step(plan.frame_a, &step, &turn);
    if (plan.b) {
      Eigen::Vector2d step_b;
      double turn_b;
      plan.b->Step(plan.frame_b, &step_b, &turn_b);
      step = (1.0 - plan.w) * step + plan.w * step_b;
      turn = (1.0 - plan.w) * turn + plan.w * turn_b;
    }
    position_mm += RotateGround(step, heading_rad);
    heading_rad += turn + plan.extra_turn_rad;
  }
};

// How far the walk would leave the area (<= 0: not at all) from `state` on,
// through the junction into `next` turning by `turn`, to the end of `next`.
double ExcursionAfterJunction(const Area& area, RootState state, const ClipTrack& previous,
                              int overlap_start, const ClipTrack& next, int start, int transition,
                              double turn) {
  double excursion = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < transition; ++k) {
    state.Advance(OverlapFrame(previous, overlap_start, next, start, transition, turn, k));
    excursion = std::max(excursion, area.Excursion(state.position_mm));
  }
  double pending = TurnLeftAfterOverlap(turn, transition);
  for (int f = start + transition; f < next.NumFrames(); ++f) {
    state.Advance({&next, f, nullptr, 0, 0.0, pending});
    pending = 0.0;
    excursion = std::max(excursion, area.Excursion(state.position_mm));
  }
  return excursion;
}

// The turn (radians) nearest the preferred one for which the walk stays in
// the area through the junction and the next clip (or leaves it least).
double ChooseTurn(const Area& area, const RootState& state, const ClipTrack& previous,
                  int overlap_start, const ClipTrack& next, int start, int transition,
                  double preferred_deg) {
  double best_turn = DegToRad(preferred_deg);
  double best_excursion = std::numeric_limits<double>::infinity();
  const int steps = static_cast<int>(std::round(180.0 / kTurnStepDeg));
  for (int i = 0; i <= 2 * steps; ++i) {
    const int j = (i % 2 == 1) ? -(i + 1) / 2 : i / 2;  // 0, -1, +1, -2, +2, ...
    const double turn = DegToRad(preferred_deg + j * kTurnStepDeg);
    const double excursion =
        ExcursionAfterJunction(area, state, previous, overlap_start, next, start, transition, turn);
    if (excursion <= 0.0) return turn;
    if (excursion < best_excursion) {
      best_excursion = excursion;
      best_turn = turn;
    }
  }
  return best_turn;
}

// Integrates the root over the planned frames and writes the channels.
class WalkBuilder {
 public:
  explicit WalkBuilder(const Skeleton& skeleton)
      : skeleton_(skeleton), root_(FindRootChannels(skeleton, skeleton.name)) {}

  void Emit(const PlannedFrame& plan) {
    if (rows_.empty()) {
      root_state_.position_mm = plan.a->ground_mm[plan.frame_a];
      root_state_.heading_rad = plan.a->heading_rad[plan.frame_a];
    } else {
      root_state_.Advance(plan);
    }
    rows_.push_back(PoseAt(plan));
  }

  const RootState& root_state() const { return root_state_; }
  int NumFrames() const { return static_cast<int>(rows_.size()); }

  Eigen::MatrixXd Frames() const {
    Eigen::MatrixXd frames(NumFrames(), skeleton_.NumChannels());
    for (int f = 0; f < NumFrames(); ++f) frames.row(f) = rows_[f].transpose();
    return frames;
  }

 private:
  Eigen::VectorXd PoseAt(const PlannedFrame& plan) const {
    const ClipTrack& a = *plan.a;
    Eigen::VectorXd row = a.motion.frames.row(plan.frame_a).transpose();
    Eigen::Quaterniond tilt = a.tilt[plan.frame_a];
    double height = a.height_mm[plan.frame_a];
    if (plan.b) {
      const ClipTrack& b = *plan.b;
      row = InterpolatePoses(skeleton_, row, b.motion.frames.row(plan.frame_b).transpose(), plan.w);
      tilt = tilt.slerp(plan.w, b.tilt[plan.frame_b]);
      height = (1.0 - plan.w) * height + plan.w * b.height_mm[plan.frame_b];
    }
    const Joint& root = skeleton_.joints[0];
    const Eigen::Matrix3d world_from_root =
        YawRotation(root_state_.heading_rad) * tilt.toRotationMatrix();
    // Nearest the previous output frame's angles, so root curves stay continuous.
    const Eigen::VectorXd reference = rows_.empty() ? row : rows_.back();
    SetJointLocalRotationNear(root, world_from_root, reference.data(), row.data());
    const Eigen::Vector3d translation =
        Eigen::Vector3d(root_state_.position_mm.x(), height, root_state_.position_mm.y()) -
        root.offset_mm;
    for (int axis = 0; axis < 3; ++axis) row[root_.position[axis]] = translation[axis];
    return row;
  }

  const Skeleton& skeleton_;
  RootChannels root_;
  RootState root_state_;
  std::vector<Eigen::VectorXd> rows_;
};

std::string ClipName(const ChainOptions& options, size_t i) {
  return i < options.clip_names.size() ? options.clip_names[i] : "clip " + std::to_string(i + 1);
}

std::vector<ClipTrack> PrepareClips(const std::vector<Motion>& clips, const ChainOptions& options,
                                    int transition) {
  std::vector<ClipTrack> tracks;
  for (size_t i = 0; i < clips.size(); ++i) {
    const std::string name = ClipName(options, i);
    std::string why;
    if (i > 0 && !SameSkeleton(clips.front().skeleton, clips[i].skeleton, &why))
      throw Error(name + ": not the same skeleton as " + ClipName(options, 0) +
                  " (chained clips must be of one subject): " + why);
    tracks.push_back(MakeClipTrack(clips[i], name, options.fps));
    if ((clips.size() > 1 || options.min_frames > 0) &&
        tracks.back().NumFrames() < 2 * transition + 2)
      throw Error(name + ": " + std::to_string(tracks.back().NumFrames()) + " frames at " +
                  std::to_string(options.fps) + " fps is too short for a " +
                  std::to_string(transition) + "-frame transition at each end");
  }
  return tracks;
}

}  // namespace

bool ChainOptions::Check(std::string* error) const {
  const CheckFailure fail(error);
  if (!(fps > 0.0 && std::isfinite(fps))) return fail("the frame rate must be positive");
  if (min_frames < 0 || min_frames > kMaxFrames)
    return fail("the frame count must be in [0, " + std::to_string(kMaxFrames) + "]");
  if (!(transition_s > 0.0 && std::isfinite(transition_s)))
    return fail("the transition time must be positive");
  if (!(match_window_s >= 0.0 && std::isfinite(match_window_s)))
    return fail("the match window must not be negative");
  if (!std::isfinite(turn_deg)) return fail("the turn angle must be finite");
  if (!(area_half_size_mm >= 0.0 && std::isfinite(area_half_size_mm)))
    return fail("the area half-size must not be negative");
  return true;
}

double RootHeading(const Eigen::Matrix3d& world_from_root) {
  const Eigen::Vector3d forward = world_from_root.col(2);
  return std::atan2(forward.x(), forward.z());
}

bool SameSkeleton(const Skeleton& a, const Skeleton& b, std::string* why) {
  const CheckFailure differ(why);
  if (a.joints.size() != b.joints.size())
    return differ(std::to_string(a.joints.size()) + " joints vs " +
                  std::to_string(b.joints.size()));
  for (size_t j = 0; j < a.joints.size(); ++j) {
    const Joint &ja = a.joints[j], &jb = b.joints[j];
    const std::string label = "joint " + std::to_string(j) + " ('" + ja.name + "')";
    if (ja.name != jb.name) return differ(label + " is '" + jb.name + "' in the other");
    if (ja.parent != jb.parent) return differ(label + " has another parent");
    if (ja.channels != jb.channels) return differ(label + " has other channels");
    if (!ja.axis_from_rest.isApprox(jb.axis_from_rest, kAxisTolerance))
      return differ(label + " has another axis");
    const double offset_gap = (ja.offset_mm - jb.offset_mm).norm();
    if (offset_gap > kOffsetToleranceMm)
      return differ(label + " offset differs by " + std::to_string(offset_gap) + " mm");
    if (ja.end_site_mm.has_value() != jb.end_site_mm.has_value() ||
        (ja.end_site_mm && (*ja.end_site_mm - *jb.end_site_mm).norm() > kOffsetToleranceMm))
      return differ(label + " has another end site");
  }
  return true;
}

Motion ChainWalks(const std::vector<Motion>& clips, const ChainOptions& options,
                  ChainReport* report) {
  std::string why;
  if (!options.Check(&why)) throw Error("chaining walks: " + why);
  if (clips.empty()) throw Error("chaining walks: no clips given");
  const int transition =
      std::max(1, static_cast<int>(std::round(options.transition_s * options.fps)));
  const int window = static_cast<int>(std::round(options.match_window_s * options.fps));
  const std::vector<ClipTrack> tracks = PrepareClips(clips, options, transition);
  const Area area = PlaceArea(tracks, options.area_half_size_mm);

  ChainReport local_report;
  ChainReport& out = report ? *report : local_report;
  out = ChainReport();
  out.area_center_mm = OnGround(area.center);
  out.area_forward = OnGround(area.forward);
  out.area_half_size_mm = area.half_size;
  out.transition_frames = transition;

  WalkBuilder builder(tracks.front().motion.skeleton);
  size_t piece = 0;  // pieces started so far - 1
  const ClipTrack* current = &tracks.front();
  int next_frame = 0;         // of `current`, the next one to emit
  double pending_turn = 0.0;  // rest of the last junction's turn
  out.segments.push_back({0, current->name, 0, 0, 0, 0, 0.0});
  const auto emit_alone = [&](int end) {
    for (; next_frame < end; ++next_frame) {
      builder.Emit({current, next_frame, nullptr, 0, 0.0, pending_turn});
      pending_turn = 0.0;
    }
  };
  for (;;) {
    const int frames_if_last = builder.NumFrames() + current->NumFrames() - next_frame;
    const bool more = piece + 1 < tracks.size() || frames_if_last < options.min_frames;
    if (!more) break;
    emit_alone(current->NumFrames() - transition);
    ++piece;
    const int clip = static_cast<int>(piece % tracks.size());
    const ClipTrack* next = &tracks[clip];
    const int overlap_start = current->NumFrames() - transition;
    const int start = MatchStart(*current, overlap_start, *next, window, transition);
    const double turn = ChooseTurn(area, builder.root_state(), *current, overlap_start, *next,
                                   start, transition, options.turn_deg);
    out.segments.back().frames = builder.NumFrames() + transition - out.segments.back().first_frame;
    out.segments.push_back(
        {clip, next->name, builder.NumFrames(), 0, start, transition, turn * 180.0 / M_PI});
    for (int k = 0; k < transition; ++k)
      builder.Emit(OverlapFrame(*current, overlap_start, *next, start, transition, turn, k));
    pending_turn = TurnLeftAfterOverlap(turn, transition);
    current = next;
    next_frame = start + transition;
    if (builder.NumFrames() > kMaxFrames)
      throw Error("chaining walks: more than " + std::to_string(kMaxFrames) + " frames");
  }
  emit_alone(current->NumFrames());
  out.segments.back().frames = builder.NumFrames() - out.segments.back().first_frame;

  Motion walk;
  walk.skeleton = tracks.front().motion.skeleton;
  walk.fps = options.fps;
  walk.frames = builder.Frames();
  return walk;
}

Motion ReadAndChainWalks(const std::vector<std::string>& paths, const MotionReadOptions& read,
                         ChainOptions options, ChainReport* report) {
  MotionReadOptions at_file_rate = read;
  at_file_rate.target_fps = 0.0;  // ChainWalks resamples once, to options.fps
  std::vector<Motion> clips;
  for (const std::string& path : paths) clips.push_back(ReadMotionFile(path, at_file_rate));
  if (options.clip_names.empty()) options.clip_names = paths;
  return ChainWalks(clips, options, report);
}

}  // namespace llctrack
