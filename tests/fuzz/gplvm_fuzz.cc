// Fuzzes the GPLVM readers (docs/formats/gplvm.md): Gplvm::Load on the raw
// bytes (format, version, CRC-32), and Gplvm::FromJson directly on the
// "model" object, which the CRC would otherwise shield from mutations. A
// model that loads must also predict at one latent point without a crash.
#include <Eigen/Core>

#include "fuzz_input.h"
#include "llctrack/learn/gplvm.h"
#include "llctrack/util/error.h"
#include "model_checksum.h"

namespace {

void Exercise(const llctrack::Gplvm& model) {
  const Eigen::MatrixXd origin = Eigen::MatrixXd::Zero(1, model.LatentDims());
  (void)model.MeanPose(origin);
  (void)model.PredictiveVariance(origin);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  llctrack::fuzz::FuzzInputFile file(data, size, ".json");
  try {
    Exercise(llctrack::Gplvm::Load(file.path()));
  } catch (const llctrack::Error&) {
  }
  const nlohmann::json document = llctrack::fuzz::ParseOrDiscard(data, size);
  if (!document.is_object() || !document.contains("model")) return 0;
  try {
    Exercise(llctrack::Gplvm::FromJson(document["model"], file.path()));
  } catch (const llctrack::Error&) {
  }
  return 0;
}
