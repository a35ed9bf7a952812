#include "llctrack/synth/clip_manifest.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <utility>

#include "llctrack/util/error.h"
#include "llctrack/util/json_io.h"

namespace llctrack {

namespace {

nlohmann::json Vector3Json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json ChainJson(const ChainReport& chain) {
  nlohmann::json pieces = nlohmann::json::array();
  for (const ChainSegment& piece : chain.segments)
    pieces.push_back({{"clip", piece.name},
                      {"first_frame", piece.first_frame},
                      {"frames", piece.frames},
                      {"first_source_frame", piece.first_source_frame},
                      {"blend_frames", piece.blend_frames},
                      {"turn_deg", piece.turn_deg}});
  return {{"transition_frames", chain.transition_frames},
          {"area_center_mm", Vector3Json(chain.area_center_mm)},
          {"area_forward", Vector3Json(chain.area_forward)},
          {"area_half_size_mm", chain.area_half_size_mm},
          {"pieces", pieces}};
}

// Typed reads of one JSON object of the manifest at `path`; errors name the file and the key
// path from the top ("path: key 'cameras[1].width' must be an integer").
class ObjectReader {
 public:
  ObjectReader(const nlohmann::json& object, const std::string& path, std::string label)
      : object_(object), path_(path), label_(std::move(label)) {
    if (!object_.is_object()) {
      if (label_.empty()) ThrowFileError(path_, "expected a JSON object");
      ThrowFileError(path_, "key '" + label_ + "' must be an object");
    }
  }

  const nlohmann::json& Key(const std::string& key) const {
    const auto it = object_.find(key);
    if (it == object_.end()) ThrowFileError(path_, "key '" + Name(key) + "' missing");
    return *it;
  }
  bool Has(const std::string& key) const { return object_.contains(key); }

  std::string String(const std::string& key) const {
    const nlohmann::json& value = Key(key);
    if (!value.is_string()) Fail(key, "a string");
    return value.get<std::string>();
  }
  double Number(const std::string& key) const { return NumberValue(Key(key), Name(key)); }
  int Int(const std::string& key) const {
    const nlohmann::json& value = Key(key);
    if (!value.is_number_integer() || value.get<std::int64_t>() < std::numeric_limits<int>::min() ||
        value.get<std::int64_t>() > std::numeric_limits<int>::max())
      Fail(key, "an integer");
    return value.get<int>();
  }
  std::uint64_t Unsigned(const std::string& key) const {
    const nlohmann::json& value = Key(key);
    if (!value.is_number_unsigned()) Fail(key, "a non-negative integer");
    return value.get<std::uint64_t>();
  }
  bool Bool(const std::string& key) const {
    const nlohmann::json& value = Key(key);
    if (!value.is_boolean()) Fail(key, "true or false");
    return value.get<bool>();
  }
  std::vector<std::string> Strings(const std::string& key) const {
    std::vector<std::string> strings;
    for (const nlohmann::json& value : Array(key)) {
      if (!value.is_string()) Fail(key, "an array of strings");
      strings.push_back(value.get<std::string>());
    }
    return strings;
  }
  Eigen::Vector3d Vector3(const std::string& key) const {
    const nlohmann::json& value = Array(key);
    if (value.size() != 3) Fail(key, "an array of 3 numbers");
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = NumberValue(value[i], Name(key));
    return v;
  }
  ObjectReader Object(const std::string& key) const {
    return ObjectReader(Key(key), path_, Name(key));
  }
  // The array's elements, each an object.
  std::vector<ObjectReader> Objects(const std::string& key) const {
    std::vector<ObjectReader> objects;
    const nlohmann::json& array = Array(key);
    for (size_t i = 0; i < array.size(); ++i)
      objects.emplace_back(array[i], path_, Name(key) + "[" + std::to_string(i) + "]");
    return objects;
  }

 private:
  std::string Name(const std::string& key) const {
    return label_.empty() ? key : label_ + "." + key;
  }
  [[noreturn]] void Fail(const std::string& key, const std::string& kind) const {
    ThrowFileError(path_, "key '" + Name(key) + "' must be " + kind);
  }
  const nlohmann::json& Array(const std::string& key) const {
    const nlohmann::json& value = Key(key);
    if (!value.is_array()) Fail(key, "an array");
    return value;
  }
  double NumberValue(const nlohmann::json& value, const std::string& name) const {
    if (!value.is_number()) ThrowFileError(path_, "key '" + name + "' must be a number");
    const double number = value.get<double>();
    if (!std::isfinite(number)) ThrowFileError(path_, "key '" + name + "' is not finite");
    return number;
  }

  const nlohmann::json& object_;
  const std::string& path_;
  std::string label_;
};

ChainReport ReadChain(const ObjectReader& chain) {
  ChainReport report;
  report.transition_frames = chain.Int("transition_frames");
  report.area_center_mm = chain.Vector3("area_center_mm");
  report.area_forward = chain.Vector3("area_forward");
  report.area_half_size_mm = chain.Number("area_half_size_mm");
  for (const ObjectReader& piece : chain.Objects("pieces")) {
    ChainSegment segment;
    segment.clip = -1;
    segment.name = piece.String("clip");
    segment.first_frame = piece.Int("first_frame");
    segment.frames = piece.Int("frames");
    segment.first_source_frame = piece.Int("first_source_frame");
    segment.blend_frames = piece.Int("blend_frames");
    segment.turn_deg = piece.Number("turn_deg");
    report.segments.push_back(segment);
  }
  return report;
}

ClipSource ReadSource(const ObjectReader& source) {
  ClipSource result;
  result.mocap = source.String("mocap");
  result.asf = source.String("asf");
  result.fps = source.Number("fps");
  result.frames = source.Int("frames");
  result.skeleton = source.String("skeleton");
  if (source.Has("clips")) {
    result.clips = source.Strings("clips");
    result.chain = ReadChain(source.Object("chain"));
  }
  return result;
}

ClipCamera ReadCamera(const ObjectReader& camera) {
  ClipCamera result;
  result.name = camera.String("name");
  result.folder = camera.String("folder");
  result.video = camera.String("video");
  result.video_codec = camera.String("video_codec");
  result.camera = camera.String("camera");
  result.background = camera.String("background");
  result.width = camera.Int("width");
  result.height = camera.Int("height");
  return result;
}

ClipFiles ReadFiles(const ObjectReader& files) {
  ClipFiles result;
  result.truth_markers = files.String("truth_markers");
  result.truth_pose = files.String("truth_pose");
  result.poses_bvh = files.String("poses_bvh");
  result.subject = files.String("subject");
  result.init = files.String("init");
  return result;
}

ClipRender ReadRender(const ObjectReader& render) {
  ClipRender result;
  result.motion_blur = render.Bool("motion_blur");
  result.blur_samples = render.Int("blur_samples");
  result.shutter_fraction = render.Number("shutter_fraction");
  result.shadow = render.Bool("shadow");
  result.supersample = render.Int("supersample");
  result.shape_jitter = render.Number("shape_jitter");
  result.noise_sigma = render.Number("noise_sigma");
  result.flicker_sigma = render.Number("flicker_sigma");
  result.max_flicker = render.Number("max_flicker");
  return result;
}

ClipScene ReadScene(const ObjectReader& scene) {
  ClipScene result;
  result.ground_y_mm = scene.Number("ground_y_mm");
  result.walk_direction = scene.Vector3("walk_direction");
  result.light_direction = scene.Vector3("light_direction");
  return result;
}

}  // namespace

const ClipCamera& ClipManifest::FindCamera(const std::string& name,
                                           const std::string& manifest_path) const {
  std::string names;
  for (const ClipCamera& camera : cameras) {
    if (camera.name == name) return camera;
    names += (names.empty() ? "" : ", ") + camera.name;
  }
  throw Error(manifest_path + ": no camera '" + name + "' (the clip has: " + names + ")");
}

nlohmann::json ClipManifest::ToJson() const {
  nlohmann::json camera_list = nlohmann::json::array();
  for (const ClipCamera& camera : cameras) {
    camera_list.push_back({{"name", camera.name},
                           {"folder", camera.folder},
                           {"video", camera.video},
                           {"video_codec", camera.video_codec},
                           {"camera", camera.camera},
                           {"background", camera.background},
                           {"width", camera.width},
                           {"height", camera.height}});
  }
  nlohmann::json source_json = {{"mocap", source.mocap},
                                {"asf", source.asf},
                                {"fps", source.fps},
                                {"frames", source.frames},
                                {"skeleton", source.skeleton}};
  if (!source.clips.empty()) {
    source_json["clips"] = source.clips;
    source_json["chain"] = ChainJson(source.chain);
  }
  return {
      {"format", kClipManifestFormat},
      {"version", kClipManifestVersion},
      {"llctrack_version", llctrack_version},
      {"source", source_json},
      {"fps", fps},
      {"num_frames", num_frames},
      {"seed", seed},
      {"cameras", camera_list},
      {"markers", markers},
      {"files",
       {{"truth_markers", files.truth_markers},
        {"truth_pose", files.truth_pose},
        {"poses_bvh", files.poses_bvh},
        {"subject", files.subject},
        {"init", files.init}}},
      {"render",
       {{"motion_blur", render.motion_blur},
        {"blur_samples", render.blur_samples},
        {"shutter_fraction", render.shutter_fraction},
        {"shadow", render.shadow},
        {"supersample", render.supersample},
        {"shape_jitter", render.shape_jitter},
        {"noise_sigma", render.noise_sigma},
        {"flicker_sigma", render.flicker_sigma},
        {"max_flicker", render.max_flicker}}},
      {"scene",
       {{"ground_y_mm", scene.ground_y_mm},
        {"walk_direction", Vector3Json(scene.walk_direction)},
        {"light_direction", Vector3Json(scene.light_direction)}}},
  };
}

ClipManifest ClipManifest::FromJson(const nlohmann::json& json, const std::string& source) {
  const ObjectReader top(json, source, "");
  if (top.String("format") != kClipManifestFormat)
    ThrowFileError(source, "format '" + top.String("format") + "' is not '" +
                               std::string(kClipManifestFormat) + "'");
  const int version = top.Int("version");
  if (version != kClipManifestVersion)
    ThrowFileError(source, "version " + std::to_string(version) + " is not supported (expected " +
                               std::to_string(kClipManifestVersion) + ")");
  ClipManifest manifest;
  manifest.llctrack_version = top.String("llctrack_version");
  manifest.source = ReadSource(top.Object("source"));
  manifest.fps = top.Number("fps");
  manifest.num_frames = top.Int("num_frames");
  manifest.seed = top.Unsigned("seed");
  for (const ObjectReader& camera : top.Objects("cameras"))
    manifest.cameras.push_back(ReadCamera(camera));
  manifest.markers = top.Strings("markers");
  manifest.files = ReadFiles(top.Object("files"));
  manifest.render = ReadRender(top.Object("render"));
  manifest.scene = ReadScene(top.Object("scene"));
  return manifest;
}

ClipManifest ReadClipManifest(const std::string& path) {
  return ClipManifest::FromJson(ReadJsonFile(path), path);
}

void WriteClipManifest(const std::string& path, const ClipManifest& manifest) {
  WriteJsonFile(path, manifest.ToJson());
}

std::string ClipFilePath(const std::string& clip_dir, const std::string& relative,
                         const std::string& manifest_path) {
  const std::filesystem::path path = std::filesystem::path(clip_dir) / relative;
  if (!std::filesystem::exists(path))
    ThrowFileError(path.string(), "missing (named by " + manifest_path + ")");
  return path.string();
}

}  // namespace llctrack
