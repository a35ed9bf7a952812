// Fuzzes ReadSubjectJson: any input must give a valid subject or llctrack::Error.
#include "fuzz_input.h"
#include "llctrack/body/subject.h"
#include "llctrack/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  llctrack::fuzz::FuzzInputFile file(data, size, ".json");
  try {
    (void)llctrack::ReadSubjectJson(file.path());
  } catch (const llctrack::Error&) {
  }
  return 0;
}
