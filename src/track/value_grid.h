// The points of a 1-D search grid. Internal to src/track.
#pragma once

#include <cmath>
#include <vector>

namespace llctrack {

// min, min + step, ... up to max (inclusive within 1e-9 steps), each point
// computed from its index, so a point reads as the grid's own value (0.85,
// not a sum of steps). Needs step > 0 and max >= min.
inline std::vector<double> ValueGrid(double min, double max, double step) {
  std::vector<double> grid;
  const int steps = static_cast<int>(std::floor((max - min) / step + 1e-9));
  for (int i = 0; i <= steps; ++i) grid.push_back(min + i * step);
  return grid;
}

}  // namespace llctrack
