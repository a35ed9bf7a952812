// Fuzzes ReadTsaiXml and CameraFromTsai (camera-import --tsai): any XML must
// give a validated camera or llctrack::Error. A coarse fit grid keeps each
// input fast; the grid's spacing does not change which inputs are refused.
#include "fuzz_input.h"
#include "llctrack/camera/tsai_import.h"
#include "llctrack/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  llctrack::fuzz::FuzzInputFile file(data, size, ".xml");
  try {
    const llctrack::TsaiCamera tsai = llctrack::ReadTsaiXml(file.path());
    llctrack::TsaiImportOptions options;
    options.fit_grid_step_px = 64.0;
    (void)llctrack::CameraFromTsai(tsai, file.path(), options);
  } catch (const llctrack::Error&) {
  }
  return 0;
}
