#include "llctrack/learn/model_file.h"

#include <Eigen/Cholesky>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "llctrack/util/atomic_file.h"
#include "llctrack/util/error.h"
#include "llctrack/util/json_io.h"

#ifndef LLCTRACK_VERSION
#define LLCTRACK_VERSION "unknown"
#endif

namespace llctrack {
namespace {

using nlohmann::json;

constexpr int kPoseSectionVersion = 1;
constexpr int kLatentSectionVersion = 1;
constexpr int kTrainingSectionVersion = 1;

// ---- checksum ---------------------------------------------------------------

std::string Checksum(const json& sections) {
  std::uint64_t hash = 14695981039346656037ull;  // FNV-1a 64-bit offset basis
  for (const unsigned char c : sections.dump()) {
    hash ^= c;
    hash *= 1099511628211ull;  // FNV prime
  }
  char text[32];
  std::snprintf(text, sizeof(text), "fnv1a64:%016" PRIx64, hash);
  return text;
}

bool AllFinite(const json& value) {
  if (value.is_number_float()) return std::isfinite(value.get<double>());
  if (value.is_structured()) {
    for (const auto& item : value) {
      if (!AllFinite(item)) return false;
    }
  }
  return true;
}

// ---- layout of the written text ----------------------------------------------
// Objects one key per line, number arrays on one line, matrices one row per
// line: readable, and the checksum does not depend on it.

bool IsNumberArray(const json& value) {
  if (!value.is_array() || value.empty()) return false;
  for (const auto& item : value) {
    if (!item.is_number()) return false;
  }
  return true;
}

void Pretty(const json& value, int indent, std::string* out) {
  const std::string pad(indent + 2, ' ');
  if (value.is_object() && !value.empty()) {
    *out += "{\n";
    size_t i = 0;
    for (auto it = value.begin(); it != value.end(); ++it, ++i) {
      *out += pad + json(it.key()).dump() + ": ";
      Pretty(it.value(), indent + 2, out);
      *out += i + 1 < value.size() ? ",\n" : "\n";
    }
    *out += std::string(indent, ' ') + "}";
  } else if (value.is_array() && !value.empty() && !IsNumberArray(value)) {
    *out += "[\n";
    for (size_t i = 0; i < value.size(); ++i) {
      *out += pad;
      Pretty(value[i], indent + 2, out);
      *out += i + 1 < value.size() ? ",\n" : "\n";
    }
    *out += std::string(indent, ' ') + "]";
  } else {
    *out += value.dump();
  }
}

// ---- typed reading with located errors ----------------------------------------

[[noreturn]] void Fail(const std::string& where, const std::string& problem) {
  throw Error(where + ": " + problem);
}

const json& Field(const json& object, const std::string& key, const std::string& where) {
  if (!object.is_object()) Fail(where, "expected a JSON object");
  const auto it = object.find(key);
  if (it == object.end()) Fail(where, "'" + key + "' missing");
  return *it;
}

double Number(const json& object, const std::string& key, const std::string& where) {
  const json& value = Field(object, key, where);
  if (!value.is_number()) Fail(where, "'" + key + "' must be a number");
  return value.get<double>();
}

double PositiveNumber(const json& object, const std::string& key, const std::string& where) {
  const double value = Number(object, key, where);
  if (!(value > 0) || !std::isfinite(value)) Fail(where, "'" + key + "' must be positive");
  return value;
}

std::int64_t Integer(const json& object, const std::string& key, const std::string& where) {
  const json& value = Field(object, key, where);
  if (!value.is_number_integer()) Fail(where, "'" + key + "' must be an integer");
  return value.get<std::int64_t>();
}

int PositiveInt(const json& object, const std::string& key, const std::string& where) {
  const std::int64_t value = Integer(object, key, where);
  if (value < 1 || value > 1000000) Fail(where, "'" + key + "' must be a positive integer");
  return static_cast<int>(value);
}

bool Boolean(const json& object, const std::string& key, const std::string& where) {
  const json& value = Field(object, key, where);
  if (!value.is_boolean()) Fail(where, "'" + key + "' must be true or false");
  return value.get<bool>();
}

std::string String(const json& object, const std::string& key, const std::string& where) {
  const json& value = Field(object, key, where);
  if (!value.is_string()) Fail(where, "'" + key + "' must be a string");
  return value.get<std::string>();
}

const json& Array(const json& object, const std::string& key, const std::string& where,
                  size_t size) {
  const json& value = Field(object, key, where);
  if (!value.is_array() || value.size() != size) {
    Fail(where, "'" + key + "' must be an array of " + std::to_string(size) + " entries");
  }
  return value;
}

Eigen::VectorXd Vector(const json& object, const std::string& key, const std::string& where,
                       Eigen::Index size) {
  const json& value = Field(object, key, where);
  if (!value.is_array() || static_cast<Eigen::Index>(value.size()) != size) {
    Fail(where, "'" + key + "' must be an array of " + std::to_string(size) + " numbers");
  }
  Eigen::VectorXd vector(size);
  for (Eigen::Index i = 0; i < size; ++i) {
    if (!value[i].is_number() || !std::isfinite(value[i].get<double>())) {
      Fail(where, "'" + key + "'[" + std::to_string(i) + "] must be a finite number");
    }
    vector[i] = value[i].get<double>();
  }
  return vector;
}

Eigen::MatrixXd Matrix(const json& object, const std::string& key, const std::string& where,
                       Eigen::Index rows, Eigen::Index cols) {
  const json& value = Field(object, key, where);
  const std::string shape = std::to_string(rows) + " x " + std::to_string(cols);
  if (!value.is_array() || static_cast<Eigen::Index>(value.size()) != rows) {
    Fail(where, "'" + key + "' must be a " + shape + " matrix (an array of rows)");
  }
  Eigen::MatrixXd matrix(rows, cols);
  for (Eigen::Index r = 0; r < rows; ++r) {
    const json& row = value[r];
    if (!row.is_array() || static_cast<Eigen::Index>(row.size()) != cols) {
      Fail(where, "'" + key + "' must be a " + shape + " matrix (row " + std::to_string(r) + ")");
    }
    for (Eigen::Index c = 0; c < cols; ++c) {
      if (!row[c].is_number() || !std::isfinite(row[c].get<double>())) {
        Fail(where, "'" + key + "'[" + std::to_string(r) + "][" + std::to_string(c) +
                        "] must be a finite number");
      }
      matrix(r, c) = row[c].get<double>();
    }
  }
  return matrix;
}

Eigen::MatrixXd Covariance(const json& object, const std::string& key, const std::string& where,
                           Eigen::Index size) {
  const Eigen::MatrixXd matrix = Matrix(object, key, where, size, size);
  if ((matrix - matrix.transpose()).cwiseAbs().maxCoeff() > 1e-9 * matrix.cwiseAbs().maxCoeff() ||
      Eigen::LLT<Eigen::MatrixXd>(matrix).info() != Eigen::Success) {
    Fail(where, "'" + key + "' must be symmetric positive definite");
  }
  return matrix;
}

json ToJson(const Eigen::VectorXd& vector) {
  json array = json::array();
  for (Eigen::Index i = 0; i < vector.size(); ++i) array.push_back(vector[i]);
  return array;
}

json ToJson(const Eigen::MatrixXd& matrix) {
  json rows = json::array();
  for (Eigen::Index r = 0; r < matrix.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < matrix.cols(); ++c) row.push_back(matrix(r, c));
    rows.push_back(std::move(row));
  }
  return rows;
}

std::string Indexed(const std::string& where, const std::string& key, size_t i) {
  return where + ": " + key + "[" + std::to_string(i) + "]";
}

}  // namespace

// ---- ModelFile -----------------------------------------------------------------

void ModelFile::Set(ModelSection section) {
  for (ModelSection& existing : sections_) {
    if (existing.name == section.name) {
      existing = std::move(section);
      return;
    }
  }
  sections_.push_back(std::move(section));
}

const ModelSection* ModelFile::Find(const std::string& name) const {
  for (const ModelSection& section : sections_) {
    if (section.name == name) return &section;
  }
  return nullptr;
}

const ModelSection& ModelFile::Require(const std::string& name, int max_version,
                                       const std::string& source) const {
  const ModelSection* section = Find(name);
  if (section == nullptr) Fail(source, "no '" + name + "' section");
  if (section->version < 1 || section->version > max_version) {
    Fail(source, "section '" + name + "' has version " + std::to_string(section->version) +
                     "; this build reads versions 1 to " + std::to_string(max_version));
  }
  return *section;
}

void WriteModelFile(const std::string& path, const ModelFile& file) {
  json sections = json::array();
  for (const ModelSection& section : file.sections()) {
    sections.push_back(
        {{"name", section.name}, {"version", section.version}, {"content", section.content}});
  }
  LLCTRACK_CHECK(AllFinite(sections)) << "refusing to write a non-finite number to " << path;
  // Header keys first (a reader sees the format at the top), then the sections.
  std::string text = "{\n  \"format\": " + json(kModelFormat).dump() + ",\n";
  text += "  \"version\": " + std::to_string(kModelFormatVersion) + ",\n";
  text += "  \"checksum\": " + json(Checksum(sections)).dump() + ",\n";
  text += "  \"sections\": ";
  Pretty(sections, 2, &text);
  text += "\n}\n";
  WriteFileAtomically(path, text);
}

ModelFile ReadModelFile(const std::string& path) {
  const json document = ReadJsonFile(path);  // "path:line:column: malformed JSON" if truncated
  if (!document.is_object()) Fail(path, "not an llctrack model file (expected a JSON object)");
  if (!HasString(document, "format", kModelFormat)) {
    Fail(path,
         std::string("not an llctrack model file ('format' is not \"") + kModelFormat + "\")");
  }
  const std::int64_t version = Integer(document, "version", path);
  if (version != kModelFormatVersion) {
    Fail(path, "model format version " + std::to_string(version) +
                   " is not supported (this build reads version " +
                   std::to_string(kModelFormatVersion) + ")");
  }
  const json& sections = Field(document, "sections", path);
  if (!sections.is_array()) Fail(path, "'sections' must be an array");
  const std::string stored = String(document, "checksum", path);
  const std::string computed = Checksum(sections);
  if (stored != computed) {
    Fail(path, "checksum mismatch (stored " + stored + ", contents give " + computed +
                   "): the file is corrupted or was edited");
  }
  ModelFile file;
  std::set<std::string> names;
  for (size_t i = 0; i < sections.size(); ++i) {
    const std::string where = Indexed(path, "sections", i);
    ModelSection section;
    section.name = String(sections[i], "name", where);
    section.version = static_cast<int>(Integer(sections[i], "version", where));
    section.content = Field(sections[i], "content", where);
    if (!names.insert(section.name).second) Fail(where, "duplicate section '" + section.name + "'");
    file.Set(std::move(section));
  }
  return file;
}

// ---- latent model ----------------------------------------------------------------

json LatentModelToJson(const LatentModel& model) {
  json fas = json::array(), maps = json::array(), clusters = json::array();
  for (int s = 0; s < model.num_components(); ++s) {
    const FactorAnalyzer& fa = model.mfa().component(s);
    fas.push_back({{"weight", fa.weight},
                   {"mean", ToJson(fa.mean)},
                   {"loading", ToJson(fa.loading)},
                   {"noise_variance", ToJson(fa.noise_variance)}});
    const LocalToLatent& map = model.maps()[s];
    maps.push_back({{"latent_from_local", ToJson(map.latent_from_local)},
                    {"offset", ToJson(map.offset)},
                    {"residual_covariance", ToJson(map.residual_covariance)}});
    const LatentCluster& cluster = model.clusters()[s];
    clusters.push_back({{"weight", cluster.weight},
                        {"mean", ToJson(cluster.mean)},
                        {"covariance", ToJson(cluster.covariance)}});
  }
  return {{"dim", model.dim()},
          {"local_dim", model.local_dim()},
          {"latent_dim", model.latent_dim()},
          {"components", model.num_components()},
          {"pose_scaling",
           {{"center", ToJson(model.scaling().center)}, {"scale", ToJson(model.scaling().scale)}}},
          {"factor_analyzers", fas},
          {"latent_maps", maps},
          {"clusters", clusters}};
}

LatentModel LatentModelFromJson(const json& content, const std::string& source) {
  const std::string where = source + ": section 'latent'";
  const int dim = PositiveInt(content, "dim", where);
  const int local_dim = PositiveInt(content, "local_dim", where);
  const int latent_dim = PositiveInt(content, "latent_dim", where);
  const int count = PositiveInt(content, "components", where);
  if (local_dim >= dim) Fail(where, "'local_dim' must be below 'dim'");

  const json& scaling_json = Field(content, "pose_scaling", where);
  PoseScaling scaling;
  scaling.center = Vector(scaling_json, "center", where + ": pose_scaling", dim);
  scaling.scale = Vector(scaling_json, "scale", where + ": pose_scaling", dim);
  if (scaling.scale.minCoeff() <= 0) Fail(where, "pose_scaling: 'scale' must be positive");

  const json& fas = Array(content, "factor_analyzers", where, count);
  const json& maps_json = Array(content, "latent_maps", where, count);
  const json& clusters_json = Array(content, "clusters", where, count);
  std::vector<FactorAnalyzer> components(count);
  std::vector<LocalToLatent> maps(count);
  std::vector<LatentCluster> clusters(count);
  for (int s = 0; s < count; ++s) {
    const std::string fa_where = Indexed(where, "factor_analyzers", s);
    FactorAnalyzer& fa = components[s];
    fa.weight = PositiveNumber(fas[s], "weight", fa_where);
    fa.mean = Vector(fas[s], "mean", fa_where, dim);
    fa.loading = Matrix(fas[s], "loading", fa_where, dim, local_dim);
    fa.noise_variance = Vector(fas[s], "noise_variance", fa_where, dim);
    if (fa.noise_variance.minCoeff() <= 0) Fail(fa_where, "'noise_variance' must be positive");

    const std::string map_where = Indexed(where, "latent_maps", s);
    LocalToLatent& map = maps[s];
    map.latent_from_local =
        Matrix(maps_json[s], "latent_from_local", map_where, latent_dim, local_dim);
    map.offset = Vector(maps_json[s], "offset", map_where, latent_dim);
    map.residual_covariance =
        Covariance(maps_json[s], "residual_covariance", map_where, latent_dim);

    const std::string cluster_where = Indexed(where, "clusters", s);
    LatentCluster& cluster = clusters[s];
    cluster.weight = PositiveNumber(clusters_json[s], "weight", cluster_where);
    cluster.mean = Vector(clusters_json[s], "mean", cluster_where, latent_dim);
    cluster.covariance = Covariance(clusters_json[s], "covariance", cluster_where, latent_dim);
  }
  return LatentModel(std::move(scaling), Mfa(std::move(components)), std::move(maps),
                     std::move(clusters));
}

// ---- options and training metadata -------------------------------------------------

json LearnOptionsToJson(const LearnOptions& options) {
  const MfaOptions& mfa = options.mfa;
  return {{"standardize", options.standardize},
          {"mfa",
           {{"components", mfa.components},
            {"local_dim", mfa.local_dim},
            {"max_iterations", mfa.max_iterations},
            {"tolerance", mfa.tolerance},
            {"variance_floor", mfa.variance_floor},
            {"min_component_rows", mfa.min_component_rows},
            {"kmeans_iterations", mfa.kmeans_iterations},
            {"seed", mfa.seed}}},
          {"lle",
           {{"neighbors", options.lle.neighbors}, {"regularization", options.lle.regularization}}},
          {"llc", {{"latent_dim", options.llc.latent_dim}}}};
}

LearnOptions LearnOptionsFromJson(const json& json_options, const std::string& where) {
  LearnOptions options;
  options.standardize = Boolean(json_options, "standardize", where);
  const json& mfa = Field(json_options, "mfa", where);
  const std::string mfa_where = where + ": mfa";
  options.mfa.components = PositiveInt(mfa, "components", mfa_where);
  options.mfa.local_dim = PositiveInt(mfa, "local_dim", mfa_where);
  options.mfa.max_iterations = static_cast<int>(Integer(mfa, "max_iterations", mfa_where));
  options.mfa.tolerance = Number(mfa, "tolerance", mfa_where);
  options.mfa.variance_floor = Number(mfa, "variance_floor", mfa_where);
  options.mfa.min_component_rows = Number(mfa, "min_component_rows", mfa_where);
  options.mfa.kmeans_iterations = PositiveInt(mfa, "kmeans_iterations", mfa_where);
  const json& seed = Field(mfa, "seed", mfa_where);
  if (!seed.is_number_unsigned()) Fail(mfa_where, "'seed' must be a non-negative integer");
  options.mfa.seed = seed.get<std::uint64_t>();
  const json& lle = Field(json_options, "lle", where);
  options.lle.neighbors = PositiveInt(lle, "neighbors", where + ": lle");
  options.lle.regularization = Number(lle, "regularization", where + ": lle");
  options.llc.latent_dim =
      PositiveInt(Field(json_options, "llc", where), "latent_dim", where + ": llc");
  std::string problem;
  if (!options.Check(&problem)) Fail(where, problem);
  return options;
}

json TrainingInfoToJson(const TrainingInfo& info) {
  return {{"clips", info.clips},
          {"frames", info.frames},
          {"fps", info.fps},
          {"options", LearnOptionsToJson(info.options)},
          {"loglik_per_frame", info.loglik_per_frame},
          {"em_iterations", info.em_iterations},
          {"em_converged", info.em_converged},
          {"software", info.software}};
}

TrainingInfo TrainingInfoFromJson(const json& content, const std::string& source) {
  const std::string where = source + ": section 'training'";
  TrainingInfo info;
  const json& clips = Field(content, "clips", where);
  if (!clips.is_array()) Fail(where, "'clips' must be an array of file names");
  for (const json& clip : clips) {
    if (!clip.is_string()) Fail(where, "'clips' must be an array of file names");
    info.clips.push_back(clip.get<std::string>());
  }
  info.frames = PositiveInt(content, "frames", where);
  info.fps = PositiveNumber(content, "fps", where);
  info.options = LearnOptionsFromJson(Field(content, "options", where), where + ": options");
  info.loglik_per_frame = Number(content, "loglik_per_frame", where);
  info.em_iterations = static_cast<int>(Integer(content, "em_iterations", where));
  info.em_converged = Boolean(content, "em_converged", where);
  info.software = String(content, "software", where);
  return info;
}

// ---- the whole model ---------------------------------------------------------------

ModelFile ToModelFile(const LearnedModel& model) {
  LLCTRACK_CHECK(model.pose.Dims() == model.latent.dim())
      << "pose parameterisation has " << model.pose.Dims() << " components, latent model "
      << model.latent.dim();
  ModelFile file;
  file.Set({"pose", kPoseSectionVersion, model.pose.ToJson()});
  file.Set({"latent", kLatentSectionVersion, LatentModelToJson(model.latent)});
  TrainingInfo training = model.training;
  if (training.software.empty()) training.software = std::string("llctrack ") + LLCTRACK_VERSION;
  file.Set({"training", kTrainingSectionVersion, TrainingInfoToJson(training)});
  return file;
}

LearnedModel FromModelFile(const ModelFile& file, const std::string& source) {
  LearnedModel model;
  model.pose = PoseParameterization::FromJson(
      file.Require("pose", kPoseSectionVersion, source).content, source + ": section 'pose'");
  model.latent =
      LatentModelFromJson(file.Require("latent", kLatentSectionVersion, source).content, source);
  model.training = TrainingInfoFromJson(
      file.Require("training", kTrainingSectionVersion, source).content, source);
  if (model.pose.Dims() != model.latent.dim()) {
    Fail(source, "section 'pose' has " + std::to_string(model.pose.Dims()) +
                     " components but section 'latent' models " +
                     std::to_string(model.latent.dim()));
  }
  return model;
}

void SaveModel(const std::string& path, const LearnedModel& model) {
  WriteModelFile(path, ToModelFile(model));
}

LearnedModel LoadModel(const std::string& path) { return FromModelFile(ReadModelFile(path), path); }

}  // namespace llctrack
