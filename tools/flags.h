// Range checks for numeric flags, run by CLI11 while parsing, so a bad value
// is one line "--flag: ..." (exit 2) before any work starts.
#pragma once

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "llctrack/util/error.h"

namespace llctrack::tools {

// "--flag: must be between LOW and HIGH, got 'TEXT'" unless TEXT is a
// finite number of type T in [low, high].
template <typename T>
CLI::Validator InRange(T low, T high) {
  std::ostringstream range;
  range << "[" << low << ", " << high << "]";
  const std::string description = range.str();
  return CLI::Validator(
      [low, high, description](std::string& input) -> std::string {
        T value{};
        if (!CLI::detail::lexical_cast(input, value)) {
          return "expected a number in " + description + ", got '" + input + "'";
        }
        if constexpr (std::is_floating_point_v<T>) {
          if (!std::isfinite(value)) return "expected a finite number, got '" + input + "'";
        }
        if (!(value >= low && value <= high)) {
          return "must be in " + description + ", got '" + input + "'";
        }
        return std::string();
      },
      description);
}

// "--flag: expected a number > 0 or 'inf', got 'TEXT'" unless TEXT is a
// positive number or positive infinity (a setting that infinity turns off).
inline CLI::Validator PositiveOrInfinite() {
  return CLI::Validator(
      [](std::string& input) -> std::string {
        double value = 0;
        if (!CLI::detail::lexical_cast(input, value) || std::isnan(value) || !(value > 0)) {
          return "expected a number > 0 or 'inf', got '" + input + "'";
        }
        return std::string();
      },
      "(0, inf]");
}

// A seed: decimal digits only, at most 2^64 - 1 (no sign, no exponent, no
// fraction: "-1" and "1e23" are errors, not wrapped or rounded values).
inline CLI::Validator SeedValue() {
  return CLI::Validator(
      [](std::string& input) -> std::string {
        const std::string why =
            "expected an integer from 0 to 18446744073709551615, got '" + input + "'";
        if (input.empty() || input.size() > 20) return why;
        for (char c : input) {
          if (c < '0' || c > '9') return why;
        }
        errno = 0;
        std::strtoull(input.c_str(), nullptr, 10);
        if (errno == ERANGE) return why;
        return std::string();
      },
      "UINT64");
}

// Parses `argv` (the program's name first) with `app` as the command line
// would be; a parse error, or an llctrack::Error from a callback, becomes
// llctrack::Error "WHAT: <the message on one line>".
inline void ParseWordsOrThrow(CLI::App& app, std::vector<std::string> argv,
                              const std::string& what) {
  std::vector<char*> pointers;
  for (std::string& word : argv) pointers.push_back(word.data());
  try {
    app.parse(static_cast<int>(pointers.size()), pointers.data());
  } catch (const CLI::ParseError& error) {
    std::string message = error.what();
    for (char& c : message) c = c == '\n' ? ' ' : c;
    throw Error(what + ": " + message);
  } catch (const Error& error) {
    throw Error(what + ": " + error.what());
  }
}

}  // namespace llctrack::tools
