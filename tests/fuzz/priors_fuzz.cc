// Fuzzes the motion priors reader (the model's "priors" section, or a
// --priors file; docs/formats/model.md): LoadMotionPriors on the raw bytes,
// then the conversion to other frame rates that the tracker makes. Any input
// must load or throw llctrack::Error: no crash, hang, leak, huge allocation
// or undefined behaviour.
#include "fuzz_input.h"
#include "llctrack/track/motion_priors.h"
#include "llctrack/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  llctrack::fuzz::FuzzInputFile file(data, size, ".json");
  try {
    const llctrack::MotionPriors priors = llctrack::LoadMotionPriors(file.path());
    for (double interval_s : {1.0 / 30.0, 1.0 / 25.0, 0.1}) (void)priors.ForInterval(interval_s);
  } catch (const llctrack::Error&) {
  }
  return 0;
}
