// One entry point for reading motion capture files of any supported format.
#pragma once

#include <string>

#include "llctrack/mocap/bvh.h"
#include "llctrack/mocap/skeleton.h"

namespace llctrack {

struct MotionReadOptions {
  // ASF skeleton for an .amc file; empty = found beside it (FindAsfForAmc).
  std::string asf_path;
  // Options of the BVH reader (unit detection).
  BvhReadOptions bvh;
  // Frame rate to resample to (ResampleMotion); 0 = keep the file's.
  double target_fps = 0;
};

// Reads a .bvh (ReadBvh) or .amc (ReadAsfAmc, at 120 fps) file, chosen by the
// extension (case-insensitive), then resamples when options.target_fps > 0.
// Throws llctrack::Error for other extensions or malformed files.
Motion ReadMotionFile(const std::string& path, const MotionReadOptions& options = {});

}  // namespace llctrack
