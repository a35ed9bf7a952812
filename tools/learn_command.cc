// llctrack learn: the latent walking model (paper Sec. 3.1-3.2, Algorithm 1)
// and the trackers' priors, from motion-capture clips.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <string>
#include <vector>

#include "commands.h"
#include "flags.h"
#include "guarded_inputs.h"
#include "llctrack/learn/latent_plot.h"
#include "llctrack/learn/model_file.h"
#include "llctrack/track/tracking_model.h"
#include "llctrack/util/eigen_vector.h"
#include "llctrack/util/error.h"
#include "llctrack/util/json_io.h"
#include "llctrack/util/output_guard.h"

namespace llctrack::tools {

namespace {

namespace fs = std::filesystem;

struct LearnArgs {
  std::vector<std::string> mocap, validate;
  std::string out, report, latent_plot, latent_csv;
  LearnTrackingModelOptions options;
  bool no_gplvm = false;
  double min_noise_deg = 0;
};

// recon_*: y -> g by projection on the markers; eq6_recon_*: by Eq. 6
// (learn/latent_projection.h says why both).
nlohmann::json RoundTripJson(const RoundTripError& projected, const RoundTripError& eq6) {
  return {{"frames", projected.frames},
          {"recon_rms_deg", projected.rms_deg},
          {"recon_marker_mm", projected.marker_mm},
          {"eq6_recon_rms_deg", eq6.rms_deg},
          {"eq6_recon_marker_mm", eq6.marker_mm}};
}

nlohmann::json ReportJson(const LearnArgs& args, const LearnTrackingModelReport& report) {
  const LearnOptions& learn = args.options.learn;
  nlohmann::json json = {
      {"frames", report.frames},
      {"dims", report.dims},
      {"factors", learn.mfa.components},
      {"local_dim", learn.mfa.local_dim},
      {"latent_dim", learn.llc.latent_dim},
      {"neighbors", learn.lle.neighbors},
      {"fps", args.options.fps},
      {"seed", learn.mfa.seed},
      {"loglik_per_frame", report.summary.loglik_per_row},
      {"em_iterations", report.summary.mfa.iterations},
      {"em_converged", report.summary.mfa.converged},
      {"llc_eigenvalues", ToStdVector(report.summary.llc.eigenvalues)},
      {"train", RoundTripJson(report.train, report.train_eq6)},
      {"training_clips", args.mocap},
      {"validation_clips", args.validate},
      {"seconds", report.seconds},
      {"model", args.out},
  };
  json["validate"] =
      report.validate.frames > 0 ? RoundTripJson(report.validate, report.validate_eq6) : nullptr;
  if (!args.no_gplvm) {
    json["gplvm"] = {{"seconds", report.gplvm_seconds},
                     {"recon_rms_deg", report.gplvm_reconstruction_rms_deg}};
  }
  return json;
}

// Pictures and tables go beside the report when there is one, else beside
// the model.
std::string BesideOutputs(const LearnArgs& args, const std::string& name) {
  const fs::path anchor = args.report.empty() ? fs::path(args.out) : fs::path(args.report);
  return (anchor.parent_path() / name).string();
}

void PrintRoundTrip(const char* label, const RoundTripError& projected, const RoundTripError& eq6) {
  if (projected.frames == 0) return;
  std::fprintf(stderr,
               "learn: %s y -> g -> y over %d frames: %.2f deg RMS, %.1f mm markers "
               "(Eq. 6: %.2f deg, %.1f mm)\n",
               label, projected.frames, projected.rms_deg, projected.marker_mm, eq6.rms_deg,
               eq6.marker_mm);
}

// The clips, and the .asf each .amc is read with.
std::vector<GuardedInput> LearnInputs(const LearnArgs& args) {
  std::vector<GuardedInput> inputs;
  for (const auto* clips : {&args.mocap, &args.validate}) {
    const std::string flag = clips == &args.mocap ? "--mocap" : "--validate";
    for (const std::string& clip : *clips) AddMocapInput(flag, clip, &inputs);
  }
  return inputs;
}

void RunLearn(LearnArgs& args) {
  const std::string plot =
      args.latent_plot.empty() ? BesideOutputs(args, "latent.png") : args.latent_plot;
  const std::string csv = args.latent_csv.empty()
                              ? (fs::path(plot).parent_path() / "latent.csv").string()
                              : args.latent_csv;
  if (!cv::haveImageWriter(plot)) {
    throw Error("--latent-plot " + plot + ": cannot write an image of this type (use .png)");
  }
  std::set<fs::path> clips;
  for (const std::string& clip : args.mocap) {
    std::error_code ec;
    const fs::path canonical = fs::weakly_canonical(clip, ec);
    if (!clips.insert(ec ? fs::path(clip) : canonical).second)
      throw Error("--mocap: clip " + clip + " is given twice");
  }
  OutputGuard guard("learn", LearnInputs(args));
  guard.AddFile("--out", args.out);
  guard.AddFile("--report", args.report);
  guard.AddFile("--latent-plot", plot);
  guard.AddFile("--latent-csv", csv);

  args.options.gplvm = !args.no_gplvm;
  const double min_noise_rad = args.min_noise_deg * M_PI / 180.0;
  args.options.learn.mfa.min_noise_variance = min_noise_rad * min_noise_rad;
  args.options.gplvm_options.seed = args.options.learn.mfa.seed;
  args.options.learn.mfa.progress = [](int iteration, double loglik) {
    char text[96];
    std::snprintf(text, sizeof(text), "learn: EM iteration %d, log-likelihood %.4f per frame",
                  iteration, loglik);
    ShowProgress(text);
  };
  args.options.log = [](const std::string& line) {
    EndProgress();
    std::fprintf(stderr, "learn: %s\n", line.c_str());
  };
  std::string why;
  if (!args.options.learn.Check(&why)) throw Error("learn: " + why);

  LearnTrackingModelReport report;
  const ModelFile file = LearnTrackingModel(args.mocap, args.validate, args.options, &report);
  EndProgress();
  PrintRoundTrip("train", report.train, report.train_eq6);
  PrintRoundTrip("validate", report.validate, report.validate_eq6);

  WriteModelFile(args.out, file);
  SaveLatentPlot(plot, report.latent, report.training_latent, report.training_cluster);
  WriteLatentCsv(csv, report.training_latent, report.training_cluster, report.training_clip);
  if (!args.report.empty()) WriteJsonFile(args.report, ReportJson(args, report));
  std::printf("%s: %d frames, %d factors, latent dim %d; %s, %s%s%s\n", args.out.c_str(),
              report.frames, args.options.learn.mfa.components, args.options.learn.llc.latent_dim,
              plot.c_str(), csv.c_str(), args.report.empty() ? "" : ", ", args.report.c_str());
}

// learn's flags, bound to `args` (so CheckLearnArguments parses them as
// learn itself does).
void AddLearnOptions(CLI::App* cmd, LearnArgs* args) {
  LearnOptions& learn = args->options.learn;
  cmd->add_option("--mocap", args->mocap, "training clips (.bvh, or .amc with its .asf beside)")
      ->required();
  cmd->add_option("--out", args->out, "model file to write (JSON, docs/formats/model.md)")
      ->required();
  cmd->add_option("--validate", args->validate, "held-out clips to report the round trip on");
  cmd->add_option("--report", args->report, "REPORT.json: sizes, log-likelihood, round trips");
  cmd->add_option("--factors", learn.mfa.components, "S, factor analyzers (default 10)")
      ->check(InRange(1, 1000));
  cmd->add_option("--local-dim", learn.mfa.local_dim, "d, local dimension (default 3)")
      ->check(InRange(1, 100));
  cmd->add_option("--latent-dim", learn.llc.latent_dim, "d', global latent dimension (default 3)")
      ->check(InRange(1, 100));
  cmd->add_option("--neighbors", learn.lle.neighbors, "K, LLE neighbours (default 12)")
      ->check(InRange(1, 1000));
  cmd->add_option("--fps", args->options.fps, "frame rate to resample the clips to (default 30)")
      ->check(InRange(1.0, 1000.0));
  cmd->add_option("--seed", learn.mfa.seed, "seed of the k-means initialisation (default 1)")
      ->check(SeedValue());
  cmd->add_option("--variance-floor", learn.mfa.variance_floor,
                  "noise variance floor relative to each component's variance "
                  "(default 1e-3)")
      ->check(InRange(0.0, 1.0));
  cmd->add_option("--min-noise-deg", args->min_noise_deg,
                  "noise standard deviation floor of every component, degrees (default 0)")
      ->check(InRange(0.0, 90.0));
  cmd->add_option("--em-iterations", learn.mfa.max_iterations, "EM iterations at most (500)")
      ->check(InRange(1, 1000000));
  cmd->add_flag("--no-gplvm", args->no_gplvm, "skip the GPLVM (needed only by gplvm-pf)");
  cmd->add_flag("--person-offsets,!--no-person-offsets", args->options.person_offsets,
                "remove each training person's posture offset when the clips are of several "
                "persons (default: kept, the poses as given)");
  cmd->add_flag("--person-dynamics,!--no-person-dynamics", args->options.person_dynamics,
                "with clips of several persons, fit the global dynamics (walking speed, turning) "
                "to each person alone and average them, each person counting once (default: "
                "one fit to every clip pooled; docs/decisions/learn_training_persons.md)");
  cmd->add_option("--gplvm-iterations", args->options.gplvm_options.iterations,
                  "L-BFGS iterations of the GPLVM at most (default 1000)")
      ->check(InRange(1, 1000000));
  cmd->add_option("--latent-plot", args->latent_plot,
                  "latent.png (default: beside the report, else the model)");
  cmd->add_option("--latent-csv", args->latent_csv,
                  "latent.csv, g per training frame (default: beside latent.png)");
}

}  // namespace

void CheckLearnArguments(const std::vector<std::string>& words, const std::string& flag) {
  static const std::set<std::string> per_fold = {"--mocap",  "--out",         "--validate",
                                                 "--report", "--latent-plot", "--latent-csv"};
  for (const std::string& word : words) {
    const std::string name = word.substr(0, word.find('='));
    if (per_fold.count(name)) {
      throw Error(flag + ": " + name + " is not an option here (each learn's inputs and outputs " +
                  "are set by the command)");
    }
  }
  CLI::App app;
  CLI::App* cmd = app.add_subcommand("learn");
  LearnArgs args;
  AddLearnOptions(cmd, &args);
  std::vector<std::string> argv = {"llctrack", "learn", "--mocap", "x.amc", "--out", "x.json"};
  argv.insert(argv.end(), words.begin(), words.end());
  ParseWordsOrThrow(app, std::move(argv), flag);
  std::string why;
  if (!args.options.learn.Check(&why)) throw Error(flag + ": " + why);
}

void AddLearnCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("learn",
                                 "Learn the latent walking model (MFA + LLE + "
                                 "LLC) and the trackers' priors from mocap");
  auto args = std::make_shared<LearnArgs>();
  AddLearnOptions(cmd, args.get());
  cmd->callback([args] { RunLearn(*args); });
}

}  // namespace llctrack::tools
