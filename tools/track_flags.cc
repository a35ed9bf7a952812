// track's flags (llctrack track --help), each bound to a TrackArgs field.
#include <string>

#include "flags.h"
#include "track_args.h"

namespace llctrack::tools {
namespace {

// --NAME-placement-sd and --NAME-placement-across-sd: the sds (mm) along and
// across the viewing ray of the MHT's silhouette placements, a second
// measurement of the pelvis that a trajectory stage (`stage`, e.g. "mht,
// offline") smooths or filters (`filtered`: "smoothed" or "filtered");
// `decision` is the note that says why.
void AddPlacementSdFlags(CLI::App* cmd, const std::string& name, const std::string& stage,
                         const std::string& filtered, const std::string& decision, double* along,
                         double* across) {
  cmd->add_option("--" + name + "-placement-sd", *along,
                  stage + ": the silhouette placements' sd along the viewing ray, mm, as a " +
                      "second measurement of the " + filtered + " pelvis ('inf': not used; " +
                      decision + ")")
      ->capture_default_str()
      ->check(PositiveOrInfinite());
  cmd->add_option("--" + name + "-placement-across-sd", *across,
                  stage + ": the placements' sd across the viewing ray, mm")
      ->capture_default_str()
      ->check(InRange(1.0, 100000.0));
}

}  // namespace

void AddTrackOptions(CLI::App* cmd, TrackArgs* args) {
  TrackOptions* options = &args->options;
  cmd->add_option("--model", args->model, "model file from llctrack learn")->required();
  cmd->add_option("--video", args->video, "the video to track")->required();
  cmd->add_option("--camera", args->camera,
                  "its calibration (camera.yaml), or 'auto': a camera of the image size and "
                  "--fov, its height and tilt estimated from the walker's silhouettes on a flat "
                  "ground and --person-height (needs --init auto; written to OUT/camera.yaml)")
      ->required();
  cmd->add_option("--fov", args->auto_camera.horizontal_fov_deg,
                  "with --camera auto: the horizontal field of view, degrees (a phone's main "
                  "lens)")
      ->capture_default_str()
      ->check(InRange(10.0, 150.0));
  cmd->add_option("--subject", args->subject,
                  "the subject's body shape (subject.json); without it the body is estimated "
                  "from --person-height and --skeleton's proportions, measured on frame 0");
  cmd->add_option("--person-height", options->init.body_estimation.person_height_mm,
                  "without --subject (and with --camera auto): the person's height, mm "
                  "(default 1700)");
  cmd->add_option("--body-radius-margin", options->init.body_estimation.radii.radius_margin,
                  "without --subject: the estimated body's radii are the ones fitted on frame 0 "
                  "times this (docs/decisions/track_body_estimation.md)")
      ->capture_default_str()
      ->check(InRange(0.5, 2.0));
  cmd->add_flag("--body-fit-lengths", options->init.body_estimation.fit_lengths,
                "without --subject: also fit the lengths of the legs, torso, neck and head, and "
                "arms on frame 0, one factor each in [0.85, 1.15] of the average proportions "
                "(off by default; docs/decisions/track_body_estimation.md)");
  cmd->add_flag("--body-fit-hips", options->init.body_estimation.fit_hip_directions,
                "without --subject: also fit the rest direction of the hip joints (pelvis to "
                "hip) on frame 0, one mirrored angle in [-15, 15] degrees (off by default; "
                "docs/decisions/track_body_estimation.md)");
  cmd->add_option("--init", args->init,
                  "the frame-0 pose (init.json), or 'auto' to search for it on the first frame "
                  "showing the whole person (earlier frames are left out)")
      ->required();
  cmd->add_option_function<std::string>(
      "--method",
      [options](const std::string& name) { options->method = ParseTrackMethod(name, "--method"); },
      "mht (default), pf, apf or gplvm-pf");
  cmd->add_option("--likelihood", options->frame.likelihood,
                  "raster (batched OSMesa rendering) or analytic (projected outlines)")
      ->capture_default_str();
  cmd->add_option_function<std::string>(
      "--analytic-model",
      [options](const std::string& name) {
        options->frame.likelihood_options.analytic_model =
            ParseAnalyticModel(name, "--analytic-model");
      },
      "with --likelihood analytic: exact (default: projected cylinder outlines, exact "
      "visibility) or fast (projected trapezoids, cheap visibility, every 4th observed edge "
      "pixel; other costs, docs/decisions/likelihood_speed.md)");
  cmd->add_option("--background", args->background,
                  "image of the empty scene; default: the temporal median of 63 frames spread "
                  "over the video (as llctrack background)");
  cmd->add_option("--seed", options->frame.seed, "random seed (default 1): same seed, same track")
      ->check(SeedValue());
  cmd->add_option("--frames", options->max_frames, "track only the first N frames")
      ->check(InRange(0, 10000000));
  cmd->add_option("--start-frame", args->start_frame,
                  "the video frame (0-based) to start tracking at; --init is that frame's pose, "
                  "and every output keeps the video's frame numbers (default 0, or with --boxes "
                  "the person's first annotated frame)")
      ->check(InRange(0, 10000000));
  cmd->add_option("--person-box", args->person_box,
                  "x,y,w,h: the tracked person's box in the start frame, pixels; the silhouette "
                  "is then cut to that person's region, followed on the foreground frame to frame "
                  "(by its motion and colours)");
  cmd->add_option("--boxes", args->boxes,
                  "a PETS 2009 box file (XML): with --person, the person's box in the start "
                  "frame is the start region (later frames' boxes are not read)");
  cmd->add_option("--person", args->person, "with --boxes: the tracked person's object id")
      ->check(InRange(0, 100000000));
  cmd->add_option("--person-margin", options->person.region.margin,
                  "with a person box: each frame's region is the followed person's box grown by "
                  "this x its height on every side")
      ->capture_default_str()
      ->check(InRange(0.0, 10.0));
  cmd->add_option("--person-box-weight", options->frame.person_box.weight,
                  "with a person box: the cost of a pelvis that projects outside the followed "
                  "box's central ellipse (weight x the squared excess, in its radii); 0 is off")
      ->capture_default_str()
      ->check(InRange(0.0, 1000.0));
  cmd->add_option("--write-masks", args->write_masks,
                  "also write the silhouette the tracker used for each frame, at the likelihood "
                  "resolution, as DIR/NNNNNN.png (the video's frame number)");
  cmd->add_option("--fps", options->fps,
                  "the video's frame rate, frames/s, when the container's is wrong (default: "
                  "the container's)")
      ->check(InRange(0.001, 1000.0));
  cmd->add_option_function<std::string>(
         "--resolution",
         [options](const std::string& text) {
           const cv::Size size = ParseResolution(text, "--resolution");
           options->SetResolution(size.width, size.height);
         },
         "likelihood resolution")
      ->default_str(std::to_string(options->observation.width) + "x" +
                    std::to_string(options->observation.height));
  cmd->add_option("--out", args->out, "output folder (replaced atomically)")->required();
  cmd->add_option("--skeleton", args->skeleton,
                  "the subject's skeleton: .asf, or a mocap file on it (default: the one the "
                  "clip's manifest.json names)");
  cmd->add_option("--gplvm", args->gplvm, "GPLVM file for gplvm-pf (default: the model's section)");
  cmd->add_option("--priors", args->priors,
                  "motion priors JSON (default: the model's 'priors' section)");
  cmd->add_option("--threads", args->threads,
                  "worker threads (default: all cores); with 2 or more the raster likelihood "
                  "draws on 2 threads")
      ->check(InRange(0, 1024));
  cmd->add_flag(
      "--calibrate-subject", options->init.calibrate_subject,
      "with --init FILE: first measure the body's radii and head length on frame 0 at the "
      "given pose, and the silhouette placement's depth scale (written to OUT/subject.json "
      "and track.json)");
  cmd->add_flag("--suppress-shadows", args->suppress_shadows,
                "drop cast shadows from the silhouette (darker pixels of the background's "
                "colour); by default only with --camera auto (footage as filmed), as it also "
                "drops the person's own dark grey parts, e.g. shoes on a grey floor");
  cmd->add_flag("--keep-shadows", args->keep_shadows,
                "keep cast shadows in the silhouette, also with --camera auto");
  cmd->add_flag_callback(
      "--no-ground-contact", [options] { options->frame.ground_contact = false; },
      "let hypotheses float: by default every pose stands on the camera file's ground_plane, "
      "or without one on the ground of the initial pose (its lowest point); use for stairs, "
      "slopes or running");
  cmd->add_option("--ground-adapt", options->methods.mht_ground_adapt.probe_mm,
                  "mht, with ground contact: after each measured frame the estimate is scored on "
                  "the ground moved by -MM, 0 and +MM and the next frame's ground moves towards "
                  "the best (a floor that is not level along the walk); 0 = off; off in "
                  "--mht-variant paper (docs/decisions/track_ground_adapt.md)")
      ->check(InRange(0.0, 1000.0))
      ->capture_default_str();
  cmd->add_option("--ground-adapt-step", options->methods.mht_ground_adapt.max_step_mm,
                  "mht --ground-adapt: the ground's largest change per frame, mm")
      ->check(InRange(0.01, 1000.0))
      ->capture_default_str();
  cmd->add_option("--ground-adapt-max", options->methods.mht_ground_adapt.max_offset_mm,
                  "mht --ground-adapt: the ground's largest distance from the initial one, mm")
      ->check(InRange(0.0, 10000.0))
      ->capture_default_str();
  cmd->add_flag_callback(
      "--no-smooth", [options] { options->passes.smooth_trajectory = false; },
      "write the tracker's own per-frame pelvis: by default the pelvis trajectory is "
      "smoothed over the whole video (its depth along the viewing ray follows the walk's "
      "bearings); also turns the heading guide and the pose smoothing off");
  TrajectorySmootherOptions* smoother = &options->passes.smoother;
  AddPlacementSdFlags(cmd, "smooth", "mht, offline", "smoothed",
                      "docs/decisions/track_smoothing.md", &smoother->placement_along_ray_sd_mm,
                      &smoother->placement_across_ray_sd_mm);
  cmd->add_option(
         "--smooth-pace-change-gain", smoother->pace_change_min_gain,
         "offline: the smoother also tries dynamics for a walker who starts from "
         "standing (a changing pace) and keeps them when the measurements' log-likelihood gains "
         "more than this many nats ('inf': not tried; docs/decisions/track_smoothing.md)")
      ->capture_default_str()
      ->check(PositiveOrInfinite());
  cmd->add_option("--smooth-pace-change-accel", smoother->pace_change_acceleration_sd_mm_s2,
                  "offline: the changing-pace dynamics' acceleration noise, mm/s^2")
      ->capture_default_str()
      ->check(InRange(1.0, 100000.0));
  cmd->add_option("--smooth-pace-change-drift", smoother->pace_change_drift_mm_s,
                  "offline: the changing-pace dynamics' pace random walk, mm/s per sqrt(s)")
      ->capture_default_str()
      ->check(InRange(0.0, 100000.0));
  cmd->add_option("--smooth-pace-change-s", smoother->pace_change_s,
                  "offline: the changing-pace dynamics cover the video's first this many seconds")
      ->capture_default_str()
      ->check(InRange(0.0, 100000.0));
  cmd->add_option("--smooth-box-sd", smoother->box_along_ray_sd_mm,
                  "offline, with --person-box: the followed box's foot point on the calibrated "
                  "ground as a measurement of the smoothed pelvis, its sd along the viewing ray, "
                  "mm ('inf': not used; docs/decisions/track_smoothing_person_box.md)")
      ->capture_default_str()
      ->check(PositiveOrInfinite());
  cmd->add_option("--smooth-box-across-sd", smoother->box_across_ray_sd_mm,
                  "offline: the followed box's foot point's sd across the viewing ray, mm")
      ->capture_default_str()
      ->check(InRange(1.0, 100000.0));
  cmd->add_option("--smooth-box-gate", smoother->box_gate_sd,
                  "offline: a frame whose tracked pelvis lies more than this many sds from its "
                  "followed box's foot point is left out of the smoothing ('inf': never)")
      ->capture_default_str()
      ->check(PositiveOrInfinite());
  cmd->add_option("--smooth-pose-sd", options->passes.pose_smoother.sd_s,
                  "mht, offline: after the last pass, each frame's joint angles and heading "
                  "are averaged with the neighbouring frames' by a Gaussian of this standard "
                  "deviation, seconds (0: as tracked; docs/decisions/track_pose_smoothing.md)")
      ->capture_default_str()
      ->check(InRange(0.0, 10.0));
  cmd->add_flag_callback(
      "--no-heading-guide", [options] { options->passes.guide_heading = false; },
      "mht: track once; by default, when the smoothed trajectory's direction of travel "
      "and the tracked heading disagree (a missed turn), the video is tracked again "
      "with that direction as a prior on the heading, --guided-passes times, each pass "
      "guided by the one before");
  cmd->add_flag_callback(
      "--no-mean-pose", [options] { options->frame.mean_mode_pose = false; },
      "mht: write the heaviest mode's joint angles; by default each frame's joint angles are "
      "the modes' posterior-weighted mean (track.json \"pose_estimate\"; "
      "docs/decisions/track_pose_error.md)");
  cmd->add_flag_callback(
      "--no-walker-pace", [options] { options->methods.mht.pace.enabled = false; },
      "mht: predict at the training persons' mean walking pace; by default the prediction "
      "follows the walker's own pace, estimated from the track so far (causal; "
      "docs/decisions/track_walker_pace.md)");
  cmd->add_flag_callback(
      "--mht-person-region", [options] { options->methods.mht.person_region = true; },
      "mht: with a model learned from several persons, start new modes (free slots, "
      "re-detections) only in the latent region of the heaviest mode's training person; by "
      "default at any cluster. No effect with one training person or a model file without "
      "its \"persons\" section (docs/decisions/learn_training_persons.md)");
  cmd->add_flag_callback(
      "--placement-pace", [options] { options->methods.mht.pace.from_placement = true; },
      "mht: measure the walker's pace from the silhouette placements' forward motion, which "
      "does not follow the prediction, instead of the track's own forward steps (causal; "
      "docs/decisions/track_depth_prior.md)");
  cmd->add_option("--placement-pace-min-span", options->methods.mht.pace.placement_min_span_s,
                  "mht --placement-pace: the placements measure the pace once they span this many "
                  "seconds, in [0.01, 2]; before, the track's own steps do "
                  "(docs/decisions/track_online_filter.md)")
      ->capture_default_str()
      ->check(InRange(0.01, 2.0));
  cmd->add_flag_callback(
      "--depth-prior", [options] { options->methods.redetection.depth_prior.enabled = true; },
      "mht: a causal prior on the pelvis's distance from the camera, fitted to the silhouette "
      "placements of the last 2 s (docs/decisions/track_depth_prior.md)");
  SilhouettePlacementOptions* placement = &options->methods.redetection.placement;
  cmd->add_option_function<std::string>(
         "--placement",
         [placement](const std::string& name) {
           placement->source = ParsePlacementSource(name, "--placement");
         },
         "mht: where the re-detection places the pelvis from the silhouette: height (the "
         "depth where the body is as tall as the silhouette, times the frame-0 depth scale), "
         "ground (where the body's lowest sole meets the silhouette's bottom on the ground "
         "plane; height where the feet are cut off or there is no ground) or combined (both, "
         "by --placement-height-sd and --placement-ground-sd); "
         "docs/decisions/track_ground_placement.md")
      ->default_str(PlacementSourceName(placement->source));
  cmd->add_option("--placement-height-sd", placement->height_sd_mm,
                  "mht --placement combined: the height placement's sd along the viewing ray, mm")
      ->capture_default_str()
      ->check(InRange(1.0, 10000.0));
  cmd->add_option("--placement-ground-sd", placement->ground_sd_mm,
                  "mht --placement combined: the ground placement's sd along the viewing ray, mm")
      ->capture_default_str()
      ->check(InRange(1.0, 10000.0));
  cmd->add_flag_callback(
      "--placement-frame-box", [options] { options->observation.frame_box = true; },
      "mht: the silhouette placement (and its frame-0 depth scale) reads the silhouette's "
      "bounding box at the frame's resolution (finer) instead of the likelihood's "
      "(docs/decisions/track_placement_depth_scale.md)");
  cmd->add_flag("--record-placements", placement->record,
                "mht: write each frame's height and ground placements to track.json "
                "(\"placements\"), for diagnosis; the tracking is the same");
  cmd->add_flag_callback(
      "--ray-search", [options] { options->methods.mht.ray_search.enabled = true; },
      "mht: a joint pelvis-depth and pose search each frame: the heaviest modes also seed at "
      "their prediction moved along the horizontal viewing ray (standing on the ground), the "
      "local search refines the pose there, and the prediction prior's pelvis sd along the "
      "ray is --ray-search-sd (docs/decisions/track_ray_search.md)");
  cmd->add_option("--ray-search-step", options->methods.mht.ray_search.step_mm,
                  "mht --ray-search: the offsets' spacing along the ray (mm); they are "
                  "+-1..+-2 steps")
      ->capture_default_str()
      ->check(InRange(1.0, 1000.0));
  cmd->add_option("--ray-search-sd", options->methods.mht.ray_search.ray_sd_mm,
                  "mht --ray-search: the sd of the pelvis's step from the prediction along the "
                  "horizontal ray (mm) in every sample's prior; across it, the MHT's own 10 mm")
      ->capture_default_str()
      ->check(InRange(1.0, 1000.0));
  cmd->add_flag(
      "--online", options->online,
      "causal tracking, every method: frame t's output uses frames 0..t only (no smoothing "
      "over the whole video, no heading-guided passes: the pelvis is filtered frame by frame "
      "instead, unless --no-smooth, and the MHT's heading guide reads the trajectory filtered "
      "so far, unless --no-heading-guide); needs --background and a calibrated --camera, as "
      "the learned background and --camera auto use every frame; track.json records "
      "\"online\": true");
  OnlineFilterOptions* online = &options->passes.online_filter;
  AddPlacementSdFlags(cmd, "online", "with --online", "filtered",
                      "docs/decisions/track_online_filter.md", &online->placement_along_ray_sd_mm,
                      &online->placement_across_ray_sd_mm);
  cmd->add_option("--online-depth-drift", online->track_depth_drift_mm,
                  "with --online and placements: the tracked pelvis's depth error as a random "
                  "walk of this sd, mm per sqrt(s) (0: none)")
      ->capture_default_str();
  cmd->add_option("--online-feedback-sd", online->feedback_floor_sd_mm,
                  "with --online, mht: the filter's prediction of each frame's distance from "
                  "the camera as the MHT's depth prior, its sd floor, mm ('inf': none)")
      ->capture_default_str();
  cmd->add_option_function<std::string>(
         "--mht-variant",
         [options](const std::string& name) {
           options->mht_variant = ParseMhtVariant(name, "--mht-variant");
         },
         "ours (default): the MHT as tuned here (latent-flow predictor, re-detection, mean "
         "pelvis, and offline unless --online); paper: Algorithm 2 as published (every "
         "initial mode at a cluster centre, constant-velocity latent predictor, the learned "
         "global dynamics alone, the heaviest mode as the estimate, no re-detection), always "
         "online (docs/decisions/track_mht_variant.md)")
      ->default_str("ours");
  cmd->add_option("--noise-scale", args->noise_scale,
                  "pf, apf, gplvm-pf: the diffusion per frame as a multiple of the mocap's "
                  "frame-to-frame sd (gplvm-pf: of the GPLVM trajectory's latent step sd); "
                  "default: docs/decisions/track_baseline_noise.md")
      ->check(InRange(0.0, 10.0));
  cmd->add_option("--guided-passes", options->passes.heading_guide.guided_passes,
                  "mht: how many heading-guided passes follow a missed turn (>= 1)")
      ->capture_default_str()
      ->check(InRange(1, 10));
  cmd->add_option("--retrack-deg", options->passes.heading_guide.retrack_deg,
                  "mht: a guided pass re-tracks only the frames where its guide changes the "
                  "heading by more than this (degrees), with --retrack-margin frames around "
                  "them, and keeps the pass before's elsewhere; 0: every frame")
      ->capture_default_str()
      ->check(InRange(0.0, 180.0));
  cmd->add_option("--retrack-margin", options->passes.heading_guide.retrack_margin,
                  "mht: frames re-tracked before and after each frame a guide changes")
      ->capture_default_str()
      ->check(InRange(0, 100000));
  cmd->add_option("--mht-modes", options->methods.mht.modes,
                  "mht: modes kept per frame (the paper's 10)")
      ->capture_default_str()
      ->check(InRange(1, 1000));
  cmd->add_option("--mht-seeds", options->methods.mht.seeds_per_mode,
                  "mht: seeds sampled around each predicted mode per frame, before the local "
                  "search's rounds")
      ->capture_default_str()
      ->check(InRange(1, 10000));
  cmd->add_option("--mht-search-rounds", options->methods.mht.search_rounds,
                  "mht: rounds of local search per mode after the seeds")
      ->capture_default_str()
      ->check(InRange(0, 100));
  cmd->add_option("--mht-round-samples", options->methods.mht.samples_per_round,
                  "mht: proposals per mode in each local search round")
      ->capture_default_str()
      ->check(InRange(1, 10000));
}

}  // namespace llctrack::tools
