// The model file's checksum, recomputed independently of src/learn so a fuzz
// target can repair it after mutating: without that, almost every mutant
// stops at "checksum mismatch" and the section readers behind it (the part
// most worth fuzzing) are never reached.
#pragma once

#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

namespace llctrack::fuzz {

// docs/formats/model.md: FNV-1a (64 bit) of the compact dump of "sections".
inline std::string ModelSectionsChecksum(const nlohmann::json& sections) {
  std::uint64_t hash = 14695981039346656037ull;
  for (const unsigned char c : sections.dump()) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  char text[32];
  std::snprintf(text, sizeof(text), "fnv1a64:%016" PRIx64, hash);
  return text;
}

// Parses `data` as JSON without exceptions; a discarded value when it is not.
inline nlohmann::json ParseOrDiscard(const uint8_t* data, size_t size) {
  return nlohmann::json::parse(data, data + size, /*cb=*/nullptr, /*allow_exceptions=*/false);
}

}  // namespace llctrack::fuzz
