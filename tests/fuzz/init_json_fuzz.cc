// Fuzzes ReadInitJson against the pose parameterisation of the bundled CMU
// training skeleton.
#include "fuzz_input.h"
#include "llctrack/body/init_pose.h"
#include "llctrack/body/pose_vector.h"
#include "llctrack/mocap/asf_amc.h"
#include "llctrack/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const llctrack::PoseParameterization pose = llctrack::PoseParameterization::ForSkeleton(
      llctrack::ReadAsf(LLCTRACK_SOURCE_DIR "/assets/cmu/amc/07/07.asf"));
  llctrack::fuzz::FuzzInputFile file(data, size, ".json");
  try {
    (void)llctrack::ReadInitJson(file.path(), pose);
  } catch (const llctrack::Error&) {
  }
  return 0;
}
