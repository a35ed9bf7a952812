// Line/token helpers shared by the mocap text readers (BVH, ASF, AMC).
// Internal: not part of the public API.
//
// Every reader reports problems as "path:line: expected X, got 'Y'" through
// ThrowParseError, so the helpers here carry the path and line number along.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace llctrack::mocap_internal {

// One line of a text file, without its terminator ("\n", "\r\n" or "\r").
struct TextLine {
  int number = 0;  // 1-based
  std::string_view text;
};

// Splits `contents` into lines; accepts LF, CRLF and lone CR endings.
std::vector<TextLine> SplitLines(std::string_view contents);

// Whitespace-separated tokens of one line (spaces, tabs, form feeds, NULs).
std::vector<std::string_view> SplitTokens(std::string_view line);

// `token` quoted for an error message: 'token', non-printable bytes escaped
// as \xNN and long tokens shortened, so the message stays on one line.
std::string Quote(std::string_view token);

// Parses a finite decimal number (locale independent; "nan", "inf" and
// numbers that overflow are rejected). Throws "path:line: expected <what>,
// got '<token>'".
double ParseFiniteNumber(std::string_view token, const std::string& path, int line,
                         const std::string& what);

// Parses a decimal integer in [min_value, max_value].
long long ParseInteger(std::string_view token, long long min_value, long long max_value,
                       const std::string& path, int line, const std::string& what);

// The (a b) pairs of `tokens` joined by spaces, e.g. ASF limits "(-160.0"
// "20.0)" "(-70 70)": each pair in its own parentheses, which may touch the
// numbers or stand alone. Throws "path:line: expected ..." naming `what` for
// anything else (no pair, a bare number, a missing parenthesis, other than
// two items in a pair).
std::vector<std::pair<std::string, std::string>> SplitParenthesizedPairs(
    const std::vector<std::string_view>& tokens, const std::string& path, int line,
    const std::string& what);

// Case-insensitive ASCII comparison.
bool EqualsIgnoreCase(std::string_view a, std::string_view b);

}  // namespace llctrack::mocap_internal
