#include "llctrack/mocap/skeleton.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace llctrack {
namespace {

Joint JointWith(std::vector<ChannelType> channels, const Eigen::Matrix3d& axis) {
  Joint joint;
  joint.name = "j";
  joint.channels = std::move(channels);
  joint.axis_from_rest = axis;
  return joint;
}

const ChannelType X = ChannelType::kXRotation, Y = ChannelType::kYRotation,
                  Z = ChannelType::kZRotation;

TEST(SetJointLocalRotation, InvertsJointLocalRotationForEveryOrder) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-170, 170);
  const Eigen::Matrix3d axis =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const std::vector<std::vector<ChannelType>> orders = {{Z, Y, X}, {Z, X, Y}, {X, Y, Z},
                                                        {Y, X, Z}, {Z, X, Z}, {X, Y, X}};
  for (const auto& order : orders) {
    const Joint joint = JointWith(order, axis);
    for (int trial = 0; trial < 20; ++trial) {
      const double values[3] = {angle(rng), angle(rng) / 2, angle(rng)};
      const Eigen::Matrix3d local = JointLocalRotation(joint, values);
      double solved[3];
      SetJointLocalRotation(joint, local, solved);
      EXPECT_LT((JointLocalRotation(joint, solved) - local).norm(), 1e-9);
    }
  }
}

TEST(SetJointLocalRotationNear, PicksTheEquivalentNearestTheReference) {
  const Joint joint = JointWith({Z, Y, X}, Eigen::Matrix3d::Identity());
  const double values[3] = {179, 10, 5};
  const Eigen::Matrix3d local = JointLocalRotation(joint, values);
  double out[3];
  const double near_positive[3] = {178, 10, 5};
  SetJointLocalRotationNear(joint, local, near_positive, out);
  EXPECT_NEAR(out[0], 179, 1e-9);
  const double near_negative[3] = {-182, 10, 5};
  SetJointLocalRotationNear(joint, local, near_negative, out);
  EXPECT_NEAR(out[0], -181, 1e-9);
  // The other Euler solution (a + 180, 180 - b, c + 180) when the reference
  // is next to it.
  const double near_second[3] = {359, 170, 185};
  SetJointLocalRotationNear(joint, local, near_second, out);
  EXPECT_NEAR(out[0], 359, 1e-9);
  EXPECT_NEAR(out[1], 170, 1e-9);
  EXPECT_NEAR(out[2], 185, 1e-9);
  EXPECT_LT((JointLocalRotation(joint, out) - local).norm(), 1e-9);
}

TEST(SetJointLocalRotationNear, KeepsTranslationsAndHandlesOneAxis) {
  const Joint joint = JointWith({ChannelType::kXPosition, X}, Eigen::Matrix3d::Identity());
  const double values[2] = {12, 190};
  const double reference[2] = {0, 185};
  double out[2] = {7, 0};
  SetJointLocalRotationNear(joint, JointLocalRotation(joint, values), reference, out);
  EXPECT_EQ(out[0], 7);
  EXPECT_NEAR(out[1], 190, 1e-9);
}

}  // namespace
}  // namespace llctrack
