// The options that decide what a resumable folder holds (an experiment's
// experiment.json, a cross-subject fold's fold.json, a run's run.json): the
// first invocation writes them, every later one on the same folder must pass
// the same ones, or it stops rather than mix results of other options into
// the folder's.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

namespace llctrack {

// Writes `identity` (an object) to `file` when it does not exist; otherwise
// throws llctrack::Error naming `file`, the first key of `identity` whose
// value differs from the file's, and both values. A key the file lacks (one
// an older llctrack did not write) stands for its value in `defaults`, else
// null. Keys only in the file are not compared.
void CheckOrWriteFolderIdentity(const std::filesystem::path& file, const nlohmann::json& identity,
                                const nlohmann::json& defaults = nlohmann::json::object());

}  // namespace llctrack
