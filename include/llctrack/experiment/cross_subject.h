// The cross-subject protocol (docs/EXPERIMENT.md, "Cross-subject"): every
// person is tracked with a model learned from the others only.
//
// The clips are grouped by person: an .amc by its skeleton (the .asf that
// ReadAsfAmc uses, FindAsfForAmc), a .bvh by its file name's part before '_'.
// For each person P (a fold), in name order:
//   folds/<P>/model.json       `llctrack learn` on every other person's clips
//   folds/<P>/proportions.asf  (estimated body only) the average proportions
//                              of the other persons' skeletons
//                              (body/body_proportions.h)
//   folds/<P>/seed<k>/         RunExperiment (experiment/experiment.h) on P's
//                              clips, seed k, with that model
//   results.json, summary.md   per fold and pooled over the folds
//                              (WriteCrossSubjectReports)
// Every step skips what an earlier invocation finished, so rerunning the same
// command resumes; folds/<P>/fold.json records each fold's options and a
// rerun with other options in the same folder is an error.
//
// Body. With known_body, every track gets the clip's true subject.json and
// skeleton (the setting of `llctrack experiment`). Without it (the default),
// no track sees the person's skeleton or radii: track gets the fold's
// proportions.asf and the person height, and estimates the body itself
// (track/body_estimation.h).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "llctrack/experiment/experiment.h"

namespace llctrack {

struct CrossSubjectOptions {
  std::vector<std::string> clips;  // mocap files of every person (>= 2 persons)
  std::vector<std::string> methods = {"mht", "pf", "apf", "gplvm-pf"};
  int cameras = 4;                               // synthetic cameras per clip, >= 1
  std::vector<std::uint64_t> seeds = {1, 2, 3};  // one experiment per seed
  // > 0: each person contributes only its first N clips (by file name), to
  // training and testing alike; 0: all of them.
  int clips_per_person = 0;
  int frames = 0;  // > 0: only the first N video frames of each clip
  bool known_body = false;
  double person_height_mm = 1700;  // estimated body: the height given to track, mm
  int jobs = 0;                    // runs in parallel; 0: one per core
  std::string likelihood;          // empty: track's default
  std::string resolution;          // empty: track's default
  // Appended to every `llctrack learn` command line (e.g. "--factors", "5").
  std::vector<std::string> learn_args;
  // Appended to every `llctrack track` command line (e.g. "--mht-modes", "5").
  std::vector<std::string> track_args;
  std::string executable;  // the llctrack binary; empty: this process's
  // true: RunCrossSubject first copies `executable` to <out>/
  // kExperimentExecutable (again on every resume) and starts every learn,
  // synth and track of every fold from the copy (ExperimentOptions::
  // copy_executable); PlanCrossSubject never copies.
  bool copy_executable = true;
  // Recorded in results.json as given: the command line, the source commit
  // and the machine (see ProvenanceJson).
  std::string command;
  nlohmann::json provenance = nlohmann::json::object();
  std::function<void(const std::string&)> log;  // may be empty

  // False (with a reason) for fewer than 2 clips, no or unknown methods,
  // cameras < 1, no seeds, negative counts, a height outside [500, 2500].
  bool Check(std::string* error) const;
};

// Sets the quick development subset of the protocol: clips_per_person = 3,
// cameras = 2, seeds = {1}.
void UseQuickSubset(CrossSubjectOptions* options);

// The person a clip belongs to (see above). Throws llctrack::Error when an
// .amc has no unambiguous .asf.
std::string PersonOfClip(const std::string& clip);

// Clips by person (names sorted, clips sorted by file name, each list cut to
// clips_per_person when > 0).
std::map<std::string, std::vector<std::string>> GroupClipsByPerson(
    const std::vector<std::string>& clips, int clips_per_person);

struct CrossSubjectFold {
  std::string person;
  std::vector<std::string> training_persons;
  std::uint64_t seed = 1;
  ExperimentResults results;
};

struct CrossSubjectResults {
  std::vector<CrossSubjectFold> folds;  // person-major, then seed
  std::vector<std::string> methods;
};

// Throws llctrack::Error (one line) for a plan that could not run to its
// end: options Check() refuses, what ExperimentOptions::Check refuses of the
// folds' experiments (an unknown likelihood, a resolution track refuses, a
// clip given twice), a clip that is missing, unreadable or has no frames, or
// clips of fewer than two persons.
void CheckCrossSubjectPlan(const CrossSubjectOptions& options);

// Runs (or resumes) the protocol in out_dir (created if needed, and marked
// with OutputMarkerName("experiment"), util/output_guard.h). Throws
// llctrack::Error for what CheckCrossSubjectPlan refuses (before out_dir is
// touched), a failed learn, or a folder holding a run with other options;
// single failed runs are recorded in the results instead.
CrossSubjectResults RunCrossSubject(const CrossSubjectOptions& options, const std::string& out_dir);

// RunCrossSubject up to the tracks (docs/EXPERIMENT.md, "Plans"): the same
// checks, every fold's model learned and proportions written, then every
// fold and seed's experiment planned (PlanExperiment), the plans joined in
// the order RunCrossSubject runs them ("folds/<P>/seed<k> " before each
// failed clip). RunCrossSubject with the same options afterwards collects.
ExperimentPlan PlanCrossSubject(const CrossSubjectOptions& options, const std::string& out_dir);

// results.json and summary.md in out_dir, atomically:
//   results.json: {"protocol": {...options}, "command", "provenance",
//     "folds": [{"person", "training_persons", "seed",
//                "summary": {method: MethodRow}, "runs": [ExperimentRun]}],
//     "pooled": {method: MethodRow},
//     "mht_below_every_baseline": {"videos", "held"},
//     "mht_online_below_every_online_baseline": {"videos", "held"}}
//   MethodRow: {"mean_mm", "median_mm", "frames", "runs", "failed",
//     "percent_frames_over_200mm", "worst_run_percent_over_200mm"}
//   pooled over every frame of every successful run of every fold and seed;
//   a "video" is one (fold, seed, clip, camera); mht_below_every_baseline
//   counts those where the offline MHT's ("mht") mean is below every offline
//   baseline's (the methods whose ExperimentTrackMethod is not mht and that
//   do not end in "-online"), mht_online_below_every_online_baseline those
//   where "mht-online"'s is below every online baseline's ("pf-online", ...);
//   a video without a successful run of both is not counted (videos 0 when
//   none was run).
void WriteCrossSubjectReports(const CrossSubjectOptions& options,
                              const CrossSubjectResults& results, const std::string& out_dir);

// {"version", "commit", "dirty", "machine", "cores"}: what this binary was
// built from (CurrentBuild(), util/build_info.h: fixed at build time, so the
// same wherever the binary runs) and the host name, CPU model and cores of
// this machine.
nlohmann::json ProvenanceJson();

}  // namespace llctrack
