// Fuzzes ReadCameraYaml (OpenCV FileStorage underneath): any input must give a
// validated camera or llctrack::Error.
#include "fuzz_input.h"
#include "llctrack/camera/camera.h"
#include "llctrack/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  llctrack::fuzz::FuzzInputFile file(data, size, ".yaml");
  try {
    const llctrack::Camera camera = llctrack::ReadCameraYaml(file.path());
    (void)camera.Project(Eigen::Vector3d(0, 0, 1000));
  } catch (const llctrack::Error&) {
  }
  return 0;
}
