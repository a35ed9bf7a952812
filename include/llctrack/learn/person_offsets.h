// Training clips of several persons: each person's posture offset removed
// before learning.
//
// Persons differ in the mean of their pose vectors y (body/pose_vector.h): how
// far the pelvis is pitched, how much the back bends, how the arms hang. When
// that offset is larger than the spread of one person's walk between
// neighbouring frames, no LLE neighbourhood (learn/lle.h) joins two persons,
// the MFA gives each person components of its own, and the LLC latent space
// falls apart into one region per person. Moving every person's mean pose onto
// the persons' common mean keeps each person's walk, its deviations about its
// own mean, and gives the model one posture, the average person's
// (docs/decisions/learn_person_offsets.md).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "llctrack/body/pose_vector.h"
#include "llctrack/learn/training_data.h"

namespace llctrack {

// The person of every clip, numbered 0, 1, ... in order of first appearance:
// clips whose skeletons have the same joints (names, parents) and the same
// bone offsets (to 1e-6 mm) are one person, as every clip of a CMU subject is
// read with that subject's .asf and a BVH capture carries its performer's
// skeleton.
std::vector<int> PersonOfEachClip(const std::vector<MotionClip>& clips);

// The training person each latent cluster belongs to: of the frames whose
// most responsible cluster is s (frame_cluster, values in [0, clusters)),
// the person (frame_person, values >= 0, one per frame) with most of them,
// the lower person number on a tie; a cluster no frame is most responsible
// for belongs to person 0. `clusters` values, each in [0, persons).
std::vector<int> ClusterPersons(const std::vector<int>& frame_cluster,
                                const std::vector<int>& frame_person, int clusters);

// One D-vector per clip (radians), to be added to every pose vector of that
// clip: c - m_p, where m_p is the mean pose vector (pose.PoseMatrix rows) over
// every frame of the clip's person p and c the mean of the persons' m_p, each
// person weighted alike. Empty when the clips are of one person (nothing to
// remove), so a one-person training set is learned exactly as given.
std::vector<Eigen::VectorXd> PersonPostureOffsets(const PoseParameterization& pose,
                                                  const std::vector<MotionClip>& clips);

}  // namespace llctrack
