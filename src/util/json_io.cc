#include "llctrack/util/json_io.h"

#include <cmath>

#include "llctrack/util/atomic_file.h"
#include "llctrack/util/error.h"

namespace llctrack {

namespace {
// nlohmann reports a byte offset; users want line and column.
void OffsetToLineColumn(const std::string& text, size_t offset, int* line, int* column) {
  *line = 1;
  *column = 1;
  for (size_t i = 0; i < text.size() && i + 1 < offset; ++i) {
    if (text[i] == '\n') {
      ++*line;
      *column = 1;
    } else {
      ++*column;
    }
  }
}

bool AllFinite(const nlohmann::json& value) {
  if (value.is_number_float()) return std::isfinite(value.get<double>());
  if (value.is_structured())
    for (const auto& item : value)
      if (!AllFinite(item)) return false;
  return true;
}
}  // namespace

nlohmann::json ReadJsonFile(const std::string& path) {
  const std::string text = ReadFileToString(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    int line = 0, column = 0;
    OffsetToLineColumn(text, e.byte, &line, &column);
    std::string what = e.what();
    const size_t colon = what.rfind(": ");
    ThrowParseError(
        path, line, column,
        "malformed JSON: " + (colon == std::string::npos ? what : what.substr(colon + 2)));
  } catch (const nlohmann::json::out_of_range& e) {
    // 406: a number beyond double's range ("1e999"). nlohmann names the
    // literal but not where it is; the first occurrence is good enough.
    const std::string what = e.what();
    const size_t open = what.find('\''), close = what.rfind('\'');
    const std::string literal = open < close ? what.substr(open + 1, close - open - 1) : "";
    const size_t at = literal.empty() ? std::string::npos : text.find(literal);
    if (at == std::string::npos) ThrowFileError(path, "malformed JSON: number out of range");
    int line = 0, column = 0;
    OffsetToLineColumn(text, at + 1, &line, &column);
    ThrowParseError(path, line, column, "malformed JSON: number " + literal + " is out of range");
  }
}

void WriteJsonFile(const std::string& path, const nlohmann::json& value) {
  LLCTRACK_CHECK(AllFinite(value)) << "refusing to write a non-finite number to " << path;
  WriteFileAtomically(path, value.dump(2) + "\n");
}

const nlohmann::json& RequireKey(const nlohmann::json& object, const std::string& key,
                                 const std::string& path) {
  if (!object.is_object()) ThrowFileError(path, "expected a JSON object");
  const auto it = object.find(key);
  if (it == object.end()) ThrowFileError(path, "key '" + key + "' missing");
  return *it;
}

double RequireNumber(const nlohmann::json& object, const std::string& key,
                     const std::string& path) {
  const nlohmann::json& value = RequireKey(object, key, path);
  if (!value.is_number()) ThrowFileError(path, "key '" + key + "' must be a number");
  const double number = value.get<double>();
  if (!std::isfinite(number)) ThrowFileError(path, "key '" + key + "' is not finite");
  return number;
}

bool HasString(const nlohmann::json& object, const std::string& key, const std::string& expected) {
  if (!object.is_object()) return false;
  const auto it = object.find(key);
  return it != object.end() && it->is_string() && it->get_ref<const std::string&>() == expected;
}

}  // namespace llctrack
