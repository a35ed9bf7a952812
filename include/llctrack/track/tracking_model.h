// Everything learned offline that the trackers use, and where it is read
// from: the model file of `llctrack learn` (learn/model_file.h) with its
// "pose" and "latent" sections, a "priors" section (MotionPriors,
// track/motion_priors.h) and, for gplvm-pf, a "gplvm" section
// (learn/gplvm.h) or a separate .gplvm.json file.
//
// Priors. `llctrack learn` is expected to store them as the "priors"
// section (SetMotionPriorsSection, fitted on its training clips). For model
// files without one, LoadTrackingModel falls back to, in order: an explicit
// priors file, the sidecar "<model>.priors.json", and finally a fit on the
// clips the "training" section lists (paths as given at learn time, tried as
// is and relative to the model's folder) — in which case `note` says so.
#pragma once

#include <string>

#include "llctrack/body/pose_vector.h"
#include "llctrack/learn/gplvm.h"
#include "llctrack/learn/latent_model.h"
#include "llctrack/learn/model_file.h"
#include "llctrack/track/motion_priors.h"

namespace llctrack {

inline constexpr const char* kMotionPriorsSectionName = "priors";
inline constexpr int kMotionPriorsSectionVersion = 1;

struct TrackingModel {
  PoseParameterization pose;  // y's layout; must match the subject's skeleton
  LatentModel latent;         // the LLC model: MHT and --init auto
  MotionPriors priors;        // global dynamics, joint-angle diffusion
  Gplvm gplvm;                // GPLVM-PF only; empty (LatentDims() == 0) otherwise
};

// Adds (or replaces) the "priors" section.
void SetMotionPriorsSection(const MotionPriors& priors, ModelFile* file);

struct TrackingModelSources {
  std::string priors_path;  // optional: a priors JSON overriding the model's
  std::string gplvm_path;   // optional: a .gplvm.json overriding the model's "gplvm" section
  bool need_gplvm = false;  // throw when no GPLVM is found
  double tracking_fps = 30.0;  // frame rate priors are fitted at when refitting
};

// Reads the model and the parts listed above. Throws llctrack::Error naming
// the file for anything missing or malformed (no priors by any route; no
// GPLVM when need_gplvm). *note (optional) receives a one-line remark when a
// fallback was used.
TrackingModel LoadTrackingModel(const std::string& model_path, const TrackingModelSources& sources,
                                std::string* note = nullptr);

}  // namespace llctrack
