#include "llctrack/experiment/folder_identity.h"

#include <string>

#include "llctrack/util/error.h"
#include "llctrack/util/json_io.h"

namespace llctrack {

void CheckOrWriteFolderIdentity(const std::filesystem::path& file, const nlohmann::json& identity,
                                const nlohmann::json& defaults) {
  if (!std::filesystem::exists(file)) {
    WriteJsonFile(file.string(), identity);
    return;
  }
  const nlohmann::json previous = ReadJsonFile(file.string());
  for (const auto& [key, value] : identity.items()) {
    const nlohmann::json before = previous.is_object() && previous.contains(key)
                                      ? previous.at(key)
                                      : defaults.value(key, nlohmann::json());
    if (before != value) {
      ThrowFileError(file.string(), "this folder was run with another '" + key + "' (" +
                                        before.dump() + ", now " + value.dump() +
                                        "); resume it with the same options or use another --out");
    }
  }
}

}  // namespace llctrack
