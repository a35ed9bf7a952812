// The small synthetic scene the track pipeline tests share: CMU 39_01 filmed
// by one 160 x 120 camera (seed 5), and a 2-component model learned from
// 07_01 without the GPLVM. Enough to run TrackVideo end to end in seconds.
#pragma once

#include <string>

#include "llctrack/learn/model_file.h"
#include "llctrack/mocap/asf_amc.h"
#include "llctrack/synth/synthesize.h"
#include "llctrack/track/tracking_model.h"
#include "test_paths.h"

namespace llctrack::testing {

// Films the first `frames` frames of 39_01 into clip_dir; returns the walk.
inline Motion SynthTinyWalk(int frames, const std::string& clip_dir,
                            SynthSummary* summary = nullptr) {
  SynthOptions synth;
  synth.max_frames = frames;
  synth.rig.num_cameras = 1;
  synth.rig.width = 160;
  synth.rig.height = 120;
  synth.seed = 5;
  Motion walk = ReadAsfAmc(AssetPath("cmu/amc/39/39_01.amc"));
  const SynthSummary result = SynthesizeClip(walk, synth, clip_dir);
  if (summary) *summary = result;
  return walk;
}

// Learns the tiny model from 07_01, writes it to model_path and loads it.
inline TrackingModel LearnTinyTrackingModel(const std::string& model_path) {
  LearnTrackingModelOptions learn;
  learn.learn.mfa.components = 2;
  learn.learn.mfa.max_iterations = 20;
  learn.gplvm = false;
  LearnTrackingModelReport report;
  WriteModelFile(model_path,
                 LearnTrackingModel({AssetPath("cmu/amc/07/07_01.amc")}, {}, learn, &report));
  return LoadTrackingModel(model_path, {});
}

}  // namespace llctrack::testing
