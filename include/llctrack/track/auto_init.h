// Automatic initialisation (`llctrack track --init auto`), beyond the paper,
// whose set-up assumes the frame-0 pose is given.
//
//  1. Candidates: every LLC cluster centre's pose (LatentModel::Reconstruct
//     of kappa_s) at `headings` evenly spaced headings, each with its pelvis
//     placed from the silhouette and the calibration (PelvisFromSilhouette).
//     All S x headings candidates are scored in one batch.
//  2. The best `keep` candidates are refined by the MHT's own machinery
//     (track/mht.h) on frame 0 with static dynamics: `refine_rounds` MHT
//     updates whose pelvis and heading spreads shrink geometrically, so the
//     depth guess (the least certain part of a monocular placement) and the
//     heading are settled by the likelihood.
// The result is the best refined state, as a PoseState.
#pragma once

#include <Eigen/Core>
#include <random>
#include <string>
#include <vector>

#include "llctrack/body/body_model.h"
#include "llctrack/learn/latent_model.h"
#include "llctrack/likelihood/observation.h"
#include "llctrack/track/hypothesis_cost.h"
#include "llctrack/track/mht.h"

namespace llctrack {

struct AutoInitOptions {
  int headings = 12;      // candidate headings, 2 pi / headings apart
  int keep = 6;           // candidates refined
  int refine_rounds = 8;  // MHT updates on frame 0
  // Spreads of the first refinement round, multiplied by `shrink` per round.
  double pelvis_sd_mm = 150.0;
  double heading_sd_rad = 0.3;
  double shrink = 0.7;

  bool Check(std::string* error) const;
};

// World position (mm) of the pelvis that makes a body in `pose` (pelvis and
// heading of `pose` are replaced) project onto the silhouette's bounding
// box: its depth along the viewing ray makes the projected body as tall as
// the box (bisection; the projected height falls monotonically with depth),
// and the ray is moved until the projected body is centred on the box. The
// box is the observation's frame_box_px when it has one (finer), else the
// bounding box of its likelihood-resolution silhouette.
// Throws llctrack::Error when the observation's silhouette is empty.
Eigen::Vector3d PelvisFromSilhouette(const Observation& observation, const BodyModel& body,
                                     const PoseState& pose);

// What the search did, for track.json's init_search.
struct AutoInitReport {
  int candidates = 0;                 // S x headings candidates scored in step 1
  double best_candidate_cost = 0.0;   // the lowest of their costs
  std::vector<double> refined_costs;  // the best cost after each refinement round
};

// Steps 1-2 above; the refinement runs MhtTrackers with `mht`'s sample
// counts and temperature (its modes and spreads set per round). `cost` must decode LLC latent
// points (an LlcDecoder over `latent`). Throws llctrack::Error when the silhouette is empty or the
// options fail Check().
PoseState AutoInitialize(const Observation& observation, const BodyModel& body,
                         const LatentModel& latent, HypothesisCost* cost,
                         const AutoInitOptions& options, const MhtOptions& mht,
                         std::mt19937_64& rng, AutoInitReport* report = nullptr);
// The same search, its result as the tracker state (pelvis, heading, g) in
// `cost`'s coordinates: for the MHT's search of a lost track
// (MhtRedetectionOptions::lost_ratio).
Eigen::VectorXd AutoInitializeState(const Observation& observation, const BodyModel& body,
                                    const LatentModel& latent, HypothesisCost* cost,
                                    const AutoInitOptions& options, const MhtOptions& mht,
                                    std::mt19937_64& rng, AutoInitReport* report = nullptr);

}  // namespace llctrack
