#include "io/profile_csv.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <optional>
#include <string_view>
#include <system_error>
#include <utility>

namespace dati::io {

namespace {

std::string_view trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t");
  return text.substr(first, last - first + 1);
}

/// A whole field as a double (C locale; a leading '+' allowed); empty when it is not exactly a number.
std::optional<double> parse_number(std::string_view field) {
  if (!field.empty() && field.front() == '+') {
    field.remove_prefix(1);
    if (!field.empty() && (field.front() == '+' || field.front() == '-')) return std::nullopt;  // "+-1"
  }
  if (field.empty()) return std::nullopt;
  double value = 0.0;
  const char* begin = field.data();
  const char* end = begin + field.size();
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

std::string shortest(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

/// Text as echoed in messages: at most kShownBytes bytes (then "... (N bytes)"), control characters
/// and bytes >= 0x80 escaped as \xNN, so that the message stays one short line.
constexpr std::size_t kShownBytes = 60;
std::string escaped(std::string_view text) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < text.size() && i < kShownBytes; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7F) {
      out.push_back(static_cast<char>(c));
    } else {
      out.append("\\x");
      out.push_back(kHex[c >> 4]);
      out.push_back(kHex[c & 0xF]);
    }
  }
  if (text.size() > kShownBytes) out.append("... (" + std::to_string(text.size()) + " bytes)");
  return out;
}

/// The line as quoted in messages: blanks trimmed, then escaped().
std::string quoted(std::string_view line) {
  // Appended piece by piece: g++ 12 reports a false -Wrestrict for "'" + std::string(...) + "'".
  std::string result(1, '\'');
  result.append(escaped(trim(line)));
  result.push_back('\'');
  return result;
}

}  // namespace

ProfileTable parse_profile_csv(std::istream& in, std::string source_name) {
  ProfileTable table;
  std::string line;
  std::size_t line_number = 0;
  std::size_t previous_line = 0;  // line of the previous data row
  bool seen_content = false;
  const auto fail = [&](const std::string& text, const std::string& what) {
    throw ConfigError(source_name + ":" + std::to_string(line_number) + ": " + text + ": " + what);
  };
  constexpr const char* kExpected = "expected x,r as two real numbers (m)";

  while (std::getline(in, line)) {
    ++line_number;
    std::string_view content = line;
    if (line_number == 1 && content.rfind("\xEF\xBB\xBF", 0) == 0) content.remove_prefix(3);  // UTF-8 BOM
    if (!content.empty() && content.back() == '\r') content.remove_suffix(1);
    const std::string_view full_line = content;
    if (const auto hash = content.find('#'); hash != std::string_view::npos)
      content = content.substr(0, hash);
    content = trim(content);
    if (content.empty()) continue;

    const auto comma = content.find(',');
    std::size_t columns = 1;
    for (const char c : content) columns += (c == ',') ? 1 : 0;
    if (columns != 2) {
      fail(quoted(full_line), std::to_string(columns) + (columns == 1 ? " column" : " columns") + "; " +
                                  kExpected + " separated by one comma");
    }
    const std::string_view x_text = trim(content.substr(0, comma));
    const std::string_view r_text = trim(content.substr(comma + 1));
    const std::optional<double> x = parse_number(x_text);
    const std::optional<double> r = parse_number(r_text);
    const bool first_content = !seen_content;
    seen_content = true;
    if (!x && !r && first_content) continue;  // the optional header line
    if (!x) fail(quoted(full_line), "x = '" + escaped(x_text) + "' is not a number; " + kExpected);
    if (!r) fail(quoted(full_line), "r = '" + escaped(r_text) + "' is not a number; " + kExpected);
    if (!std::isfinite(*x))
      fail(quoted(full_line), "x = " + escaped(x_text) + " is not finite; " + kExpected);
    if (!std::isfinite(*r))
      fail(quoted(full_line), "r = " + escaped(r_text) + " is not finite; " + kExpected);
    if (!table.x.empty() && !(*x > table.x.back())) {
      fail(quoted(full_line), "x = " + shortest(*x) + " is not greater than x = " + shortest(table.x.back()) +
                                  " on line " + std::to_string(previous_line) + " (" +
                                  (*x == table.x.back() ? "duplicate" : "unsorted") +
                                  "); x must increase strictly down the file");
    }
    table.x.push_back(*x);
    table.r.push_back(*r);
    previous_line = line_number;
  }
  if (in.bad()) throw ConfigError(source_name + ": read error after line " + std::to_string(line_number));
  if (line_number == 0) throw ConfigError(source_name + ": empty; expected at least 2 rows x,r (m)");
  if (table.x.size() < 2) {
    throw ConfigError(source_name + ":" + std::to_string(line_number) + ": end of file after " +
                      std::to_string(table.x.size()) + (table.x.size() == 1 ? " data row" : " data rows") +
                      "; expected at least 2 rows x,r (m)");
  }
  return table;
}

ProfileTable read_profile_csv(const std::string& path) {
  std::ifstream file(path);
  if (!file) {
    const int error = errno;
    throw ConfigError(path + ": cannot open the profile file: " + std::strerror(error));
  }
  return parse_profile_csv(file, path);
}

}  // namespace dati::io
