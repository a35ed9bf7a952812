#include "llctrack/track/track_writer.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <type_traits>
#include <variant>
#include <vector>

#include "llctrack/camera/camera.h"
#include "llctrack/mocap/asf_amc.h"
#include "llctrack/mocap/bvh.h"
#include "llctrack/util/atomic_file.h"
#include "llctrack/util/error.h"
#include "llctrack/util/json_io.h"
#include "llctrack/util/output_guard.h"

namespace llctrack {
namespace {

constexpr const char* kTrackFormat = "llctrack.track";
constexpr int kTrackVersion = 1;

// `x`, or null where it is infinite (an option that is off).
nlohmann::json FiniteOrNull(double x) {
  return std::isinf(x) ? nlohmann::json(nullptr) : nlohmann::json(x);
}

std::vector<double> ToStd(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

nlohmann::json OptionalJson(const std::optional<double>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

nlohmann::json ModeJson(const MhtModeSummary& mode) {
  nlohmann::json json;
  json["id"] = mode.id;
  json["cluster"] = mode.cluster;
  json["weight"] = mode.weight;
  if (mode.cost) json["cost"] = *mode.cost;
  json["latent"] = ToStd(mode.latent);
  json["pelvis_mm"] = ToStd(mode.pelvis_mm);
  json["heading_rad"] = mode.heading_rad;
  return json;
}

// The tracker's summary as the frame entry's keys.
void AddSummary(const TrackerSummary& summary, nlohmann::json* json) {
  if (const auto* mht = std::get_if<MhtSummary>(&summary)) {
    nlohmann::json modes = nlohmann::json::array();
    for (const MhtModeSummary& mode : mht->modes) modes.push_back(ModeJson(mode));
    (*json)["best_mode"] = mht->best_mode;
    (*json)["modes"] = modes;
    if (mht->lost_search) (*json)["lost_search"] = true;
    if (mht->pace_factor) {
      (*json)["pace_factor"] = *mht->pace_factor;
      (*json)["pace_source"] = mht->pace_from_placement ? "placement" : "steps";
    }
    if (mht->depth_prior_mm) {
      (*json)["depth_prior_mm"] = {mht->depth_prior_mm->x(), mht->depth_prior_mm->y()};
    }
    if (mht->placement_height_mm) {
      nlohmann::json placements = {{"height_mm", ToStd(*mht->placement_height_mm)},
                                   {"ground_mm", nullptr}};
      if (mht->placement_ground_mm) placements["ground_mm"] = ToStd(*mht->placement_ground_mm);
      (*json)["placements"] = placements;
    }
  } else if (const auto* particles = std::get_if<ParticleStats>(&summary)) {
    (*json)["particles"] = particles->particles;
    (*json)["effective_sample_size"] = particles->effective_sample_size;
    if (particles->best_cost) (*json)["best_cost"] = *particles->best_cost;
    if (particles->weighted_cost) (*json)["weighted_cost"] = *particles->weighted_cost;
    (*json)["pelvis_sd_mm"] = particles->pelvis_sd_mm;
    (*json)["heading_sd_rad"] = particles->heading_sd_rad;
    if (!particles->annealing_exponents.empty()) {
      (*json)["exponents"] = particles->annealing_exponents;
    }
  }
}

nlohmann::json FrameJson(const FrameResult& frame) {
  nlohmann::json json = nlohmann::json::object();
  AddSummary(frame.summary, &json);
  if (frame.initial) json["initial"] = true;
  json["frame"] = frame.frame;
  json["cost"] = frame.cost;
  json["ms"] = frame.ms;
  json["observation_ms"] = frame.observation_ms;
  json["evaluations"] = frame.evaluations;
  if (frame.person_absent) json["person_absent"] = true;
  if (frame.foreground_everywhere) json["foreground_everywhere"] = true;
  json["pelvis_mm"] = ToStd(frame.pose.pelvis_mm);
  json["tracked_pelvis_mm"] = ToStd(frame.tracked_pelvis_mm);
  json["heading_rad"] = frame.pose.heading_rad;
  if (frame.guide_heading_rad) json["guide_heading_rad"] = *frame.guide_heading_rad;
  return json;
}

// What the tracker saw of the person, for a run with a person region.
void AddPersonView(const FrameResult& frame, nlohmann::json* json) {
  (*json)["person_present"] = frame.person_present;
  if (frame.person_region_px) {
    const cv::Rect& r = *frame.person_region_px;
    (*json)["person_region_px"] = {r.x, r.y, r.width, r.height};
  }
  if (frame.person_box_px) {
    const cv::Rect2d& b = *frame.person_box_px;
    (*json)["person_box_px"] = {b.x, b.y, b.width, b.height};
    (*json)["person_found"] = frame.person_found;
  }
  (*json)["pelvis_px"] = frame.pelvis_px
                             ? nlohmann::json({frame.pelvis_px->x(), frame.pelvis_px->y()})
                             : nlohmann::json(nullptr);
  (*json)["silhouette_iou"] = OptionalJson(frame.silhouette_iou);
}

// With `person_box` (the track followed a person box) the followed boxes'
// sds and frames too.
nlohmann::json SmoothingJson(const TrackResult::Smoothing& smoothing, bool person_box) {
  const TrajectorySmootherOptions& o = smoothing.options;
  nlohmann::json json = {
      {"along_ray_sd_mm", o.along_ray_sd_mm},
      {"across_ray_sd_mm", o.across_ray_sd_mm},
      {"acceleration_sd_mm_s2", o.acceleration_sd_mm_s2},
      {"maneuver_acceleration_sd_mm_s2", o.maneuver_acceleration_sd_mm_s2},
      {"speed_sd_mm_s",
       std::isinf(o.speed_sd_mm_s) ? nlohmann::json(nullptr) : nlohmann::json(o.speed_sd_mm_s)},
      {"mean_pace_mm_s", OptionalJson(smoothing.mean_pace_mm_s)},
      {"placement_along_ray_sd_mm", FiniteOrNull(o.placement_along_ray_sd_mm)},
      {"placement_across_ray_sd_mm", o.placement_across_ray_sd_mm},
      {"placement_frames", smoothing.placement_frames},
      {"passes", smoothing.passes},
      {"maneuver_frames", smoothing.maneuver_frames}};
  if (std::isfinite(o.pace_change_min_gain)) {
    json["pace_change_min_gain"] = o.pace_change_min_gain;
    json["pace_change_acceleration_sd_mm_s2"] = o.pace_change_acceleration_sd_mm_s2;
    json["pace_change_drift_mm_s"] = o.pace_change_drift_mm_s;
    json["pace_change"] = smoothing.pace_change;
    json["pace_change_gain"] = smoothing.pace_change_gain;
  }
  if (person_box) {
    json["box_along_ray_sd_mm"] = FiniteOrNull(o.box_along_ray_sd_mm);
    json["box_across_ray_sd_mm"] = o.box_across_ray_sd_mm;
    json["box_gate_sd"] = FiniteOrNull(o.box_gate_sd);
    json["box_frames"] = smoothing.box_frames;
    json["gated_frames"] = smoothing.gated_frames;
  }
  return json;
}

nlohmann::json HeadingGuideJson(const TrackResult::HeadingGuideRecord& g) {
  // x * 180 / pi, in this order (track.json's figures stay bit-identical).
  auto degrees = [](double rad) { return rad * 180.0 / M_PI; };
  nlohmann::json json = {
      {"triggered", g.triggered},
      {"trigger_deg", g.options.trigger_deg},
      {"sd_rad", g.options.sd_rad},
      {"first_pass_max_disagreement_deg", degrees(g.first_pass_max_disagreement_rad)},
      {"last_pass_max_disagreement_deg",
       g.triggered ? nlohmann::json(degrees(g.last_pass_max_disagreement_rad))
                   : nlohmann::json(nullptr)},
      {"guided_passes", g.guided_passes},
      {"guided_frames", g.guided_frames},
      {"earlier_passes_ms", g.earlier_passes_ms}};
  if (g.triggered) {
    json["retrack_deg"] = g.options.retrack_deg;
    json["retrack_margin"] = g.options.retrack_margin;
    json["tracked_frames"] = g.tracked_frames;
  }
  return json;
}

}  // namespace

nlohmann::json TrackJson(const TrackResult& result) {
  nlohmann::json json;
  json["format"] = kTrackFormat;
  json["version"] = kTrackVersion;
  json["method"] = result.method;
  json["likelihood"] = result.likelihood;
  if (result.analytic_fast) json["analytic_model"] = "fast";  // present only when not exact
  // Present only when online, and for another MHT variant than "ours".
  if (result.online) json["online"] = true;
  if (!result.mht_variant.empty() && result.mht_variant != "ours")
    json["mht_variant"] = result.mht_variant;
  // The MHT's pose estimate: the modes' mean, or the heaviest mode's.
  if (!result.mht_variant.empty())
    json["pose_estimate"] = result.mean_mode_pose ? "modes_mean" : "heaviest_mode";
  if (result.noise_scale) json["noise_scale"] = *result.noise_scale;  // only when not the default
  json["fps"] = result.fps;
  const TrackResult::Background& background = result.background;
  if (background.source == "image") {
    json["background"] = {{"source", "image"}, {"path", background.path}};
  } else if (!background.source.empty()) {
    json["background"] = {{"source", background.source}, {"frames", background.frames}};
  }
  // Present only when shadows were dropped from the silhouettes.
  if (background.shadows_suppressed) json["background"]["shadows_suppressed"] = true;
  if (result.auto_camera) json["camera"] = result.auto_camera->ToJson();
  if (result.calibrated_ground_y_mm) {
    json["ground"] = {{"source", "camera"}, {"y_mm", *result.calibrated_ground_y_mm}};
  }
  if (result.start_frame > 0) json["start_frame"] = result.start_frame;
  if (result.person_region) {
    const PersonRegionOptions& region = *result.person_region;
    json["person_region"] = {{"start_margin", region.start_margin},
                             {"margin", region.margin},
                             {"min_present_fraction", region.min_present_fraction}};
  }
  if (result.person_follower) {
    const PersonFollowerOptions& f = *result.person_follower;
    json["person_follower"] = {{"search_margin", f.search_margin},
                               {"iterations", f.iterations},
                               {"max_shift", f.max_shift},
                               {"velocity_gain", f.velocity_gain},
                               {"min_fill", f.min_fill},
                               {"colour_model", f.colour_model},
                               {"others_memory", f.others_memory},
                               {"min_purity_ratio", f.min_purity_ratio},
                               {"max_coast_frames", f.max_coast_frames}};
  }
  if (result.person_box_term) {
    const PersonBoxTermOptions& b = *result.person_box_term;
    json["person_box_term"] = {
        {"weight", b.weight}, {"half_width", b.half_width}, {"half_height", b.half_height}};
  }
  json["init"] = result.init_search ? "auto" : "file";
  if (result.init_search) {
    json["init_search"] = {{"candidates", result.init_search->candidates},
                           {"best_candidate_cost", result.init_search->best_candidate_cost},
                           {"refined_costs", result.init_search->refined_costs},
                           {"frames_before_person", result.frames_before_person}};
  }
  if (result.body_estimate) {
    json["body_estimate"] = result.body_estimate->ToJson();
    json["body_estimate"]["placement_depth_scale"] = result.placement_depth_scale;
  }
  if (result.calibration) {
    json["subject_calibration"] = result.calibration->ToJson();
    json["subject_calibration"]["placement_depth_scale"] = result.placement_depth_scale;
  }
  json["trajectory_smoothing"] =
      result.smoothing ? SmoothingJson(*result.smoothing, result.person_region.has_value())
                       : nlohmann::json(nullptr);
  json["pose_smoothing"] = result.pose_smoothing
                               ? nlohmann::json{{"sd_s", result.pose_smoothing->sd_s},
                                                {"heading", result.pose_smoothing->heading}}
                               : nlohmann::json(nullptr);
  // Present only when the causal filter ran.
  if (result.online_filter) {
    const OnlineFilterOptions& o = *result.online_filter;
    json["online_filter"] = {
        {"along_ray_sd_mm", o.along_ray_sd_mm},
        {"across_ray_sd_mm", o.across_ray_sd_mm},
        {"acceleration_sd_mm_s2", o.acceleration_sd_mm_s2},
        {"speed_sd_mm_s", FiniteOrNull(o.speed_sd_mm_s)},
        {"placement_along_ray_sd_mm", FiniteOrNull(o.placement_along_ray_sd_mm)},
        {"placement_across_ray_sd_mm", o.placement_across_ray_sd_mm},
        {"track_depth_drift_mm", o.track_depth_drift_mm},
        {"feedback_floor_sd_mm", FiniteOrNull(o.feedback_floor_sd_mm)}};
  }
  json["heading_guide"] =
      result.heading_guide ? HeadingGuideJson(*result.heading_guide) : nlohmann::json(nullptr);
  nlohmann::json list = nlohmann::json::array();
  for (const FrameResult& frame : result.frames) {
    list.push_back(FrameJson(frame));
    AddPersonView(frame, &list.back());
  }
  json["frames"] = list;
  const double mean_ms = result.MeanMsPerFrame();
  json["timing"] = {{"mean_ms_per_frame", mean_ms},
                    {"frames_per_second", mean_ms > 0 ? 1000.0 / mean_ms : 0.0}};
  json["frames_person_absent"] = result.PersonAbsentFrames();
  json["frames_foreground_everywhere"] = result.ForegroundEverywhereFrames();
  return json;
}

MarkerTable TrackMarkers(const TrackResult& result) {
  MarkerTable table;
  table.marker_names = MarkerNames();
  for (const FrameResult& frame : result.frames) {
    table.AddFrame(frame.frame, frame.markers.ToVector());
  }
  return table;
}

void WriteTrackOutputs(const TrackResult& result, const BodyModel& body,
                       const std::string& out_dir) {
  StagedDirectory staged(out_dir);
  const std::filesystem::path folder = staged.path();
  WriteOutputMarker(folder, "track");  // a later track may replace the folder
  WriteMarkerCsv((folder / "markers.csv").string(), TrackMarkers(result));
  Motion motion;
  motion.skeleton = result.body_estimate ? result.body_estimate->skeleton : body.skeleton();
  motion.fps = result.fps;
  const PoseParameterization& pose = body.pose_parameterization();
  motion.frames.resize(static_cast<Eigen::Index>(result.frames.size()), pose.NumChannels());
  Eigen::VectorXd channels;
  for (size_t f = 0; f < result.frames.size(); ++f) {
    pose.ToChannels(result.frames[f].pose, &channels);
    motion.frames.row(static_cast<Eigen::Index>(f)) = channels.transpose();
  }
  WriteBvh((folder / "poses.bvh").string(), motion);
  WriteJsonFile((folder / "track.json").string(), TrackJson(result));
  if (result.auto_camera) {
    WriteCameraYaml((folder / "camera.yaml").string(), result.auto_camera->camera);
  }
  if (result.calibration) {
    WriteSubjectJson((folder / "subject.json").string(), result.calibration->subject);
  } else if (result.body_estimate) {
    WriteSubjectJson((folder / "subject.json").string(), result.body_estimate->subject);
    WriteAsf((folder / "skeleton.asf").string(), result.body_estimate->skeleton);
  } else {
    // The body tracked as given (--subject, or the nominal body of
    // --person-height under --init auto), for `llctrack overlay`.
    WriteSubjectJson((folder / "subject.json").string(), body.subject());
  }
  staged.Commit();
}

void WriteSilhouettes(const TrackResult& result, const std::string& out_dir) {
  StagedDirectory staged(out_dir);
  const std::filesystem::path folder = staged.path();
  WriteOutputMarker(folder, "track");  // the guard of a later track accepts it
  for (const FrameResult& frame : result.frames) {
    if (frame.silhouette.empty()) continue;
    char name[32];
    std::snprintf(name, sizeof(name), "%06d.png", frame.frame);
    const std::string path = (folder / name).string();
    if (!cv::imwrite(path, frame.silhouette)) ThrowFileError(path, "cannot write the image");
  }
  staged.Commit();
}

}  // namespace llctrack
