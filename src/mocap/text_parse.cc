#include "mocap/text_parse.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "llctrack/util/error.h"

namespace llctrack::mocap_internal {

namespace {
bool IsSpace(char c) {
  return c == ' ' || c == '\t' || c == '\f' || c == '\v' || c == '\0' || c == '\r' || c == '\n';
}
}  // namespace

std::vector<TextLine> SplitLines(std::string_view contents) {
  std::vector<TextLine> lines;
  size_t start = 0;
  int number = 1;
  while (start < contents.size()) {
    size_t end = start;
    while (end < contents.size() && contents[end] != '\n' && contents[end] != '\r') ++end;
    lines.push_back({number++, contents.substr(start, end - start)});
    if (end < contents.size() && contents[end] == '\r' && end + 1 < contents.size() &&
        contents[end + 1] == '\n')
      ++end;
    start = end + 1;
  }
  return lines;
}

std::vector<std::string_view> SplitTokens(std::string_view line) {
  std::vector<std::string_view> tokens;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsSpace(line[i])) ++i;
    const size_t begin = i;
    while (i < line.size() && !IsSpace(line[i])) ++i;
    if (i > begin) tokens.push_back(line.substr(begin, i - begin));
  }
  return tokens;
}

std::string Quote(std::string_view token) {
  constexpr size_t kMaxShown = 40;
  std::string quoted = "'";
  for (size_t i = 0; i < token.size() && i < kMaxShown; ++i) {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    if (std::isprint(c)) {
      quoted += static_cast<char>(c);
    } else {
      char escaped[8];
      std::snprintf(escaped, sizeof(escaped), "\\x%02X", c);
      quoted += escaped;
    }
  }
  if (token.size() > kMaxShown) quoted += "...";
  return quoted + "'";
}

double ParseFiniteNumber(std::string_view token, const std::string& path, int line,
                         const std::string& what) {
  std::string_view digits = token;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  double value = 0;
  const char* end = digits.data() + digits.size();
  const auto result = std::from_chars(digits.data(), end, value, std::chars_format::general);
  if (token.empty() || result.ec != std::errc() || result.ptr != end || !std::isfinite(value))
    ThrowParseError(path, line, "expected " + what + ", got " + Quote(token));
  return value;
}

long long ParseInteger(std::string_view token, long long min_value, long long max_value,
                       const std::string& path, int line, const std::string& what) {
  std::string_view digits = token;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  long long value = 0;
  const char* end = digits.data() + digits.size();
  const auto result = std::from_chars(digits.data(), end, value);
  if (token.empty() || result.ec != std::errc() || result.ptr != end || value < min_value ||
      value > max_value)
    ThrowParseError(path, line,
                    "expected " + what + " (an integer in [" + std::to_string(min_value) + ", " +
                        std::to_string(max_value) + "]), got " + Quote(token));
  return value;
}

std::vector<std::pair<std::string, std::string>> SplitParenthesizedPairs(
    const std::vector<std::string_view>& tokens, const std::string& path, int line,
    const std::string& what) {
  std::string text;
  for (std::string_view token : tokens) {
    text += token;
    text += ' ';
  }
  const auto fail = [&](const std::string& expected, const std::string& got) {
    ThrowParseError(path, line, "expected " + expected + ", got " + got);
  };
  std::vector<std::pair<std::string, std::string>> pairs;
  size_t pos = text.find_first_not_of(' ');
  if (pos == std::string::npos) fail("'" + what + "' as (min max) pairs", "nothing");
  while (pos != std::string::npos) {
    const size_t close = text.find(')', pos);
    if (text[pos] != '(' || close == std::string::npos) {
      fail("a (min max) " + what + " pair, in parentheses",
           Quote(std::string_view(text).substr(pos, text.find(' ', pos) - pos)));
    }
    const std::string inside = text.substr(pos + 1, close - pos - 1);
    const std::vector<std::string_view> items = SplitTokens(inside);
    if (items.size() != 2 || inside.find('(') != std::string::npos)
      fail("two numbers (min max) in a " + what + " pair", Quote("(" + inside + ")"));
    pairs.emplace_back(items[0], items[1]);
    pos = text.find_first_not_of(' ', close + 1);
  }
  return pairs;
}

bool EqualsIgnoreCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

}  // namespace llctrack::mocap_internal
