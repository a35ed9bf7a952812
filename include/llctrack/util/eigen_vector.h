// Eigen vectors as std::vector<double>, for JSON (nlohmann converts std::vector, not Eigen) and
// other std-container interfaces.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace llctrack {

// The values of `v` in order, v.size() of them. Binds any vector expression with contiguous
// storage (a VectorXd, a column of a column-major matrix) without a copy; others are evaluated
// first.
inline std::vector<double> ToStdVector(const Eigen::Ref<const Eigen::VectorXd>& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

}  // namespace llctrack
