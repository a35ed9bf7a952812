// The inputs a command names for its OutputGuard (util/output_guard.h),
// including the files it reads without a flag of their own.
#pragma once

#include <cctype>
#include <filesystem>
#include <string>
#include <vector>

#include "llctrack/mocap/asf_amc.h"
#include "llctrack/util/error.h"
#include "llctrack/util/output_guard.h"

namespace llctrack::tools {

inline bool HasAmcExtension(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return extension == ".amc";
}

// A mocap clip given as `flag`, and for an .amc the .asf found beside it
// (when there is one; a missing one is the reader's error to report).
inline void AddMocapInput(const std::string& flag, const std::string& clip,
                          std::vector<GuardedInput>* inputs) {
  inputs->push_back({flag, clip});
  std::error_code ec;
  if (!HasAmcExtension(clip) || !std::filesystem::exists(clip, ec)) return;
  try {
    inputs->push_back({"the .asf beside " + flag + " " + clip, FindAsfForAmc(clip)});
  } catch (const Error&) {
  }
}

}  // namespace llctrack::tools
