// Fuzzes ReadPersonBoxes (camera-import --check-boxes, PETS 2009 annotation
// XML): any input must give boxes or llctrack::Error.
#include "fuzz_input.h"
#include "llctrack/eval/person_boxes.h"
#include "llctrack/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  llctrack::fuzz::FuzzInputFile file(data, size, ".xml");
  try {
    (void)llctrack::ReadPersonBoxes(file.path());
  } catch (const llctrack::Error&) {
  }
  return 0;
}
