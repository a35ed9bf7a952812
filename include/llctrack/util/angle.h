// Angles in radians: wrapping to one turn, and unwrapping next to a
// reference so that a sequence of angles stays continuous.
#pragma once

#include <cmath>

namespace llctrack {

// `radians` wrapped to [-pi, pi].
inline double WrapAngle(double radians) { return std::remainder(radians, 2.0 * M_PI); }

// The angle equal to `radians` modulo a full turn that lies within half a
// turn of `reference`.
inline double UnwrapNear(double radians, double reference) {
  return reference + WrapAngle(radians - reference);
}

}  // namespace llctrack
