#include "llctrack/util/eigen_vector.h"

#include <gtest/gtest.h>

namespace llctrack {
namespace {

TEST(EigenVectorTest, KeepsEveryValueInOrder) {
  Eigen::VectorXd v(4);
  v << 1.5, -2.0, 0.0, 1e-300;
  EXPECT_EQ(ToStdVector(v), (std::vector<double>{1.5, -2.0, 0.0, 1e-300}));
  EXPECT_TRUE(ToStdVector(Eigen::VectorXd()).empty());
}

TEST(EigenVectorTest, TakesColumnsAndStridedRowsOfAMatrix) {
  Eigen::MatrixXd m(2, 3);  // column-major: a column is contiguous, a row is not
  m << 1, 2, 3, 4, 5, 6;
  EXPECT_EQ(ToStdVector(m.col(1)), (std::vector<double>{2, 5}));
  EXPECT_EQ(ToStdVector(m.row(1).transpose()), (std::vector<double>{4, 5, 6}));
  EXPECT_EQ(ToStdVector(m.col(2).segment(1, 1)), (std::vector<double>{6}));
}

}  // namespace
}  // namespace llctrack
