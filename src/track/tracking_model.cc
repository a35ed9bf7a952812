#include "llctrack/track/tracking_model.h"

#include <filesystem>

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
  const std::vector<MotionClip> read = ReadMotionClips(clips, learned.training.fps > 0
                                                                  ? learned.training.fps
                                                                  : tracking_fps);
  std::vector<const Motion*> motions;
  for (const MotionClip& clip : read) motions.push_back(&clip.motion);
  return FitMotionPriors(motions, learned.pose, 1.0 / tracking_fps);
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
