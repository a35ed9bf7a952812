// The model file: one versioned, self-describing JSON file holding a list of
// named sections (full description: docs/formats/model.md).
//
//   {
//     "format": "llctrack-model",
//     "version": 1,
//     "checksum": "fnv1a64:<16 hex digits>",
//     "sections": [
//       {"name": "pose", "version": 1, "content": {...}},      // PoseParameterization
//       {"name": "latent", "version": 1, "content": {...}},    // LatentModel
//       {"name": "training", "version": 1, "content": {...}},  // TrainingInfo
//       ...                                                     // e.g. "gplvm", added later
//     ]
//   }
//
// The checksum is FNV-1a (64 bit) of the compact serialisation of "sections"
// (nlohmann::json::dump(), keys sorted), so any change to the contents — a
// flipped digit, a dropped entry — is detected, while re-indenting is not.
// Numbers are written in the shortest form that reads back to the same
// double, so a save/load round trip is exact. Readers ignore sections they
// do not know and keep them when rewriting (ModelFile), so later sections
// need no format change.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "llctrack/body/pose_vector.h"
#include "llctrack/learn/latent_model.h"
#include "llctrack/learn/learner.h"

namespace llctrack {

inline constexpr const char* kModelFormat = "llctrack-model";
inline constexpr int kModelFormatVersion = 1;

struct ModelSection {
  std::string name;
  int version = 1;  // of this section's content layout
  nlohmann::json content;
};

class ModelFile {
 public:
  // Adds the section, replacing one of the same name (keeping its place).
  void Set(ModelSection section);
  // nullptr when absent.
  const ModelSection* Find(const std::string& name) const;
  // Throws llctrack::Error "source: no 'name' section" when absent, and
  // "source: section 'name' has version v; this build reads up to max" when
  // the section is newer than the caller understands.
  const ModelSection& Require(const std::string& name, int max_version,
                              const std::string& source) const;
  const std::vector<ModelSection>& sections() const { return sections_; }

 private:
  std::vector<ModelSection> sections_;
};

// Writes atomically. Internal check: every number finite.
void WriteModelFile(const std::string& path, const ModelFile& file);
// Throws llctrack::Error naming `path` for a missing, truncated or non-JSON
// file, another format, an unsupported version, a checksum mismatch, or
// malformed section entries.
ModelFile ReadModelFile(const std::string& path);

// What the learning ran on and how (the "training" section).
struct TrainingInfo {
  std::vector<std::string> clips;  // mocap files, as given
  int frames = 0;                  // N training poses
  double fps = 0;                  // frame rate the clips were resampled to
  LearnOptions options;            // every learning option (no progress callback)
  double loglik_per_frame = 0;     // LearnSummary::loglik_per_row
  int em_iterations = 0;
  bool em_converged = false;
  // No timings: the same clips, options and seed give the same file, byte for
  // byte (a "seconds" entry of older files is read and ignored).
  std::string software;  // "llctrack <version>"
};

// Everything `llctrack learn` produces.
struct LearnedModel {
  PoseParameterization pose;
  LatentModel latent;
  TrainingInfo training;
};

// Section contents. The *FromJson functions validate shapes, finiteness,
// positivity (weights, variances, scales) and positive definiteness
// (covariances), throwing llctrack::Error "source: section 'latent': ...".
nlohmann::json LatentModelToJson(const LatentModel& model);
LatentModel LatentModelFromJson(const nlohmann::json& json, const std::string& source);
nlohmann::json LearnOptionsToJson(const LearnOptions& options);
LearnOptions LearnOptionsFromJson(const nlohmann::json& json, const std::string& source);
nlohmann::json TrainingInfoToJson(const TrainingInfo& info);
TrainingInfo TrainingInfoFromJson(const nlohmann::json& json, const std::string& source);

// The sections "pose", "latent" and "training".
ModelFile ToModelFile(const LearnedModel& model);
LearnedModel FromModelFile(const ModelFile& file, const std::string& source);

void SaveModel(const std::string& path, const LearnedModel& model);
LearnedModel LoadModel(const std::string& path);

}  // namespace llctrack
