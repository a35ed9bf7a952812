// JSON files: strict reading with file-named errors, atomic writing.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace llctrack {

// Throws llctrack::Error "path:line:column: ..." for malformed JSON.
nlohmann::json ReadJsonFile(const std::string& path);
// Pretty-printed (2 spaces), atomic. Non-finite numbers are rejected with an
// internal check: no NaN ever reaches an output file.
void WriteJsonFile(const std::string& path, const nlohmann::json& value);

// Typed access that names the file and key on failure:
// "path: key 'frames' missing" / "path: key 'fps' must be a number".
const nlohmann::json& RequireKey(const nlohmann::json& object, const std::string& key,
                                 const std::string& path);
double RequireNumber(const nlohmann::json& object, const std::string& key, const std::string& path);
// True when `object` is an object whose `key` is the string `expected`;
// false for anything else (no key, another type), never throws.
bool HasString(const nlohmann::json& object, const std::string& key, const std::string& expected);

}  // namespace llctrack
