// The failure side of a validity check written as `bool Check(std::string* error) const` (every
// Options struct) or `bool Matches(..., std::string* why) const`. Such a check returns true when
// the value is valid; otherwise it returns false and, when the out-parameter is not null, leaves
// there one line that says what is wrong (no trailing newline). CheckFailure writes that line:
//
//   bool FooOptions::Check(std::string* error) const {
//     const CheckFailure fail(error, "foo: ");
//     if (count < 1) return fail("count must be >= 1 (got ", count, ")");
//     return true;
//   }
#pragma once

#include <sstream>
#include <string>
#include <utility>

namespace llctrack {

class CheckFailure {
 public:
  // `error` may be null (the caller wants only the verdict); it must outlive this object.
  // `prefix` is put before every message, e.g. "experiment: ".
  explicit CheckFailure(std::string* error, std::string prefix = {})
      : error_(error), prefix_(std::move(prefix)) {}

  // Stores the prefix followed by `parts`, each written as std::ostream's operator<< writes it,
  // in *error (unless error is null) and returns false. *error is written by this call only,
  // so a check that passes leaves it as it was.
  template <typename... Parts>
  bool operator()(const Parts&... parts) const {
    if (error_ == nullptr) return false;
    std::ostringstream message;
    message << prefix_;
    (message << ... << parts);
    *error_ = message.str();
    return false;
  }

 private:
  std::string* error_;
  std::string prefix_;
};

}  // namespace llctrack
