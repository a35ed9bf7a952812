// Fuzzes ReadJsonFile and the typed accessors every JSON reader builds on.
#include "fuzz_input.h"
#include "llctrack/util/error.h"
#include "llctrack/util/json_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  llctrack::fuzz::FuzzInputFile file(data, size, ".json");
  try {
    const nlohmann::json j = llctrack::ReadJsonFile(file.path());
    (void)llctrack::RequireNumber(j, "fps", file.path());
  } catch (const llctrack::Error&) {
  }
  return 0;
}
