// Fuzzes ReadMarkerCsv: any input must parse or throw llctrack::Error.
#include "fuzz_input.h"
#include "llctrack/eval/marker_table.h"
#include "llctrack/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  llctrack::fuzz::FuzzInputFile file(data, size, ".csv");
  try {
    const llctrack::MarkerTable table = llctrack::ReadMarkerCsv(file.path());
    (void)llctrack::MarkerCsvText(table);
  } catch (const llctrack::Error&) {
  }
  return 0;
}
