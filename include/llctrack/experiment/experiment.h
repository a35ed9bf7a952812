// The paper's comparison (Sec. 4, Fig. 4) as one restartable job: for every
// test clip, synthesise its camera videos, track every camera monocularly
// with every method from init.json, and score each track with the
// 15-marker error (eval/marker_error.h).
//
// Layout of the output folder (docs/EXPERIMENT.md):
//   clips/<clip>/               llctrack synth output (cam0..camN, truth, init)
//   runs/<clip>/<camera>/<method>/   one run (experiment/experiment_run.h),
//                               renamed into place complete:
//       track/                  llctrack track output (markers.csv, track.json, poses.bvh)
//       eval.json               the run's score: the run is finished
//       failed.json             instead of eval.json when the run failed
//       log.txt                 stdout and stderr of the child processes
//   results.json, summary.md, error_vs_frame.png   (WriteExperimentReports)
//   .llctrack/bin/llctrack      the copy of the llctrack binary the children run
//
// Every synth and track runs as a child process of `executable` (the
// llctrack binary; by default its copy in the folder), so a crash is one
// failed run, recorded with its cause, while the others go on. Restarting
// with the same options skips finished runs (also those a plan's lines
// finished, PlanExperiment) and clips, and retries failed ones; a stop
// request (SIGINT/SIGTERM, util/signals.h) stops the children and leaves only
// finished runs behind.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace llctrack {

// Where an experiment's output folder holds the copy of the llctrack binary
// its children run (ExperimentOptions::copy_executable).
inline constexpr const char* kExperimentExecutable = ".llctrack/bin/llctrack";

// Bounds of ExperimentOptions::cameras and ::jobs.
inline constexpr int kMaxExperimentCameras = 64;
inline constexpr int kMaxExperimentJobs = 256;

struct ExperimentOptions {
  std::string model;               // model file of `llctrack learn`
  std::vector<std::string> clips;  // mocap files of the test subject(s)
  // IsExperimentMethod names; each is one run folder per video.
  std::vector<std::string> methods = {"mht", "pf", "apf", "gplvm-pf"};
  int cameras = 4;  // synthetic cameras per clip
  int frames = 0;   // > 0: only the first N video frames of each clip
  // > 0: one more clip per subject (the file name's part before '_'),
  // "long-<subject>": the subject's clips chained (synth --concat),
  // repeated as needed, to at least this many frames at 30 fps.
  int long_frames = 0;
  std::uint64_t seed = 1;  // synth and track seeds
  int jobs = 0;            // runs in parallel; 0: one per core
  std::string likelihood;  // empty: track's default
  std::string resolution;  // empty: track's default
  // false: every run's track with --no-smooth (the trackers' own per-frame
  // pelvis, no trajectory smoothing after tracking).
  bool smooth = true;
  // true: every track gets the clip's true body (--subject subject.json, the
  // skeleton its manifest names); false: no --subject, so track estimates
  // the body (extra_track_args then give --skeleton and --person-height).
  bool known_body = true;
  // Appended to every track command line.
  std::vector<std::string> extra_track_args;
  std::string executable;  // the llctrack binary; empty: this process's
  // true: RunExperiment first copies `executable` to
  // <out>/kExperimentExecutable (again on every resume) and starts every
  // child from the copy, so that rebuilding the binary while the experiment
  // runs changes none of its runs; false: children start from `executable`
  // itself (a cross-subject fold's experiment, given its folder's copy).
  // PlanExperiment never copies: plan lines name `executable`.
  bool copy_executable = true;
  // Recorded in results.json when not empty: the command line, and the
  // source commit and machine (ProvenanceJson, experiment/cross_subject.h).
  std::string command;
  nlohmann::json provenance = nlohmann::json::object();
  // One line per started or finished run; may be empty.
  std::function<void(const std::string&)> log;

  // False (with a reason) for no model, no clips, a clip given twice, no or
  // unknown methods, cameras outside [1, kMaxExperimentCameras], frames < 0,
  // long_frames < 0, jobs outside [0, kMaxExperimentJobs], an unknown
  // likelihood, or a resolution track would refuse for the clips (not WxH,
  // outside 8x8 .. 4096x4096, not 4:3).
  bool Check(std::string* error) const;
};

// The methods an experiment runs, by name: a track method (mht, pf, apf,
// gplvm-pf) as `llctrack track --method` runs it; the same with "-online"
// ("pf-online": track --online, causal); or "mht-paper" (track
// --mht-variant paper: Algorithm 2 as published, online).
bool IsExperimentMethod(const std::string& name);
// The track method an experiment method runs ("pf-online" -> "pf",
// "mht-paper" -> "mht"); meaningful only when IsExperimentMethod.
std::string ExperimentTrackMethod(const std::string& name);
// The track flags it adds to --method ExperimentTrackMethod(name): none,
// {"--online"} or {"--mht-variant", "paper"}.
std::vector<std::string> ExperimentMethodTrackFlags(const std::string& name);

// The long walks' clip names: kLongWalkPrefix + the subject ("long-39").
inline constexpr const char* kLongWalkPrefix = "long-";
bool IsLongWalkClip(const std::string& clip);

// One folder name per clip path, in order: the file name's stem ("39_01"),
// or, for clips that share a stem, "<folder>-<stem>" ("a-39_01"), with a
// "-2", "-3", ... suffix where that is shared too. Names are distinct.
std::vector<std::string> UniqueClipNames(const std::vector<std::string>& clips);

// One (clip, camera, method) run.
struct ExperimentRun {
  std::string clip, camera, method;
  bool ok = false;
  std::string error;  // why it failed (when !ok)
  int frames = 0;
  double mean_mm = 0, median_mm = 0, p90_mm = 0, max_mm = 0;
  int frames_over_200mm = 0;
  double fps = 0;  // tracking speed, frames per second (track.json)
  std::vector<double> per_frame_mm;
  // Where the error comes from (eval/error_decomposition.h, against the
  // run's camera): the pose's own error with the pelvis aligned, and the
  // pelvis's signed and absolute offset along the viewing ray. Absent
  // (decomposed false) in records of an older llctrack, which resume as they
  // are.
  bool decomposed = false;
  double pelvis_aligned_mm = 0, along_ray_bias_mm = 0, along_ray_mm = 0;
  bool resumed = false;  // finished by an earlier invocation

  nlohmann::json ToJson() const;
};

struct ExperimentResults {
  std::vector<std::string> clips;    // clip names, in order (long ones last)
  std::vector<std::string> methods;  // as given
  std::vector<ExperimentRun> runs;   // clip-major, then camera, then method
  // What produced them: the options' cameras, seed, frames, likelihood,
  // resolution, smooth and known_body ({"cameras": .., ...}), command and
  // provenance (ExperimentOptions).
  nlohmann::json protocol = nlohmann::json::object();
  std::string command;
  nlohmann::json provenance = nlohmann::json::object();
};

// Runs (or resumes) the experiment in `out_dir` (created if needed, and
// marked with OutputMarkerName("experiment"), util/output_guard.h). Clips
// with the same file name get distinct names (UniqueClipNames). Throws
// llctrack::Error for invalid options, an unreadable model, a clip that
// cannot be read or has no frames, or an output folder that cannot be
// written; failures of single runs are recorded in the results instead.
ExperimentResults RunExperiment(const ExperimentOptions& options, const std::string& out_dir);

// An experiment's runs as commands for another engine (GNU parallel, a
// Slurm job array; docs/EXPERIMENT.md, "Plans").
struct ExperimentPlan {
  // One PlanLine (experiment/experiment_run.h) per run still to do, in the
  // order RunExperiment runs them.
  std::vector<std::string> lines;
  int runs = 0;      // every run of the experiment
  int finished = 0;  // runs an earlier invocation or plan line finished
  // "<clip>: <why>" for each clip whose synth failed; its runs have no line.
  std::vector<std::string> failed_clips;
};

// RunExperiment up to the tracks: the same checks, folder, identity and
// synthesised clips, then the runs without an eval.json as plan lines (with
// absolute paths) instead of running them. RunExperiment with the same
// options on the same folder afterwards keeps the runs the lines finished,
// runs the others, and gives the results it would have given alone.
ExperimentPlan PlanExperiment(const ExperimentOptions& options, const std::string& out_dir);

// results.json, summary.md and error_vs_frame.png in `out_dir`, atomically.
//   results.json: {"runs": [ExperimentRun::ToJson()...],
//                  "summary": {"<method>": {"mean_mm", "median_mm", "fps", "runs", "failed"}},
//                  "clips", "methods", "protocol", and "command" and "provenance"
//                  when the options gave them}
// The summary pools every frame of the method's successful runs (mean and
// median over frames); fps is the mean over runs. summary.md's "all" rows
// pool the clips that are not long walks ("long-<subject>"), whose own rows
// follow the clips'; its pose and depth columns are frame-weighted means of
// the runs' decompositions.
void WriteExperimentReports(const ExperimentResults& results, const std::string& out_dir);

}  // namespace llctrack
