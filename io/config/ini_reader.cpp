// The reader of INI text (io/config.hpp read_ini), the only one: INI text -> the assignments it
// makes, in file order, each with its origin "<name>:<line>".
//
// The grammar (docs/input.md states it too, from formatting.cpp):
//  - The text is cut into lines at '\n', numbered from 1. A UTF-8 byte-order mark (EF BB BF) at the
//    very start of the text is skipped; anywhere else it is three ordinary bytes.
//  - On every line, everything from the first '#' on is a comment; a value cannot contain '#' (no
//    quotes, no escapes). What is left is trimmed of blanks (space, tab, CR, LF) at both ends, so
//    that CRLF line ends, indentation and trailing blanks do not matter; a line left empty is skipped.
//  - `[name]` starts a section: name non-empty, without blanks or '='. The keys after it are
//    `name.key` (a name that ends in '.' gets no second one). Keys before the first header have no
//    section (and are refused as unknown, with a suggestion).
//  - Any other line must hold an '=' and is `key = value`, cut at the first '=': the key and the
//    value are each trimmed of blanks (`key=value` is the same as `key = value`), the value may be
//    empty and is otherwise taken as written, later '=' included.
//  - Any other line is refused ("not an INI line"), as is a malformed header.
//  - Then each full key must be one of the schema (else "unknown key" / "unknown section", with
//    "did you mean ...?") and appear at most once in the text (else "given twice", naming the first
//    line); a section header may appear more than once.
// Every refusal is a ConfigError "<name>:<line>: ...". The syntax of the whole text is checked
// before its keys, so a malformed line is reported before an unknown key above it.
#include <map>
#include <sstream>
#include <string_view>

#include "io/config/codecs.hpp"
#include "io/config/internal.hpp"

namespace dati::io {
namespace {

using namespace config_detail;

struct ScannedLine {
  std::string name;
  std::string value;
  int line = 0;
};

/// The key lines of `source.text` (the grammar above, without the checks of the names). Throws
/// ConfigError for a line that is neither a header, nor `key = value`, nor blank or a comment.
std::vector<ScannedLine> scan_ini(const InputSource& source) {
  std::vector<ScannedLine> lines;
  std::string prefix;
  std::istringstream in(source.text);
  std::string raw;
  int number = 0;
  while (std::getline(in, raw)) {
    ++number;
    std::string_view line = raw;
    if (const auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    line = trim(line);
    if (line.empty()) continue;
    const std::string origin = source.name + ":" + std::to_string(number);
    if (line.front() == '[' && line.back() == ']') {
      const std::string section(line.substr(1, line.size() - 2));
      if (section.empty() || section != trim(section) || section.find_first_of(" \t=") != std::string::npos) {
        throw ConfigError(origin + ": [" + shown(section) +
                          "]: malformed section header; expected [name] without blanks");
      }
      prefix = section.back() == '.' ? section : section + ".";
      continue;
    }
    const auto equals = line.find('=');
    if (equals == std::string_view::npos) {
      throw ConfigError(origin + ": " + shown(std::string(line)) +
                        ": not an INI line; expected 'key = value' or '[section]'");
    }
    lines.push_back({prefix + std::string(trim(line.substr(0, equals))),
                     std::string(trim(line.substr(equals + 1))), number});
  }
  return lines;
}

/// `input` without a leading UTF-8 byte-order mark (as some Windows editors write): it is not part
/// of the first line.
InputSource without_byte_order_mark(const InputSource& input) {
  constexpr std::string_view kByteOrderMark = "\xEF\xBB\xBF";
  const std::string_view text = input.text;
  return {input.name,
          std::string(text.substr(text.rfind(kByteOrderMark, 0) == 0 ? kByteOrderMark.size() : 0))};
}

}  // namespace

std::vector<Assignment> read_ini_lines(const InputSource& input) {
  std::vector<Assignment> assignments;
  const InputSource source = without_byte_order_mark(input);
  for (const auto& line : scan_ini(source))
    assignments.push_back({line.name, line.value, source.name + ":" + std::to_string(line.line)});
  return assignments;
}

const KeySpec* find_input_key(const std::string& name) {
  return find_key(name);
}

std::string input_key_refusal(const std::string& name) {
  return find_key(name) ? "" : unknown_key_reason(name);
}

std::vector<Assignment> read_ini(const InputSource& input) {
  const InputSource source = without_byte_order_mark(input);
  std::map<std::string, int> first_line;
  std::vector<Assignment> assignments;
  for (const auto& line : scan_ini(source)) {
    const std::string origin = source.name + ":" + std::to_string(line.line);
    if (!find_key(line.name)) refuse(origin, line.name, line.value, unknown_key_reason(line.name));
    const auto [it, inserted] = first_line.emplace(line.name, line.line);
    if (!inserted) {
      refuse(origin, line.name, line.value,
             "given twice; expected each key once (first at line " + std::to_string(it->second) + ")");
    }
    assignments.push_back({line.name, line.value, origin});
  }
  return assignments;
}

}  // namespace dati::io
