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

#include <functional>
#include <string>
#include <vector>

#include "llctrack/body/pose_vector.h"
#include "llctrack/learn/gplvm.h"
#include "llctrack/learn/latent_model.h"
#include "llctrack/learn/learner.h"
#include "llctrack/learn/model_file.h"
#include "llctrack/learn/round_trip.h"
#include "llctrack/track/motion_priors.h"

namespace llctrack {

inline constexpr const char* kMotionPriorsSectionName = "priors";
inline constexpr int kMotionPriorsSectionVersion = 1;
// The training person of every latent cluster (docs/formats/model.md):
// {"cluster_person": [p_1, ..., p_S], "persons": P}.
inline constexpr const char* kPersonsSectionName = "persons";
inline constexpr int kPersonsSectionVersion = 1;

struct TrackingModel {
  PoseParameterization pose;  // y's layout; must match the subject's skeleton
  LatentModel latent;         // the LLC model: MHT and --init auto
  MotionPriors priors;        // global dynamics, joint-angle diffusion
  Gplvm gplvm;                // GPLVM-PF only; empty (LatentDims() == 0) otherwise
  // The training person of each latent cluster (ClusterPersons,
  // learn/person_offsets.h: persons numbered 0, 1, ... by the training
  // clips' skeletons), one per cluster; empty when the model file has no
  // "persons" section (written before it was recorded).
  std::vector<int> cluster_person;
};

// Adds (or replaces) the "priors" section.
void SetMotionPriorsSection(const MotionPriors& priors, ModelFile* file);

struct TrackingModelSources {
  std::string priors_path;     // optional: a priors JSON overriding the model's
  std::string gplvm_path;      // optional: a .gplvm.json overriding the model's "gplvm" section
  bool need_gplvm = false;     // throw when no GPLVM is found
  double tracking_fps = 30.0;  // frame rate priors are fitted at when refitting
};

// Reads the model and the parts listed above. Throws llctrack::Error naming
// the file for anything missing or malformed (no priors by any route; no
// GPLVM when need_gplvm). *note (optional) receives a one-line remark when a
// fallback was used.
TrackingModel LoadTrackingModel(const std::string& model_path, const TrackingModelSources& sources,
                                std::string* note = nullptr);

// What `llctrack learn` does, as a library call: everything the trackers
// need, learned from training clips, plus how well it reproduces them and
// some held-out clips.
struct LearnTrackingModelOptions {
  LearnOptions learn;  // the LLC model (learn/learner.h); its defaults are the paper's
  // Frame rate the clips are resampled to: the tracked videos' rate (synth's
  // default), so the priors and latent steps are per video frame.
  double fps = 30.0;
  // With clips of several persons, true removes each person's posture offset
  // before learning (learn/person_offsets.h; every learned part, the GPLVM
  // and the latent flow included, sees the offset poses). No effect on the
  // clips of one person. Why: docs/decisions/learn_person_offsets.md.
  bool person_offsets = false;
  // With clips of several persons, true fits the global dynamics to each
  // person's clips alone and averages them (AverageGlobalDynamics: each
  // person counts once); false fits them to every clip pooled. No effect on
  // the clips of one person. Why: docs/decisions/learn_training_persons.md.
  bool person_dynamics = false;
  // Train the GPLVM of the GPLVM particle filter too (section "gplvm").
  bool gplvm = true;
  GplvmOptions gplvm_options;
  // One line per stage and EM iteration, for progress on stderr; may be empty.
  std::function<void(const std::string& line)> log;
};

struct LearnTrackingModelReport {
  int frames = 0;  // N training poses
  int dims = 0;    // D
  LearnSummary summary;
  // y -> g -> y on the training clips and on the validation clips
  // (frames == 0 when none); y -> g by projection on the markers
  // (learn/latent_projection.h, which says why) and by Eq. 6.
  RoundTripError train, validate;
  RoundTripError train_eq6, validate_eq6;
  double gplvm_seconds = 0;
  double gplvm_reconstruction_rms_deg = 0;
  double seconds = 0;  // the LLC learning alone (LearnSummary::seconds)
  // For the latent plot and table: the learned model (also in the returned
  // file's "latent" section), g of every training frame, its cluster and the
  // clip it came from.
  LatentModel latent;
  Eigen::MatrixXd training_latent;
  std::vector<int> training_cluster;
  std::vector<std::string> training_clip;
};

// Reads the training clips (and validation clips, which may be empty),
// learns the latent model, fits the motion priors, optionally the GPLVM, and
// returns the model file with the sections "pose", "latent", "training",
// "priors" and maybe "gplvm". Throws llctrack::Error naming the file for
// unreadable clips, clips on another skeleton layout, or too little data for
// the options. The clips of several persons are pooled: one latent model
// (in which each person takes a region of its own) and one set of global
// dynamics; why a second person can make tracking a third worse:
// docs/decisions/learn_training_persons.md.
ModelFile LearnTrackingModel(const std::vector<std::string>& training_clips,
                             const std::vector<std::string>& validation_clips,
                             const LearnTrackingModelOptions& options,
                             LearnTrackingModelReport* report);

}  // namespace llctrack
