// Pictures and tables of a learned latent space (the paper's Fig. 3): the
// training poses' latent points g coloured by their most responsible factor
// analyzer, with each latent cluster's 2-sigma ellipse.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "llctrack/learn/latent_model.h"

namespace llctrack {

// The cluster of every row of `poses` (N x D): argmax_s r_ns, the MFA
// responsibility (LatentModel::PoseResponsibilities).
std::vector<int> MostResponsibleCluster(const LatentModel& model, const Eigen::MatrixXd& poses);

// One panel per pair of latent axes (for d' = 3: (1,2), (1,3), (2,3)), the
// points `latent` (N x d') coloured by `cluster` (N values in [0, S)), and
// the 2-sigma ellipse of every cluster's covariance restricted to the pair.
// Written atomically; throws llctrack::Error naming `path` when it cannot be.
// Requires d' >= 2.
void SaveLatentPlot(const std::string& path, const LatentModel& model,
                    const Eigen::MatrixXd& latent, const std::vector<int>& cluster);

// CSV with header "frame,clip,cluster,g1,...,gd'": one row per training
// frame, `clip_of_row` naming each row's source clip (N values). Written
// atomically.
void WriteLatentCsv(const std::string& path, const Eigen::MatrixXd& latent,
                    const std::vector<int>& cluster, const std::vector<std::string>& clip_of_row);

}  // namespace llctrack
