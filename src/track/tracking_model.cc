#include "llctrack/track/tracking_model.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "llctrack/learn/latent_plot.h"
#include "llctrack/learn/person_offsets.h"
#include "llctrack/learn/training_data.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace fs = std::filesystem;
namespace {

// A training clip path as recorded at learn time: as is when it exists,
// else relative to the model's folder; empty when neither exists.
std::string ResolveClip(const std::string& clip, const std::string& model_path) {
  if (fs::exists(clip)) return clip;
  const fs::path beside = fs::path(model_path).parent_path() / clip;
  if (fs::exists(beside)) return beside.string();
  return "";
}

MotionPriors RefitPriors(const LearnedModel& learned, const std::string& model_path,
                         double tracking_fps) {
  std::vector<std::string> clips;
  for (const std::string& clip : learned.training.clips) {
    const std::string resolved = ResolveClip(clip, model_path);
    if (resolved.empty()) {
      ThrowFileError(model_path, "no 'priors' section, no priors file, and training clip '" + clip +
                                     "' is not found to refit them (pass --priors)");
    }
    clips.push_back(resolved);
  }
  if (clips.empty()) ThrowFileError(model_path, "no 'priors' section and no training clips listed");
  // The clips at their own rate (120 fps for CMU): the fit subsamples them.
  const std::vector<MotionClip> read =
      ReadMotionClips(clips, learned.training.fps > 0 ? learned.training.fps : tracking_fps);
  std::vector<const Motion*> motions;
  for (const MotionClip& clip : read) motions.push_back(&clip.motion);
  return FitMotionPriors(motions, learned.pose, 1.0 / tracking_fps, &learned.latent);
}

// The "persons" section's content, checked against the latent model: one
// person per cluster, each in [0, persons).
std::vector<int> ClusterPersonsFromJson(const nlohmann::json& content, const LatentModel& latent,
                                        const std::string& model_path) {
  const auto fail = [&](const std::string& what) {
    ThrowFileError(model_path, std::string("section '") + kPersonsSectionName + "': " + what);
  };
  if (!content.is_object() || !content.contains("cluster_person") ||
      !content["cluster_person"].is_array() || !content.contains("persons") ||
      !content["persons"].is_number_integer()) {
    fail("expected {\"cluster_person\": [...], \"persons\": P}");
  }
  const int persons = content["persons"].get<int>();
  if (persons < 1) fail("persons must be >= 1");
  const nlohmann::json& labels = content["cluster_person"];
  if (labels.size() != latent.clusters().size()) {
    fail("cluster_person has " + std::to_string(labels.size()) + " entries, the latent model " +
         std::to_string(latent.clusters().size()) + " clusters");
  }
  std::vector<int> person;
  for (const nlohmann::json& label : labels) {
    if (!label.is_number_integer() || label.get<int>() < 0 || label.get<int>() >= persons) {
      fail("every cluster_person entry must be an integer in [0, persons)");
    }
    person.push_back(label.get<int>());
  }
  return person;
}

}  // namespace

void SetMotionPriorsSection(const MotionPriors& priors, ModelFile* file) {
  file->Set({kMotionPriorsSectionName, kMotionPriorsSectionVersion, priors.ToJson()});
}

TrackingModel LoadTrackingModel(const std::string& model_path, const TrackingModelSources& sources,
                                std::string* note) {
  const ModelFile file = ReadModelFile(model_path);
  const LearnedModel learned = FromModelFile(file, model_path);
  TrackingModel model;
  model.pose = learned.pose;
  model.latent = learned.latent;

  const std::string sidecar = model_path + ".priors.json";
  if (!sources.priors_path.empty()) {
    model.priors = LoadMotionPriors(sources.priors_path);
    CheckPriorsMatch(model.priors, model.pose, sources.priors_path);
  } else if (const ModelSection* section = file.Find(kMotionPriorsSectionName)) {
    file.Require(kMotionPriorsSectionName, kMotionPriorsSectionVersion, model_path);
    model.priors = MotionPriors::FromJson(section->content, model_path);
    CheckPriorsMatch(model.priors, model.pose, model_path);
  } else if (fs::exists(sidecar)) {
    model.priors = LoadMotionPriors(sidecar);
    CheckPriorsMatch(model.priors, model.pose, sidecar);
  } else {
    model.priors = RefitPriors(learned, model_path, sources.tracking_fps);
    if (note) {
      *note = model_path + ": no 'priors' section; fitted the global dynamics on its " +
              std::to_string(learned.training.clips.size()) + " training clips";
    }
  }

  if (const ModelSection* section = file.Find(kPersonsSectionName)) {
    file.Require(kPersonsSectionName, kPersonsSectionVersion, model_path);
    model.cluster_person = ClusterPersonsFromJson(section->content, model.latent, model_path);
  }

  if (!sources.gplvm_path.empty()) {
    model.gplvm = Gplvm::Load(sources.gplvm_path);
  } else if (file.Find(kGplvmSectionName)) {
    model.gplvm = Gplvm::FromJson(
        file.Require(kGplvmSectionName, kGplvmJsonVersion, model_path).content, model_path);
  } else if (sources.need_gplvm) {
    ThrowFileError(model_path, "no 'gplvm' section (pass --gplvm FILE for gplvm-pf)");
  }
  if (model.gplvm.LatentDims() > 0 && model.gplvm.PoseDims() != model.pose.Dims()) {
    ThrowFileError(sources.gplvm_path.empty() ? model_path : sources.gplvm_path,
                   "the GPLVM has " + std::to_string(model.gplvm.PoseDims()) +
                       " pose components, the model's pose vector " +
                       std::to_string(model.pose.Dims()));
  }
  return model;
}

}  // namespace llctrack

namespace llctrack {
namespace {

constexpr double kDegreesPerRadian = 180.0 / M_PI;

void Log(const LearnTrackingModelOptions& options, const std::string& line) {
  if (options.log) options.log(line);
}

RoundTripError EvaluateClips(const LatentModel& latent, const PoseParameterization& pose,
                             const std::vector<MotionClip>& clips, LatentMapping mapping) {
  std::vector<RoundTripError> parts;
  for (const MotionClip& clip : clips) {
    parts.push_back(EvaluateRoundTrip(latent, pose, clip.motion, mapping, clip.path));
  }
  return parts.empty() ? RoundTripError{} : CombineRoundTrips(parts);
}

// The person (PersonOfEachClip) of every training frame, in StackPoses' order.
std::vector<int> PersonOfEveryFrame(const std::vector<MotionClip>& clips) {
  const std::vector<int> person = PersonOfEachClip(clips);
  std::vector<int> frames;
  for (size_t c = 0; c < clips.size(); ++c) {
    frames.insert(frames.end(), clips[c].motion.NumFrames(), person[c]);
  }
  return frames;
}

std::vector<std::string> ClipOfEveryFrame(const std::vector<MotionClip>& clips) {
  std::vector<std::string> names;
  for (const MotionClip& clip : clips) {
    const std::string name = fs::path(clip.path).stem().string();
    names.insert(names.end(), clip.motion.NumFrames(), name);
  }
  return names;
}

Gplvm TrainGplvmOnClips(const Eigen::MatrixXd& poses, const std::vector<MotionClip>& clips,
                        const LearnTrackingModelOptions& options,
                        LearnTrackingModelReport* report) {
  std::vector<int> lengths;
  for (const MotionClip& clip : clips) lengths.push_back(clip.motion.NumFrames());
  Log(options, "GPLVM: " + std::to_string(poses.rows()) + " frames, active set " +
                   std::to_string(options.gplvm_options.active_set) + ", up to " +
                   std::to_string(options.gplvm_options.iterations) + " L-BFGS iterations");
  const auto start = std::chrono::steady_clock::now();
  GplvmSummary summary;
  Gplvm gplvm = TrainGplvm(poses, lengths, options.gplvm_options, &summary);
  report->gplvm_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  report->gplvm_reconstruction_rms_deg = summary.reconstruction_rms * kDegreesPerRadian;
  Log(options, "GPLVM: " + std::to_string(summary.iterations) + " iterations, objective " +
                   std::to_string(summary.final_objective) + ", reconstruction RMS " +
                   std::to_string(report->gplvm_reconstruction_rms_deg) + " deg");
  return gplvm;
}

// The GPLVM's training needs as many frames as its active set; checked before
// EM so that a too-short training set is one error and no minutes of work.
void CheckGplvmCanTrain(const Eigen::MatrixXd& poses, const LearnTrackingModelOptions& options) {
  if (!options.gplvm || poses.rows() >= options.gplvm_options.active_set) return;
  throw Error("--mocap: the training clips give " + std::to_string(poses.rows()) +
              " frames, fewer than the GPLVM's active set of " +
              std::to_string(options.gplvm_options.active_set) +
              " (give more clips, or --no-gplvm if gplvm-pf is not needed)");
}

// The global dynamics fitted to each person's clips alone
// (PersonOfEachClip), averaged over the persons; the pooled fit when the
// clips are of one person.
GlobalDynamics PersonAveragedDynamics(const std::vector<MotionClip>& clips,
                                      const PoseParameterization& pose, double frame_interval_s,
                                      const LearnTrackingModelOptions& options) {
  const std::vector<int> person = PersonOfEachClip(clips);
  const int persons = 1 + *std::max_element(person.begin(), person.end());
  std::vector<GlobalDynamics> each;
  for (int p = 0; p < persons; ++p) {
    std::vector<const Motion*> motions;
    for (size_t c = 0; c < clips.size(); ++c) {
      if (person[c] == p) motions.push_back(&clips[c].motion);
    }
    each.push_back(FitMotionPriors(motions, pose, frame_interval_s).dynamics);
  }
  if (persons == 1) return each.front();
  Log(options, "learning: the global dynamics of " + std::to_string(persons) +
                   " persons fitted apart and averaged");
  return AverageGlobalDynamics(each);
}

}  // namespace

ModelFile LearnTrackingModel(const std::vector<std::string>& training_clips,
                             const std::vector<std::string>& validation_clips,
                             const LearnTrackingModelOptions& options,
                             LearnTrackingModelReport* report) {
  LLCTRACK_CHECK(report != nullptr);
  if (training_clips.empty()) throw Error("no training clips given");
  const std::vector<MotionClip> train = ReadMotionClips(training_clips, options.fps);
  const std::vector<MotionClip> validate = ReadMotionClips(validation_clips, options.fps);

  LearnedModel learned;
  learned.pose = ParameterizeClips(train);
  const std::vector<Eigen::VectorXd> offsets = options.person_offsets
                                                   ? PersonPostureOffsets(learned.pose, train)
                                                   : std::vector<Eigen::VectorXd>();
  if (!offsets.empty()) Log(options, "learning: each person's posture offset removed");
  const Eigen::MatrixXd poses = StackPoses(learned.pose, train, offsets);
  CheckGplvmCanTrain(poses, options);
  Log(options, "learning: " + std::to_string(poses.rows()) + " frames x " +
                   std::to_string(poses.cols()) + " pose components from " +
                   std::to_string(train.size()) + " clips at " + std::to_string(options.fps) +
                   " fps");
  learned.latent = LearnLatentModel(poses, options.learn, &report->summary);

  TrainingInfo& info = learned.training;
  info.clips = training_clips;
  info.frames = static_cast<int>(poses.rows());
  info.fps = options.fps;
  info.options = options.learn;
  info.options.mfa.progress = nullptr;
  info.loglik_per_frame = report->summary.loglik_per_row;
  info.em_iterations = report->summary.mfa.iterations;
  info.em_converged = report->summary.mfa.converged;

  report->frames = info.frames;
  report->dims = static_cast<int>(poses.cols());
  report->seconds = report->summary.seconds;
  const auto evaluate = [&](const std::vector<MotionClip>& clips, LatentMapping mapping) {
    return EvaluateClips(learned.latent, learned.pose, clips, mapping);
  };
  report->train = evaluate(train, LatentMapping::kMarkerProjection);
  report->validate = evaluate(validate, LatentMapping::kMarkerProjection);
  report->train_eq6 = evaluate(train, LatentMapping::kEquation6);
  report->validate_eq6 = evaluate(validate, LatentMapping::kEquation6);
  report->latent = learned.latent;
  report->training_latent = learned.latent.Embed(poses);
  report->training_cluster = MostResponsibleCluster(learned.latent, poses);
  report->training_clip = ClipOfEveryFrame(train);

  ModelFile file = ToModelFile(learned);
  const std::vector<int> frame_person = PersonOfEveryFrame(train);
  const int persons = 1 + *std::max_element(frame_person.begin(), frame_person.end());
  const std::vector<int> cluster_person = ClusterPersons(
      report->training_cluster, frame_person, static_cast<int>(learned.latent.clusters().size()));
  file.Set({kPersonsSectionName, kPersonsSectionVersion,
            nlohmann::json{{"cluster_person", cluster_person}, {"persons", persons}}});
  std::vector<const Motion*> motions;
  for (const MotionClip& clip : train) motions.push_back(&clip.motion);
  MotionPriors priors =
      FitMotionPriors(motions, learned.pose, 1.0 / options.fps, &learned.latent, offsets);
  if (options.person_dynamics) {
    priors.dynamics = PersonAveragedDynamics(train, learned.pose, 1.0 / options.fps, options);
  }
  SetMotionPriorsSection(priors, &file);
  if (options.gplvm) {
    const Gplvm gplvm = TrainGplvmOnClips(poses, train, options, report);
    file.Set({kGplvmSectionName, kGplvmJsonVersion, gplvm.ToJson()});
  }
  return file;
}

}  // namespace llctrack
