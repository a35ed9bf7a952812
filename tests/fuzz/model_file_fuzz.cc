// Fuzzes the model file (docs/formats/model.md): ReadModelFile + LoadModel on
// the raw bytes, then — when the bytes are a JSON object with a "sections"
// array — the same with the checksum repaired, so the section readers
// (pose, latent, training, gplvm) see every mutation. Any input must load or
// throw llctrack::Error: no crash, hang, leak, huge allocation or undefined
// behaviour.
#include <string>

#include "fuzz_input.h"
#include "llctrack/learn/gplvm.h"
#include "llctrack/learn/model_file.h"
#include "llctrack/util/error.h"
#include "model_checksum.h"

namespace {

void LoadEverySection(const std::string& path) {
  try {
    const llctrack::ModelFile file = llctrack::ReadModelFile(path);
    if (const llctrack::ModelSection* gplvm = file.Find(llctrack::kGplvmSectionName)) {
      try {
        (void)llctrack::Gplvm::FromJson(gplvm->content, path);
      } catch (const llctrack::Error&) {
      }
    }
    (void)llctrack::FromModelFile(file, path);
  } catch (const llctrack::Error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  {
    llctrack::fuzz::FuzzInputFile raw(data, size, ".json");
    LoadEverySection(raw.path());
  }
  nlohmann::json document = llctrack::fuzz::ParseOrDiscard(data, size);
  if (!document.is_object() || !document.contains("sections")) return 0;
  document["checksum"] = llctrack::fuzz::ModelSectionsChecksum(document["sections"]);
  const std::string repaired = document.dump();
  llctrack::fuzz::FuzzInputFile file(reinterpret_cast<const uint8_t*>(repaired.data()),
                                     repaired.size(), ".json");
  LoadEverySection(file.path());
  return 0;
}
