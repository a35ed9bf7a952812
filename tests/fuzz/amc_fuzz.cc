// Fuzzes ReadAmc against the bundled CMU skeleton: any motion text must parse
// or throw llctrack::Error.
#include "fuzz_input.h"
#include "llctrack/mocap/asf_amc.h"
#include "llctrack/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const llctrack::Skeleton skeleton =
      llctrack::ReadAsf(LLCTRACK_SOURCE_DIR "/assets/cmu/amc/07/07.asf");
  llctrack::fuzz::FuzzInputFile file(data, size, ".amc");
  try {
    (void)llctrack::ReadAmc(file.path(), skeleton);
  } catch (const llctrack::Error&) {
  }
  return 0;
}
