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
#include <vector>

#include "model/support_profile.hpp"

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

/// One line of a CSV file as the readers see it: `full` without a UTF-8 BOM (line 1) and a
/// trailing CR, `content` that without its comment (from '#') and surrounding blanks.
struct CsvLine {
  std::string_view full, content;
};
CsvLine csv_line(std::string_view line, std::size_t line_number) {
  if (line_number == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.remove_prefix(3);  // UTF-8 BOM
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  CsvLine result{line, line};
  if (const auto hash = result.content.find('#'); hash != std::string_view::npos)
    result.content = result.content.substr(0, hash);
  result.content = trim(result.content);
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
    const CsvLine csv = csv_line(line, line_number);
    const std::string_view full_line = csv.full, content = csv.content;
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

namespace {

/// The fields of a line cut at its commas, each trimmed.
std::vector<std::string_view> fields_of(std::string_view content) {
  std::vector<std::string_view> fields;
  for (;;) {
    const auto comma = content.find(',');
    fields.push_back(trim(content.substr(0, comma)));
    if (comma == std::string_view::npos) return fields;
    content.remove_prefix(comma + 1);
  }
}

/// The support keys allowed as columns, in words.
std::string support_columns() {
  std::string names;
  for (int k = 0; k < model::kSupportKeyCount; ++k) {
    const auto key = static_cast<model::SupportKey>(k);
    if (key == model::SupportKey::SleeperSpacing) continue;
    names += (names.empty() ? "" : ", ") + std::string(model::support_key_name(key));
  }
  return names;
}

}  // namespace

model::SupportTableParams parse_support_csv(std::istream& in, std::string source_name,
                                            std::int64_t sleepers) {
  model::SupportTableParams table;
  table.file = source_name;
  std::string line;
  std::size_t line_number = 0;
  std::size_t previous_line = 0;  // line of the previous data row
  bool header_seen = false;
  std::vector<std::string> names;  // the header's fields
  const auto fail = [&](std::string_view text, const std::string& what) {
    throw ConfigError(source_name + ":" + std::to_string(line_number) + ": " + quoted(text) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++line_number;
    const CsvLine csv = csv_line(line, line_number);
    const std::string_view full_line = csv.full, content = csv.content;
    if (content.empty()) continue;
    const std::vector<std::string_view> fields = fields_of(content);

    if (!header_seen) {
      header_seen = true;
      if (fields[0] == "sleeper") {
        table.by_sleeper = true;
      } else if (fields[0] != "x") {
        fail(full_line, "the first column is '" + escaped(fields[0]) +
                            "'; expected a header line: x (m) or sleeper (index from 0), then support keys");
      }
      if (fields.size() < 2)
        fail(full_line, "no support key in the header; expected one or more of " + support_columns());
      for (std::size_t f = 1; f < fields.size(); ++f) {
        const std::string name(fields[f]);
        model::SupportKey key{};
        if (name == "sleeper_spacing" || name == "track.sleeper_spacing") {
          fail(full_line, "column " + std::to_string(f + 1) +
                              " is sleeper_spacing; the spacing varies in [zone.N] only; expected " +
                              support_columns());
        }
        if (!model::support_key_from_name(name, key)) {
          fail(full_line, "column " + std::to_string(f + 1) + " '" + escaped(name) +
                              "' is no support key; expected " + support_columns());
        }
        for (const auto& [other, column] : table.columns) {
          if (other == key) fail(full_line, "column " + name + " is given twice; expected each key once");
        }
        table.columns.emplace_back(key, std::vector<double>());
        names.push_back(name);
      }
      continue;
    }

    if (fields.size() != table.columns.size() + 1) {
      fail(full_line, std::to_string(fields.size()) + (fields.size() == 1 ? " column" : " columns") +
                          "; expected " + std::to_string(table.columns.size() + 1) +
                          " (as the header), every value a real number");
    }
    const char* first_name = table.by_sleeper ? "sleeper" : "x";
    const std::optional<double> at = parse_number(fields[0]);
    if (!at || !std::isfinite(*at)) {
      fail(full_line, std::string(first_name) + " = '" + escaped(fields[0]) + "' is not a finite number");
    }
    if (table.by_sleeper) {
      if (!(*at == std::floor(*at) && *at >= 0.0 && *at < static_cast<double>(sleepers))) {
        fail(full_line, "sleeper = " + escaped(fields[0]) + "; expected an integer index in [0, " +
                            std::to_string(sleepers - 1) + "] (track.sleepers = " + std::to_string(sleepers) +
                            ")");
      }
    }
    if (!table.position.empty() && !(*at > table.position.back())) {
      fail(full_line, std::string(first_name) + " = " + shortest(*at) + " is not greater than " + first_name +
                          " = " + shortest(table.position.back()) + " on line " +
                          std::to_string(previous_line) + " (" +
                          (*at == table.position.back() ? "duplicate" : "unsorted") + "); " + first_name +
                          " must increase strictly down the file");
    }
    for (std::size_t f = 1; f < fields.size(); ++f) {
      const std::optional<double> value = parse_number(fields[f]);
      const std::string& name = names[f - 1];
      if (!value)
        fail(full_line,
             name + " = '" + escaped(fields[f]) + "' is not a number; expected a real number >= 0");
      if (!std::isfinite(*value) || *value < 0.0) {
        fail(full_line, name + " = " + escaped(fields[f]) + "; expected a finite real number >= 0 (" +
                            model::support_key_unit(table.columns[f - 1].first) + ")");
      }
      table.columns[f - 1].second.push_back(*value);
    }
    table.position.push_back(*at);
    previous_line = line_number;
  }
  if (in.bad()) throw ConfigError(source_name + ": read error after line " + std::to_string(line_number));
  if (!header_seen) {
    throw ConfigError(source_name +
                      ": empty; expected a header line (x or sleeper, then support keys) and rows");
  }
  if (table.position.empty()) {
    throw ConfigError(source_name + ":" + std::to_string(line_number) +
                      ": end of file after the header; expected at least one row");
  }
  return table;
}

model::SupportTableParams read_support_csv(const std::string& path, std::int64_t sleepers) {
  std::ifstream file(path);
  if (!file) {
    const int error = errno;
    throw ConfigError(path + ": cannot open the supports file: " + std::strerror(error));
  }
  return parse_support_csv(file, path, sleepers);
}

}  // namespace dati::io
