// Fuzzes ReadAsf: any skeleton text must parse or throw llctrack::Error.
#include "fuzz_input.h"
#include "llctrack/mocap/asf_amc.h"
#include "llctrack/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  llctrack::fuzz::FuzzInputFile file(data, size, ".asf");
  try {
    (void)llctrack::ReadAsf(file.path());
  } catch (const llctrack::Error&) {
  }
  return 0;
}
