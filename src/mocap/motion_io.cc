#include "llctrack/mocap/motion_io.h"

#include <cmath>
#include <filesystem>

#include "llctrack/mocap/asf_amc.h"
#include "llctrack/mocap/resample.h"
#include "llctrack/util/error.h"
#include "mocap/text_parse.h"

namespace llctrack {

Motion ReadMotionFile(const std::string& path, const MotionReadOptions& options) {
  if (!(options.target_fps >= 0) || !std::isfinite(options.target_fps))
    ThrowFileError(path, "target frame rate must be >= 0 (0 = keep the file's)");
  const std::string extension = std::filesystem::path(path).extension().string();
  Motion motion;
  if (mocap_internal::EqualsIgnoreCase(extension, ".bvh")) {
    motion = ReadBvh(path, options.bvh);
  } else if (mocap_internal::EqualsIgnoreCase(extension, ".amc")) {
    // Checked first: the ASF is looked for beside the AMC, and "no .asf
    // beside it" would hide that the AMC itself is missing.
    if (!std::filesystem::exists(path)) ThrowFileError(path, "no such motion file");
    motion = ReadAsfAmc(path, options.asf_path);
  } else {
    ThrowFileError(path,
                   "unsupported motion file extension '" + extension + "' (expected .bvh or .amc)");
  }
  if (options.target_fps > 0) motion = ResampleMotion(motion, options.target_fps);
  return motion;
}

}  // namespace llctrack
