#include "llctrack/mocap/asf_amc.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <unordered_map>

#include "llctrack/util/atomic_file.h"
#include "llctrack/util/error.h"
#include "mocap/text_parse.h"

namespace llctrack {

namespace {

namespace fs = std::filesystem;
using mocap_internal::EqualsIgnoreCase;
using mocap_internal::ParseFiniteNumber;
using mocap_internal::ParseInteger;
using mocap_internal::Quote;
using mocap_internal::SplitLines;
using mocap_internal::SplitParenthesizedPairs;
using mocap_internal::SplitTokens;
using mocap_internal::TextLine;
using Tokens = std::vector<std::string_view>;

constexpr double kInchMm = 25.4;
constexpr double kDegPerRad = 180.0 / M_PI;

// ------------------------------------------------------------------ ASF

struct AsfBone {
  std::string name;
  int line = 0;  // of its "begin"
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();
  double length = 0;
  bool has_direction = false, has_length = false;
  Eigen::Matrix3d axis = Eigen::Matrix3d::Identity();
  std::vector<ChannelType> channels;   // already in skeleton.h order
  std::vector<ChannelType> file_dofs;  // the `dof` line's order
  // `limits`: one (min max) pair per dof, file order, degrees.
  std::vector<std::pair<double, double>> limits;
};

struct AsfRoot {
  bool present = false;
  int line = 0;
  std::vector<ChannelType> channels;
  std::string axis_order = "XYZ";
  Eigen::Vector3d orientation = Eigen::Vector3d::Zero();
};

struct AsfHierarchyLine {
  int line = 0;
  std::string parent;
  std::vector<std::string> children;
};

struct AsfFile {
  std::string name;
  double length_unit_mm = kInchMm;
  double angle_to_deg = 1.0;
  AsfRoot root;
  bool has_bonedata = false, has_hierarchy = false;
  std::vector<AsfBone> bones;
  std::vector<AsfHierarchyLine> hierarchy;
};

// Rotation for angles (deg, by axis x, y, z) applied in `order`, the first
// letter first: "XYZ" -> Rz * Ry * Rx.
Eigen::Matrix3d RotationFromAngles(const Eigen::Vector3d& angles_deg, const std::string& order) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  for (char c : order) {
    const int axis = c - 'X';
    r = Eigen::AngleAxisd(angles_deg[axis] / kDegPerRad, Eigen::Vector3d::Unit(axis)) * r;
  }
  return r;
}

// Reverses the order of the rotation channels, leaving translations in
// their slots. Its own inverse; maps AMC column order <-> skeleton.h order.
std::vector<ChannelType> ReverseRotationOrder(std::vector<ChannelType> channels) {
  std::vector<ChannelType> rotations;
  for (ChannelType type : channels)
    if (IsRotation(type)) rotations.push_back(type);
  for (ChannelType& type : channels) {
    if (!IsRotation(type)) continue;
    type = rotations.back();
    rotations.pop_back();
  }
  return channels;
}

class AsfParser {
 public:
  explicit AsfParser(const std::string& path) : path_(path) {}

  AsfFile Parse() {
    const std::string contents = ReadFileToString(path_);
    for (const TextLine& line : SplitLines(contents)) {
      line_ = line.number;
      const Tokens tokens = SplitTokens(line.text);
      if (tokens.empty() || tokens[0][0] == '#') continue;
      if (tokens[0][0] == ':') {
        StartSection(tokens);
      } else {
        ParseSectionLine(tokens);
      }
    }
    line_ = std::max(line_, 1);  // errors about missing parts: at the last line
    if (in_bone_) Fail("'end' of bone '" + file_.bones.back().name + "'", "end of file");
    if (in_block_) Fail("'end' of :hierarchy", "end of file");
    if (!file_.root.present) Fail("a :root section", "none");
    if (!file_.has_bonedata) Fail("a :bonedata section", "none");
    if (!file_.has_hierarchy) Fail("a :hierarchy section", "none");
    return file_;
  }

 private:
  [[noreturn]] void Fail(const std::string& expected, const std::string& got) const {
    ThrowParseError(path_, line_, "expected " + expected + ", got " + got);
  }

  double Number(std::string_view token, const std::string& what) const {
    return ParseFiniteNumber(token, path_, line_, what);
  }

  void ExpectCount(const Tokens& tokens, size_t count, const std::string& what) const {
    if (tokens.size() != count)
      Fail(what, std::to_string(tokens.size() - 1) + " value(s) after " + Quote(tokens[0]));
  }

  Eigen::Vector3d Vector(const Tokens& tokens, size_t first, const std::string& what) const {
    return Eigen::Vector3d(Number(tokens[first], what), Number(tokens[first + 1], what),
                           Number(tokens[first + 2], what));
  }

  void StartSection(const Tokens& tokens) {
    if (in_bone_ || in_block_) Fail("'end'", Quote(tokens[0]));
    section_ = std::string(tokens[0]);
    if (section_ == ":name" && tokens.size() > 1) file_.name = std::string(tokens[1]);
    if (section_ == ":root") {
      if (file_.root.present) Fail("one :root section", "a second");
      file_.root.present = true;
      file_.root.line = line_;
    }
    if (section_ == ":bonedata") file_.has_bonedata = true;
    if (section_ == ":hierarchy") file_.has_hierarchy = true;
  }

  void ParseSectionLine(const Tokens& tokens) {
    if (section_ == ":units") return ParseUnits(tokens);
    if (section_ == ":root") return ParseRoot(tokens);
    if (section_ == ":bonedata") return ParseBoneLine(tokens);
    if (section_ == ":hierarchy") return ParseHierarchyLine(tokens);
    // :version, :name, :documentation and unknown sections carry nothing we use.
  }

  void ParseUnits(const Tokens& tokens) {
    if (EqualsIgnoreCase(tokens[0], "length")) {
      ExpectCount(tokens, 2, "'length <value>'");
      const double length = Number(tokens[1], "a positive length unit");
      if (!(length > 0)) Fail("a positive length unit", Quote(tokens[1]));
      file_.length_unit_mm = kInchMm / length;
    } else if (EqualsIgnoreCase(tokens[0], "angle")) {
      ExpectCount(tokens, 2, "'angle deg' or 'angle rad'");
      if (EqualsIgnoreCase(tokens[1], "deg")) {
        file_.angle_to_deg = 1.0;
      } else if (EqualsIgnoreCase(tokens[1], "rad")) {
        file_.angle_to_deg = kDegPerRad;
      } else {
        Fail("'deg' or 'rad'", Quote(tokens[1]));
      }
    }  // "mass" and others do not affect geometry.
  }

  // Rotation channel type from "rx"/"RX"; translation from "tx"/"TX".
  bool ParseDof(std::string_view token, ChannelType* type) const {
    static const std::pair<const char*, ChannelType> kDofs[] = {
        {"tx", ChannelType::kXPosition}, {"ty", ChannelType::kYPosition},
        {"tz", ChannelType::kZPosition}, {"rx", ChannelType::kXRotation},
        {"ry", ChannelType::kYRotation}, {"rz", ChannelType::kZRotation}};
    for (const auto& [name, t] : kDofs) {
      if (EqualsIgnoreCase(token, name)) {
        *type = t;
        return true;
      }
    }
    return false;
  }

  // The file lists dofs in AMC column order; skeleton.h lists rotation
  // channels outermost first, i.e. reversed (rx ry rz -> M = Rz Ry Rx).
  std::vector<ChannelType> DofsToChannels(const Tokens& tokens, bool allow_translation) const {
    std::vector<ChannelType> channels;
    std::set<ChannelType> seen;
    for (size_t i = 1; i < tokens.size(); ++i) {
      ChannelType type;
      const char* expected = allow_translation ? "a dof (TX TY TZ RX RY RZ)" : "a dof (rx ry rz)";
      if (!ParseDof(tokens[i], &type) || (!allow_translation && !IsRotation(type)))
        Fail(expected, Quote(tokens[i]));
      if (!seen.insert(type).second) Fail("each dof once", Quote(tokens[i]) + " twice");
      channels.push_back(type);
    }
    return ReverseRotationOrder(channels);
  }

  void ParseRoot(const Tokens& tokens) {
    AsfRoot& root = file_.root;
    if (EqualsIgnoreCase(tokens[0], "order")) {
      root.channels = DofsToChannels(tokens, /*allow_translation=*/true);
    } else if (EqualsIgnoreCase(tokens[0], "axis")) {
      ExpectCount(tokens, 2, "'axis <order>'");
      root.axis_order = AxisOrder(tokens[1]);
    } else if (EqualsIgnoreCase(tokens[0], "orientation")) {
      ExpectCount(tokens, 4, "'orientation <x> <y> <z>'");
      root.orientation = Vector(tokens, 1, "an orientation angle");
    } else if (EqualsIgnoreCase(tokens[0], "position")) {
      // The AMC root translation is the root's absolute position (CMU's
      // convention; `position` is 0 0 0 there), so the rest position is unused.
      ExpectCount(tokens, 4, "'position <x> <y> <z>'");
      Vector(tokens, 1, "a position coordinate");
    } else {
      Fail("order, axis, position or orientation in :root", Quote(tokens[0]));
    }
  }

  std::string AxisOrder(std::string_view token) const {
    std::string order;
    for (char c : token) order += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    std::string sorted = order;
    std::sort(sorted.begin(), sorted.end());
    if (sorted != "XYZ") Fail("an axis order (a permutation of XYZ)", Quote(token));
    return order;
  }

  void ParseBoneLine(const Tokens& tokens) {
    if (!in_bone_) {
      if (!EqualsIgnoreCase(tokens[0], "begin")) Fail("'begin' of a bone", Quote(tokens[0]));
      in_bone_ = true;
      file_.bones.emplace_back();
      file_.bones.back().line = line_;
      return;
    }
    AsfBone& bone = file_.bones.back();
    const std::string_view key = tokens[0];
    const bool continues_limits = in_limits_ && !key.empty() && key[0] == '(';
    in_limits_ = false;
    if (continues_limits || EqualsIgnoreCase(key, "limits")) {
      ParseLimits(tokens, continues_limits ? 0 : 1, &bone);
      in_limits_ = true;
    } else if (EqualsIgnoreCase(key, "end")) {
      in_bone_ = false;
      if (!bone.limits.empty() && bone.limits.size() != bone.file_dofs.size())
        Fail("one (min max) limits pair per dof of bone '" + bone.name + "' (" +
                 std::to_string(bone.file_dofs.size()) + ")",
             std::to_string(bone.limits.size()));
      if (bone.name.empty())
        Fail("a 'name' in the bone that begins on line " + std::to_string(bone.line), "'end'");
      if (!bone.has_direction) Fail("a 'direction' in bone '" + bone.name + "'", "'end'");
      if (!bone.has_length) Fail("a 'length' in bone '" + bone.name + "'", "'end'");
    } else if (EqualsIgnoreCase(key, "name")) {
      ExpectCount(tokens, 2, "'name <bone>'");
      bone.name = std::string(tokens[1]);
    } else if (EqualsIgnoreCase(key, "direction")) {
      ExpectCount(tokens, 4, "'direction <x> <y> <z>'");
      bone.direction = Vector(tokens, 1, "a direction component");
      // A unit vector by the format; a zero one would put the bone's end on
      // its start whatever its length.
      if (bone.direction.norm() < 1e-6) Fail("a nonzero direction", "0 0 0");
      bone.has_direction = true;
    } else if (EqualsIgnoreCase(key, "length")) {
      ExpectCount(tokens, 2, "'length <value>'");
      bone.length = Number(tokens[1], "a bone length");
      if (bone.length < 0) Fail("a bone length >= 0", Quote(tokens[1]));
      bone.has_length = true;
    } else if (EqualsIgnoreCase(key, "axis")) {
      ExpectCount(tokens, 5, "'axis <ax> <ay> <az> <order>'");
      bone.axis = RotationFromAngles(Vector(tokens, 1, "an axis angle") * file_.angle_to_deg,
                                     AxisOrder(tokens[4]));
    } else if (EqualsIgnoreCase(key, "dof")) {
      bone.channels = DofsToChannels(tokens, /*allow_translation=*/false);
      bone.file_dofs = ReverseRotationOrder(bone.channels);
    } else if (!EqualsIgnoreCase(key, "id") && !EqualsIgnoreCase(key, "bodymass") &&
               !EqualsIgnoreCase(key, "cofmass")) {  // read, unused
      Fail(key[0] == '(' ? "'limits' before a (min max) pair"
                         : "a bone entry (id, name, direction, length, axis, dof, limits, "
                           "bodymass, cofmass)",
           Quote(key));
    }
  }

  // "(min max)" pairs from tokens[first...] (SplitParenthesizedPairs).
  void ParseLimits(const Tokens& tokens, size_t first, AsfBone* bone) const {
    const Tokens rest(tokens.begin() + static_cast<std::ptrdiff_t>(first), tokens.end());
    for (const auto& [min, max] : SplitParenthesizedPairs(rest, path_, line_, "limits")) {
      const double low = Number(min, "a limit") * file_.angle_to_deg;
      const double high = Number(max, "a limit") * file_.angle_to_deg;
      if (!(low <= high)) Fail("a limit with min <= max", Quote(rest[0]));
      bone->limits.emplace_back(low, high);
    }
  }

  void ParseHierarchyLine(const Tokens& tokens) {
    if (EqualsIgnoreCase(tokens[0], "begin")) {
      if (in_block_) Fail("'end'", "'begin'");
      in_block_ = true;
      return;
    }
    if (!in_block_) Fail("'begin' of :hierarchy", Quote(tokens[0]));
    if (EqualsIgnoreCase(tokens[0], "end")) {
      in_block_ = false;
      return;
    }
    AsfHierarchyLine entry;
    entry.line = line_;
    entry.parent = std::string(tokens[0]);
    for (size_t i = 1; i < tokens.size(); ++i) entry.children.emplace_back(tokens[i]);
    file_.hierarchy.push_back(std::move(entry));
  }

 private:
  const std::string& path_;
  AsfFile file_;
  std::string section_;
  int line_ = 1;
  bool in_bone_ = false, in_block_ = false;
  bool in_limits_ = false;  // the last bone line was `limits` or its continuation
};

// Builds the skeleton: joints depth first from the root along :hierarchy.
Skeleton BuildSkeleton(const AsfFile& asf, const std::string& path) {
  std::unordered_map<std::string, int> bone_index;
  for (size_t b = 0; b < asf.bones.size(); ++b) {
    const AsfBone& bone = asf.bones[b];
    if (bone.name == "root")
      ThrowParseError(path, bone.line, "expected a bone name other than 'root', got 'root'");
    if (!bone_index.emplace(bone.name, static_cast<int>(b)).second)
      ThrowParseError(path, bone.line,
                      "expected unique bone names, got " + Quote(bone.name) + " twice");
  }
  // children[b + 1] = bones attached to bone b (index 0: the root).
  std::vector<std::vector<int>> children(asf.bones.size() + 1);
  std::vector<bool> has_parent(asf.bones.size(), false);
  for (const AsfHierarchyLine& entry : asf.hierarchy) {
    int parent = 0;
    if (entry.parent != "root") {
      const auto it = bone_index.find(entry.parent);
      if (it == bone_index.end())
        ThrowParseError(path, entry.line, "expected 'root' or a bone, got " + Quote(entry.parent));
      parent = it->second + 1;
    }
    for (const std::string& child : entry.children) {
      const auto it = bone_index.find(child);
      if (it == bone_index.end())
        ThrowParseError(path, entry.line, "expected a bone name, got " + Quote(child));
      if (has_parent[it->second])
        ThrowParseError(path, entry.line,
                        "expected one parent per bone, got a second for " + Quote(child));
      has_parent[it->second] = true;
      children[parent].push_back(it->second + 1);
    }
  }
  Skeleton skeleton;
  skeleton.name = asf.name;
  skeleton.file_unit_mm = asf.length_unit_mm;
  Joint root;
  root.name = "root";
  root.channels = asf.root.channels;
  root.axis_from_rest =
      RotationFromAngles(asf.root.orientation * asf.angle_to_deg, asf.root.axis_order);
  skeleton.joints.push_back(root);
  // Iterative depth-first walk; node 0 = root, node b + 1 = bone b. A joint
  // is numbered when popped, so parents come first and siblings keep their
  // listed order. A joint starts where its parent's bone ends.
  struct Pending {
    int node;
    int parent_joint;
    Eigen::Vector3d offset_mm;
  };
  std::vector<Pending> stack;
  for (auto it = children[0].rbegin(); it != children[0].rend(); ++it)
    stack.push_back({*it, 0, Eigen::Vector3d::Zero()});
  while (!stack.empty()) {
    const Pending pending = stack.back();
    stack.pop_back();
    const AsfBone& bone = asf.bones[pending.node - 1];
    Joint joint;
    joint.name = bone.name;
    joint.parent = pending.parent_joint;
    joint.offset_mm = pending.offset_mm;
    joint.axis_from_rest = bone.axis;
    joint.channels = bone.channels;
    if (!bone.limits.empty()) {
      for (ChannelType type : joint.channels) {
        const size_t k =
            std::find(bone.file_dofs.begin(), bone.file_dofs.end(), type) - bone.file_dofs.begin();
        joint.limits.push_back({bone.limits[k].first, bone.limits[k].second});
      }
    }
    const Eigen::Vector3d bone_vector = bone.direction * bone.length * asf.length_unit_mm;
    if (children[pending.node].empty()) joint.end_site_mm = bone_vector;
    const int index = static_cast<int>(skeleton.joints.size());
    skeleton.joints.push_back(std::move(joint));
    for (auto it = children[pending.node].rbegin(); it != children[pending.node].rend(); ++it)
      stack.push_back({*it, index, bone_vector});
  }
  for (size_t b = 0; b < asf.bones.size(); ++b)
    if (!has_parent[b])
      ThrowParseError(
          path, asf.bones[b].line,
          "expected bone " + Quote(asf.bones[b].name) + " in :hierarchy, got no parent for it");
  skeleton.Validate(path);
  return skeleton;
}

// ------------------------------------------------------------------ AMC

// For each joint, the channel index that AMC column k of its line fills.
std::vector<int> AmcColumnToChannel(const Joint& joint) {
  std::vector<int> slots, mapping(joint.channels.size());
  for (size_t i = 0; i < joint.channels.size(); ++i) {
    mapping[i] = static_cast<int>(i);
    if (IsRotation(joint.channels[i])) slots.push_back(static_cast<int>(i));
  }
  for (size_t i = 0; i < slots.size(); ++i) mapping[slots[i]] = slots[slots.size() - 1 - i];
  return mapping;
}

class AmcParser {
 public:
  AmcParser(const std::string& path, const Skeleton& skeleton)
      : path_(path), skeleton_(skeleton), num_channels_(skeleton.NumChannels()) {
    for (size_t j = 0; j < skeleton.joints.size(); ++j) {
      joint_index_[skeleton.joints[j].name] = static_cast<int>(j);
      column_to_channel_.push_back(AmcColumnToChannel(skeleton.joints[j]));
      channel_offset_.push_back(skeleton.ChannelOffset(static_cast<int>(j)));
      if (!skeleton.joints[j].channels.empty()) ++joints_with_channels_;
    }
  }

  Eigen::MatrixXd Parse() {
    const std::string contents = ReadFileToString(path_);
    for (const TextLine& line : SplitLines(contents)) {
      line_ = line.number;
      const Tokens tokens = SplitTokens(line.text);
      if (tokens.empty() || tokens[0][0] == '#') continue;
      if (tokens[0][0] == ':') {
        if (EqualsIgnoreCase(tokens[0], ":RADIANS")) angle_to_deg_ = kDegPerRad;
        if (EqualsIgnoreCase(tokens[0], ":DEGREES")) angle_to_deg_ = 1.0;
        continue;
      }
      if (tokens.size() == 1 && IsInteger(tokens[0])) {
        StartFrame(tokens[0]);
      } else {
        ParseJointLine(tokens);
      }
    }
    FinishFrame();
    Eigen::MatrixXd frames(static_cast<Eigen::Index>(rows_.size()), num_channels_);
    for (size_t f = 0; f < rows_.size(); ++f)
      frames.row(static_cast<Eigen::Index>(f)) =
          Eigen::Map<const Eigen::RowVectorXd>(rows_[f].data(), num_channels_);
    return frames;
  }

 private:
  static bool IsInteger(std::string_view token) {
    for (char c : token)
      if (c < '0' || c > '9') return false;
    return !token.empty();
  }

  void StartFrame(std::string_view token) {
    FinishFrame();
    const long long number = ParseInteger(token, 0, 1000000000, path_, line_, "a frame number");
    if (!rows_.empty() && number != frame_number_ + 1)
      ThrowParseError(
          path_, line_,
          "expected frame number " + std::to_string(frame_number_ + 1) + ", got " + Quote(token));
    frame_number_ = number;
    frame_line_ = line_;
    rows_.emplace_back(num_channels_, 0.0);
    seen_.assign(skeleton_.joints.size(), false);
    joints_seen_ = 0;
  }

  void FinishFrame() {
    if (rows_.empty() || joints_seen_ == joints_with_channels_) return;
    for (size_t j = 0; j < skeleton_.joints.size(); ++j)
      if (!seen_[j] && !skeleton_.joints[j].channels.empty())
        ThrowParseError(path_, frame_line_,
                        "expected values for bone '" + skeleton_.joints[j].name + "' in frame " +
                            std::to_string(frame_number_) + ", got none");
  }

  void ParseJointLine(const Tokens& tokens) {
    if (rows_.empty())
      ThrowParseError(path_, line_, "expected a frame number, got " + Quote(tokens[0]));
    const auto it = joint_index_.find(std::string(tokens[0]));
    if (it == joint_index_.end())
      ThrowParseError(
          path_, line_,
          "expected a bone of skeleton '" + skeleton_.name + "', got " + Quote(tokens[0]));
    const int j = it->second;
    const Joint& joint = skeleton_.joints[j];
    if (tokens.size() - 1 != joint.channels.size())
      ThrowParseError(path_, line_,
                      "expected " + std::to_string(joint.channels.size()) + " values for bone '" +
                          joint.name + "', got " + std::to_string(tokens.size() - 1));
    if (seen_[j])
      ThrowParseError(path_, line_,
                      "expected bone '" + joint.name + "' once in frame " +
                          std::to_string(frame_number_) + ", got it twice");
    seen_[j] = true;
    ++joints_seen_;
    std::vector<double>& row = rows_.back();
    for (size_t k = 0; k < joint.channels.size(); ++k) {
      const int channel = column_to_channel_[j][k];
      const double value = ParseFiniteNumber(tokens[k + 1], path_, line_, "a number");
      const double scale =
          IsRotation(joint.channels[channel]) ? angle_to_deg_ : skeleton_.file_unit_mm;
      const bool rotation = IsRotation(joint.channels[channel]);
      row[channel_offset_[j] + channel] = value * scale;
      if (!(std::abs(value * scale) <= (rotation ? kMaxMotionAngleDeg : kMaxMotionTranslationMm)))
        ThrowParseError(
            path_, line_,
            rotation
                ? "expected an angle within 100000 degrees, got " + Quote(tokens[k + 1])
                : "expected a translation within 10 km (10000000 mm), got " + Quote(tokens[k + 1]));
    }
  }

  const std::string& path_;
  const Skeleton& skeleton_;
  const int num_channels_;
  std::unordered_map<std::string, int> joint_index_;
  std::vector<std::vector<int>> column_to_channel_;
  std::vector<int> channel_offset_;
  int joints_with_channels_ = 0;
  double angle_to_deg_ = 1.0;
  std::vector<std::vector<double>> rows_;
  std::vector<bool> seen_;
  int joints_seen_ = 0;
  long long frame_number_ = 0;
  int frame_line_ = 0;
  int line_ = 1;
};

bool HasExtension(const fs::path& path, const std::string& extension) {
  return EqualsIgnoreCase(path.extension().string(), extension);
}

}  // namespace

Skeleton ReadAsf(const std::string& path) {
  const AsfFile asf = AsfParser(path).Parse();
  return BuildSkeleton(asf, path);
}

Motion ReadAmc(const std::string& amc_path, const Skeleton& skeleton, double fps) {
  if (!(fps > 0) || !std::isfinite(fps))
    ThrowFileError(amc_path, "frame rate must be positive, got " + std::to_string(fps));
  Motion motion;
  motion.skeleton = skeleton;
  motion.fps = fps;
  motion.frames = AmcParser(amc_path, skeleton).Parse();
  return motion;
}

std::string FindAsfForAmc(const std::string& amc_path) {
  const fs::path amc(amc_path);
  const fs::path folder = amc.has_parent_path() ? amc.parent_path() : fs::path(".");
  std::vector<fs::path> candidates;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec))
    if (HasExtension(it->path(), ".asf") && it->is_regular_file(ec))
      candidates.push_back(it->path());
  if (ec) ThrowFileError(amc_path, "cannot list its folder to find the ASF: " + ec.message());
  if (candidates.size() == 1) return candidates[0].string();
  const std::string stem = amc.stem().string();
  const std::string subject = stem.substr(0, stem.find('_'));
  for (const fs::path& candidate : candidates)
    if (candidate.stem().string() == subject) return candidate.string();
  if (candidates.empty())
    ThrowFileError(amc_path, "no .asf skeleton file beside it; pass the ASF path explicitly");
  ThrowFileError(amc_path, std::to_string(candidates.size()) +
                               " .asf files beside it and none named '" + subject +
                               ".asf'; pass the ASF path explicitly");
}

Motion ReadAsfAmc(const std::string& amc_path, const std::string& asf_path) {
  const std::string asf = asf_path.empty() ? FindAsfForAmc(amc_path) : asf_path;
  return ReadAmc(amc_path, ReadAsf(asf));
}

}  // namespace llctrack
