#include "llctrack/mocap/bvh.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <unordered_set>

#include "llctrack/util/atomic_file.h"
#include "llctrack/util/error.h"
#include "mocap/text_parse.h"

namespace llctrack {

namespace {

using mocap_internal::EqualsIgnoreCase;
using mocap_internal::ParseFiniteNumber;
using mocap_internal::ParseInteger;
using mocap_internal::Quote;
using mocap_internal::SplitLines;
using mocap_internal::SplitTokens;
using mocap_internal::TextLine;

// Bounds that keep a hostile file from exhausting memory or time; far above
// any real skeleton or capture.
constexpr int kMaxJoints = 10000;
constexpr long long kMaxFrames = 100000000;
constexpr double kStandingHeightMm = 1700.0;

// Walks the tokens of a text file line by line, remembering where each came
// from, for the hierarchy part of a BVH file.
class TokenCursor {
 public:
  TokenCursor(const std::string& path, const std::vector<TextLine>& lines)
      : path_(path), lines_(lines) {
    LoadLine(0);
  }

  bool AtEnd() {
    SkipEmptyLines();
    return line_index_ >= lines_.size();
  }

  // The next token; throws "expected <what>, got end of file" when none is left.
  std::string_view Next(const std::string& what) {
    if (AtEnd()) ThrowParseError(path_, LastLineNumber(), "expected " + what + ", got end of file");
    last_line_ = lines_[line_index_].number;
    return tokens_[token_index_++];
  }

  void Expect(std::string_view keyword) {
    const std::string what = "'" + std::string(keyword) + "'";
    const std::string_view token = Next(what);
    if (!EqualsIgnoreCase(token, keyword))
      ThrowParseError(path_, last_line_, "expected " + what + ", got " + Quote(token));
  }

  double NextNumber(const std::string& what) {
    const std::string_view token = Next(what);
    return ParseFiniteNumber(token, path_, last_line_, what);
  }

  // The next token plus any further tokens on the same line that are not
  // "{", joined by single spaces (joint names may contain spaces).
  std::string NextName(const std::string& what) {
    std::string name(Next(what));
    while (token_index_ < tokens_.size() && tokens_[token_index_] != "{")
      name += " " + std::string(tokens_[token_index_++]);
    return name;
  }

  // True when the last returned token ended its line.
  bool LineDone() const { return token_index_ >= tokens_.size(); }
  // Index (into `lines`) of the line after the one of the last token.
  size_t NextLineIndex() const { return line_index_ + 1; }
  int line() const { return last_line_; }

 private:
  void LoadLine(size_t index) {
    line_index_ = index;
    token_index_ = 0;
    tokens_ =
        index < lines_.size() ? SplitTokens(lines_[index].text) : std::vector<std::string_view>{};
  }
  void SkipEmptyLines() {
    while (line_index_ < lines_.size() && token_index_ >= tokens_.size()) LoadLine(line_index_ + 1);
  }
  int LastLineNumber() const { return lines_.empty() ? 1 : lines_.back().number; }

  const std::string& path_;
  const std::vector<TextLine>& lines_;
  size_t line_index_ = 0;
  size_t token_index_ = 0;
  std::vector<std::string_view> tokens_;
  int last_line_ = 1;
};

bool ParseChannelName(std::string_view token, ChannelType* type) {
  static const ChannelType kAll[] = {ChannelType::kXPosition, ChannelType::kYPosition,
                                     ChannelType::kZPosition, ChannelType::kXRotation,
                                     ChannelType::kYRotation, ChannelType::kZRotation};
  for (ChannelType t : kAll) {
    if (EqualsIgnoreCase(token, BvhChannelName(t))) {
      *type = t;
      return true;
    }
  }
  return false;
}

// Per open "{ ... }" joint block: what has been seen, to reject misplaced items.
struct OpenJoint {
  int joint = 0;
  bool has_offset = false;
  bool has_channels = false;
  bool has_children = false;
};

void ParseChannels(TokenCursor& in, const std::string& path, Joint* joint) {
  const int count = static_cast<int>(
      ParseInteger(in.Next("channel count"), 0, 6, path, in.line(), "channel count"));
  std::set<ChannelType> seen;
  for (int c = 0; c < count; ++c) {
    const std::string_view token = in.Next("channel name");
    ChannelType type;
    if (!ParseChannelName(token, &type))
      ThrowParseError(path, in.line(),
                      "expected a channel name (Xposition ... Zrotation), got " + Quote(token));
    if (!seen.insert(type).second)
      ThrowParseError(path, in.line(),
                      "expected each channel once in joint '" + joint->name + "', got " +
                          Quote(token) + " twice");
    joint->channels.push_back(type);
  }
}

Eigen::Vector3d ParseOffset(TokenCursor& in) {
  Eigen::Vector3d offset;
  for (int i = 0; i < 3; ++i) offset[i] = in.NextNumber("an OFFSET coordinate");
  return offset;
}

void ParseEndSite(TokenCursor& in, const std::string& path, Joint* joint) {
  const int line = in.line();
  in.Expect("Site");
  if (joint->end_site_mm)
    ThrowParseError(path, line, "expected one End Site in joint '" + joint->name + "', got two");
  in.Expect("{");
  in.Expect("OFFSET");
  joint->end_site_mm = ParseOffset(in);
  in.Expect("}");
}

// Parses "ROOT name { ... }" iteratively (no recursion, so nesting depth is
// bounded only by kMaxJoints). Offsets stay in file units.
Skeleton ParseHierarchy(TokenCursor& in, const std::string& path) {
  in.Expect("HIERARCHY");
  in.Expect("ROOT");
  Skeleton skeleton;
  skeleton.joints.push_back(Joint{});
  skeleton.joints[0].name = in.NextName("the root joint's name");
  std::unordered_set<std::string> names = {skeleton.joints[0].name};
  in.Expect("{");
  std::vector<OpenJoint> open = {OpenJoint{0}};
  const std::string kItems = "OFFSET, CHANNELS, JOINT, End Site or '}'";
  while (!open.empty()) {
    OpenJoint& top = open.back();
    Joint& joint = skeleton.joints[top.joint];
    const std::string_view token = in.Next(kItems);
    if (EqualsIgnoreCase(token, "OFFSET")) {
      if (top.has_offset)
        ThrowParseError(path, in.line(),
                        "expected one OFFSET in joint '" + joint.name + "', got two");
      joint.offset_mm = ParseOffset(in);
      top.has_offset = true;
    } else if (EqualsIgnoreCase(token, "CHANNELS")) {
      if (top.has_channels || top.has_children)
        ThrowParseError(path, in.line(),
                        "expected CHANNELS once, before the child joints of '" + joint.name +
                            "', got " + Quote(token) + " again or after a child");
      ParseChannels(in, path, &joint);
      top.has_channels = true;
    } else if (EqualsIgnoreCase(token, "JOINT")) {
      if (static_cast<int>(skeleton.joints.size()) >= kMaxJoints)
        ThrowParseError(path, in.line(),
                        "expected at most " + std::to_string(kMaxJoints) + " joints, got more");
      top.has_children = true;
      Joint child;
      child.parent = top.joint;
      child.name = in.NextName("a joint name");
      if (!names.insert(child.name).second)
        ThrowParseError(path, in.line(),
                        "expected unique joint names, got " + Quote(child.name) + " twice");
      in.Expect("{");
      skeleton.joints.push_back(std::move(child));
      open.push_back(OpenJoint{static_cast<int>(skeleton.joints.size()) - 1});
    } else if (EqualsIgnoreCase(token, "End")) {
      ParseEndSite(in, path, &joint);
    } else if (token == "}") {
      if (!top.has_offset)
        ThrowParseError(path, in.line(), "expected OFFSET in joint '" + joint.name + "', got '}'");
      open.pop_back();
    } else {
      ThrowParseError(path, in.line(), "expected " + kItems + ", got " + Quote(token));
    }
  }
  return skeleton;
}

double SnapFps(double fps) {
  const double rounded = std::round(fps);
  return rounded > 0 && std::abs(fps - rounded) <= 1e-4 * fps ? rounded : fps;
}

struct MotionHeader {
  long long frames = 0;
  double fps = 0;
  size_t first_data_line = 0;  // index into lines
  int frames_line = 0;
};

// Reads "Frames: N" and "Frame Time: t" starting at lines[index].
MotionHeader ParseMotionHeader(const std::vector<TextLine>& lines, size_t index,
                               const std::string& path) {
  auto next_tokens = [&](const std::string& what, int* line) {
    while (index < lines.size() && SplitTokens(lines[index].text).empty()) ++index;
    if (index >= lines.size())
      ThrowParseError(path, lines.empty() ? 1 : lines.back().number,
                      "expected " + what + ", got end of file");
    *line = lines[index].number;
    return SplitTokens(lines[index++].text);
  };
  MotionHeader header;
  int line = 0;
  auto tokens = next_tokens("'Frames: <count>'", &line);
  if (tokens.size() != 2 || !EqualsIgnoreCase(tokens[0], "Frames:"))
    ThrowParseError(path, line, "expected 'Frames: <count>', got " + Quote(lines[index - 1].text));
  header.frames = ParseInteger(tokens[1], 0, kMaxFrames, path, line, "a frame count");
  header.frames_line = line;
  tokens = next_tokens("'Frame Time: <seconds>'", &line);
  if (tokens.size() != 3 || !EqualsIgnoreCase(tokens[0], "Frame") ||
      !EqualsIgnoreCase(tokens[1], "Time:"))
    ThrowParseError(path, line,
                    "expected 'Frame Time: <seconds>', got " + Quote(lines[index - 1].text));
  const double frame_time = ParseFiniteNumber(tokens[2], path, line, "a frame time in seconds");
  if (frame_time <= 0 || !std::isfinite(1.0 / frame_time))
    ThrowParseError(path, line, "expected a positive frame time, got " + Quote(tokens[2]));
  // 10000 to 0.1 frames per second: beyond, resampling a clip would need
  // absurd numbers of frames, or none.
  if (frame_time < 1e-4 || frame_time > 10)
    ThrowParseError(path, line, "frame time " + Quote(tokens[2]) + " s is outside 0.0001 to 10 s");
  header.fps = SnapFps(1.0 / frame_time);
  header.first_data_line = index;
  return header;
}

// The frames' channel values (in file units), each within
// kMaxMotionAngleDeg (rotations) or kMaxMotionTranslationMm once scaled by
// unit_mm (translations).
Eigen::MatrixXd ParseFrames(const std::vector<TextLine>& lines, const MotionHeader& header,
                            const Skeleton& skeleton, double unit_mm, const std::string& path) {
  std::vector<bool> rotation;
  for (const Joint& joint : skeleton.joints)
    for (ChannelType type : joint.channels) rotation.push_back(IsRotation(type));
  const int num_channels = static_cast<int>(rotation.size());
  std::vector<const TextLine*> data;
  for (size_t i = header.first_data_line; i < lines.size(); ++i)
    if (!SplitTokens(lines[i].text).empty()) data.push_back(&lines[i]);
  if (static_cast<long long>(data.size()) < header.frames)
    ThrowParseError(path, lines.back().number,
                    "expected " + std::to_string(header.frames) + " frames (line " +
                        std::to_string(header.frames_line) + "), got " +
                        std::to_string(data.size()) + ": the motion is truncated");
  if (static_cast<long long>(data.size()) > header.frames)
    ThrowParseError(path, data[header.frames]->number,
                    "expected " + std::to_string(header.frames) + " frames (line " +
                        std::to_string(header.frames_line) + "), got more");
  Eigen::MatrixXd frames(header.frames, num_channels);
  for (long long f = 0; f < header.frames; ++f) {
    const auto tokens = SplitTokens(data[f]->text);
    if (static_cast<int>(tokens.size()) != num_channels)
      ThrowParseError(path, data[f]->number,
                      "expected " + std::to_string(num_channels) + " channel values, got " +
                          std::to_string(tokens.size()));
    for (int c = 0; c < num_channels; ++c) {
      frames(f, c) = ParseFiniteNumber(tokens[c], path, data[f]->number, "a channel value");
      if (rotation[c] ? !(std::abs(frames(f, c)) <= kMaxMotionAngleDeg)
                      : !(std::abs(frames(f, c) * unit_mm) <= kMaxMotionTranslationMm))
        ThrowParseError(
            path, data[f]->number,
            rotation[c]
                ? "expected an angle within 100000 degrees, got " + Quote(tokens[c])
                : "expected a translation within 10 km (10000000 mm), got " + Quote(tokens[c]));
    }
  }
  return frames;
}

// Rest-pose extent: the largest side of the bounding box of every joint and
// end site with all channels zero.
double RestPoseExtent(const Skeleton& skeleton) {
  const auto transforms =
      ComputeJointTransforms(skeleton, Eigen::VectorXd::Zero(skeleton.NumChannels()));
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (size_t j = 0; j < transforms.size(); ++j) {
    lo = lo.cwiseMin(transforms[j].translation());
    hi = hi.cwiseMax(transforms[j].translation());
    if (skeleton.joints[j].end_site_mm) {
      const Eigen::Vector3d end = transforms[j] * *skeleton.joints[j].end_site_mm;
      lo = lo.cwiseMin(end);
      hi = hi.cwiseMax(end);
    }
  }
  return (hi - lo).maxCoeff();
}

void ScaleLengths(double unit_mm, Motion* motion) {
  int column = 0;
  for (Joint& joint : motion->skeleton.joints) {
    joint.offset_mm *= unit_mm;
    if (joint.end_site_mm) *joint.end_site_mm *= unit_mm;
    for (ChannelType type : joint.channels) {
      if (!IsRotation(type)) motion->frames.col(column) *= unit_mm;
      ++column;
    }
  }
}

void CheckFinite(const Motion& motion, const std::string& path) {
  for (const Joint& joint : motion.skeleton.joints)
    if (!joint.offset_mm.allFinite() || (joint.end_site_mm && !joint.end_site_mm->allFinite()))
      ThrowFileError(path, "offsets of joint '" + joint.name + "' overflow when scaled to mm");
  if (!motion.frames.allFinite())
    ThrowFileError(path, "translation values overflow when scaled to mm");
}

}  // namespace

double DetectBvhUnitMm(const Skeleton& skeleton) {
  const double extent = RestPoseExtent(skeleton);
  if (!(extent > 0) || !std::isfinite(extent)) return 1.0;
  const double kCandidates[] = {1.0, 10.0, 1000.0, 25.4, 25.4 / 0.45};
  double best = 1.0, best_error = std::numeric_limits<double>::infinity();
  for (double unit : kCandidates) {
    const double error = std::abs(std::log(extent * unit / kStandingHeightMm));
    if (error < best_error) best = unit, best_error = error;
  }
  return best;
}

Motion ReadBvh(const std::string& path, const BvhReadOptions& options) {
  if (!(options.unit_mm >= 0) || !std::isfinite(options.unit_mm))
    ThrowFileError(path, "BvhReadOptions::unit_mm must be >= 0 (0 = auto-detect)");
  const std::string contents = ReadFileToString(path);
  const std::vector<TextLine> lines = SplitLines(contents);
  TokenCursor in(path, lines);
  Motion motion;
  motion.skeleton = ParseHierarchy(in, path);
  motion.skeleton.name = motion.skeleton.joints[0].name;
  in.Expect("MOTION");
  if (!in.LineDone())
    ThrowParseError(path, in.line(), "expected a line break after MOTION, got more text");
  const int num_channels = motion.skeleton.NumChannels();
  if (num_channels == 0)
    ThrowParseError(path, in.line(), "expected at least one channel in the hierarchy, got none");
  const MotionHeader header = ParseMotionHeader(lines, in.NextLineIndex(), path);
  motion.fps = header.fps;
  const double unit_mm = options.unit_mm > 0 ? options.unit_mm : DetectBvhUnitMm(motion.skeleton);
  motion.frames = ParseFrames(lines, header, motion.skeleton, unit_mm, path);
  ScaleLengths(unit_mm, &motion);
  motion.skeleton.file_unit_mm = unit_mm;
  CheckFinite(motion, path);
  motion.skeleton.Validate(path);
  return motion;
}

// ---------------------------------------------------------------- writing

namespace {

bool NeedsEulerConversion(const Joint& joint) {
  int rotations = 0;
  for (ChannelType type : joint.channels) rotations += IsRotation(type) ? 1 : 0;
  return rotations > 0 && (rotations < 3 || !joint.axis_from_rest.isIdentity(1e-12));
}

Joint WithEulerChannels(const Joint& joint) {
  Joint converted = joint;
  converted.axis_from_rest.setIdentity();
  converted.channels.clear();
  for (ChannelType type : joint.channels)
    if (!IsRotation(type)) converted.channels.push_back(type);
  for (ChannelType type :
       {ChannelType::kZRotation, ChannelType::kYRotation, ChannelType::kXRotation})
    converted.channels.push_back(type);
  return converted;
}

// Copies the translation channels of `from` (laid out as `from_joint`) into
// `to` (laid out as `to_joint`), matched by type.
void CopyTranslations(const Joint& from_joint, const double* from, const Joint& to_joint,
                      double* to) {
  for (size_t i = 0; i < from_joint.channels.size(); ++i) {
    if (IsRotation(from_joint.channels[i])) continue;
    for (size_t k = 0; k < to_joint.channels.size(); ++k)
      if (to_joint.channels[k] == from_joint.channels[i]) to[k] = from[i];
  }
}

std::string FormatNumber(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.12g", value == 0 ? 0.0 : value);
  return buffer;
}

std::string FormatVector(const Eigen::Vector3d& v) {
  return FormatNumber(v.x()) + " " + FormatNumber(v.y()) + " " + FormatNumber(v.z());
}

// Joint names on one line: whitespace inside a name becomes single spaces,
// which ReadBvh reads back as the same name.
std::string WritableName(const std::string& name) {
  std::string out;
  for (const auto& token : SplitTokens(name)) out += (out.empty() ? "" : " ") + std::string(token);
  return out;
}

// Depth-first order of the joints (the order BVH lists them and their channels).
std::vector<int> PreOrder(const Skeleton& skeleton, std::vector<std::vector<int>>* children) {
  children->assign(skeleton.joints.size(), {});
  for (size_t j = 1; j < skeleton.joints.size(); ++j)
    (*children)[skeleton.joints[j].parent].push_back(static_cast<int>(j));
  std::vector<int> order, stack = {0};
  while (!stack.empty()) {
    const int j = stack.back();
    stack.pop_back();
    order.push_back(j);
    for (auto it = (*children)[j].rbegin(); it != (*children)[j].rend(); ++it) stack.push_back(*it);
  }
  return order;
}

void AppendHierarchy(const Skeleton& skeleton, std::string* out) {
  std::vector<std::vector<int>> children;
  PreOrder(skeleton, &children);
  // Iterative DFS that emits each joint's opening on entry and "}" on exit.
  struct Visit {
    int joint;
    size_t next_child;
  };
  std::vector<Visit> stack = {{0, 0}};
  auto indent = [&](size_t depth) { return std::string(depth, '\t'); };
  auto open_joint = [&](int j, size_t depth) {
    const Joint& joint = skeleton.joints[j];
    *out += indent(depth) + (j == 0 ? "ROOT " : "JOINT ") + WritableName(joint.name) + "\n";
    *out += indent(depth) + "{\n";
    *out += indent(depth + 1) + "OFFSET " + FormatVector(joint.offset_mm) + "\n";
    *out += indent(depth + 1) + "CHANNELS " + std::to_string(joint.channels.size());
    for (ChannelType type : joint.channels) *out += std::string(" ") + BvhChannelName(type);
    *out += "\n";
  };
  open_joint(0, 0);
  while (!stack.empty()) {
    Visit& visit = stack.back();
    const size_t depth = stack.size() - 1;
    if (visit.next_child < children[visit.joint].size()) {
      const int child = children[visit.joint][visit.next_child++];
      open_joint(child, depth + 1);
      stack.push_back({child, 0});
      continue;
    }
    const Joint& joint = skeleton.joints[visit.joint];
    if (joint.end_site_mm || children[visit.joint].empty()) {
      const Eigen::Vector3d end = joint.end_site_mm.value_or(Eigen::Vector3d::Zero());
      *out += indent(depth + 1) + "End Site\n" + indent(depth + 1) + "{\n";
      *out += indent(depth + 2) + "OFFSET " + FormatVector(end) + "\n";
      *out += indent(depth + 1) + "}\n";
    }
    *out += indent(depth) + "}\n";
    stack.pop_back();
  }
}

}  // namespace

Motion ToBvhCompatible(const Motion& motion) {
  const Skeleton& source = motion.skeleton;
  Motion result;
  result.fps = motion.fps;
  result.skeleton = source;
  std::vector<bool> convert(source.joints.size());
  for (size_t j = 0; j < source.joints.size(); ++j) {
    convert[j] = NeedsEulerConversion(source.joints[j]);
    if (convert[j]) result.skeleton.joints[j] = WithEulerChannels(source.joints[j]);
  }
  result.frames.setZero(motion.NumFrames(), result.skeleton.NumChannels());
  Eigen::VectorXd previous = Eigen::VectorXd::Zero(result.skeleton.NumChannels());
  for (int f = 0; f < motion.NumFrames(); ++f) {
    const Eigen::VectorXd in = motion.frames.row(f).transpose();
    Eigen::VectorXd out = Eigen::VectorXd::Zero(result.skeleton.NumChannels());
    int in_offset = 0, out_offset = 0;
    for (size_t j = 0; j < source.joints.size(); ++j) {
      const Joint& from = source.joints[j];
      const Joint& to = result.skeleton.joints[j];
      if (convert[j]) {
        CopyTranslations(from, in.data() + in_offset, to, out.data() + out_offset);
        SetJointLocalRotationNear(to, JointLocalRotation(from, in.data() + in_offset),
                                  previous.data() + out_offset, out.data() + out_offset);
      } else {
        out.segment(out_offset, to.channels.size()) = in.segment(in_offset, from.channels.size());
      }
      in_offset += static_cast<int>(from.channels.size());
      out_offset += static_cast<int>(to.channels.size());
    }
    result.frames.row(f) = out.transpose();
    previous = out;
  }
  return result;
}

void WriteBvh(const std::string& path, const Motion& motion) {
  motion.skeleton.Validate(path);
  if (motion.frames.cols() != motion.skeleton.NumChannels())
    ThrowFileError(path, "cannot write BVH: motion has " + std::to_string(motion.frames.cols()) +
                             " channels per frame, skeleton " +
                             std::to_string(motion.skeleton.NumChannels()));
  if (!(motion.fps > 0) || !std::isfinite(motion.fps))
    ThrowFileError(path, "cannot write BVH: fps must be positive, got " + FormatNumber(motion.fps));
  if (!motion.frames.allFinite())
    ThrowFileError(path, "cannot write BVH: non-finite channel value");
  for (const Joint& joint : motion.skeleton.joints)
    if (WritableName(joint.name).empty())
      ThrowFileError(path, "cannot write BVH: a joint has an empty name");
  const Motion bvh = ToBvhCompatible(motion);
  std::string out = "HIERARCHY\n";
  AppendHierarchy(bvh.skeleton, &out);
  out += "MOTION\nFrames: " + std::to_string(bvh.NumFrames()) + "\n";
  out += "Frame Time: " + FormatNumber(1.0 / bvh.fps) + "\n";
  // Channel values in the order the hierarchy lists them (depth first).
  std::vector<std::vector<int>> children;
  const std::vector<int> order = PreOrder(bvh.skeleton, &children);
  std::vector<int> columns;
  for (int j : order) {
    const int offset = bvh.skeleton.ChannelOffset(j);
    for (size_t c = 0; c < bvh.skeleton.joints[j].channels.size(); ++c)
      columns.push_back(offset + static_cast<int>(c));
  }
  for (int f = 0; f < bvh.NumFrames(); ++f) {
    std::string line;
    for (int column : columns)
      line += (line.empty() ? "" : " ") + FormatNumber(bvh.frames(f, column));
    out += line + "\n";
  }
  WriteFileAtomically(path, out);
}

}  // namespace llctrack
