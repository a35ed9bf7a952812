// The hypotheses one MHT Update scores per mode, and the batch helpers its
// steps share (src/track/mht.cc, src/track/mht_ray_search.cc). Internal to
// src/track.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <vector>

#include "llctrack/track/mht.h"

namespace llctrack {

// Every hypothesis scored for one mode during one Update.
struct MhtTracker::ModeSamples {
  Eigen::MatrixXd states;    // StateDims x n
  Eigen::VectorXd costs;     // n, likelihood costs
  Eigen::VectorXd energies;  // n, -log posterior up to a constant (see Energies)
};

namespace mht_internal {

inline void AppendColumns(const Eigen::MatrixXd& extra, Eigen::MatrixXd* matrix) {
  const Eigen::Index old_cols = matrix->cols();
  matrix->conservativeResize(extra.rows(), old_cols + extra.cols());
  matrix->rightCols(extra.cols()) = extra;
}

inline void AppendValues(const Eigen::VectorXd& extra, Eigen::VectorXd* vector) {
  const Eigen::Index old_size = vector->size();
  vector->conservativeResize(old_size + extra.size());
  vector->tail(extra.size()) = extra;
}

}  // namespace mht_internal
}  // namespace llctrack
