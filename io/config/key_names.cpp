// Names of keys: which schema entry a full name ("irregularity.2.depth") is, the numbered sections
// a list of names uses, and why a name is no key, with a suggestion ("did you mean ...?").
#include <algorithm>
#include <limits>
#include <utility>

#include "io/config/codecs.hpp"
#include "io/config/internal.hpp"

namespace dati::io::config_detail {
namespace {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

Numbered numbered_section(std::string_view section) {
  const auto dot = section.find('.');
  if (dot == std::string_view::npos) return {};
  const Family* f = family_named(section.substr(0, dot));
  const std::string_view digits = section.substr(dot + 1);
  if (!f || digits.empty() || digits.size() > 9 || digits.front() == '0' ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return {};
  }
  return {f, *read_integer(digits)};
}

NameParts split_name(const std::string& name) {
  // A numbered section's keys may hold a dot themselves ("zone.1.pad.stiffness"): the section is
  // the family and its number, the key the rest.
  if (const auto first = name.find('.'); first != std::string::npos) {
    if (const auto second = name.find('.', first + 1); second != std::string::npos) {
      const std::string section = name.substr(0, second);
      if (numbered_section(section).family) return {section, name.substr(second + 1)};
    }
  }
  const auto dot = name.rfind('.');
  if (dot == std::string::npos) return {"", name};
  return {name.substr(0, dot), name.substr(dot + 1)};
}

/// The schema entry of a full name, or nullptr.
const KeySpec* find_key(const std::string& name) {
  const NameParts parts = split_name(name);
  const Numbered numbered = numbered_section(parts.section);
  const std::string section = numbered.family ? numbered.family->name + ".N" : parts.section;
  for (const auto& spec : config_schema()) {
    // A numbered key only in a numbered section: "defect.N.type" names no section of the input.
    if (spec.key == parts.key && spec.section == section && spec.numbered() == (numbered.family != nullptr)) {
      return &spec;
    }
  }
  return nullptr;
}

/// The printed value of a key of the Config, by full name (for the cross-key messages).
std::string field_text(const Config& config, const std::string& name) {
  const KeySpec* spec = find_key(name);
  return spec ? spec->print(config, 0) : std::string();
}

/// Why `name` is not a key, with a suggestion: "unknown key; did you mean track.sleepers?".
std::string unknown_key_reason(const std::string& name) {
  const NameParts parts = split_name(name);
  const Family* like = family_like(parts.section);
  if (like && !numbered_section(parts.section).family) {
    return "unknown section [" + parts.section + "]; " + like->name + " sections are [" + like->name +
           ".N], N an integer >= 1";
  }
  // Numbered keys are compared in this section if it is one of them, else in "<family>.1".
  auto instance = [&parts, like](const KeySpec& spec) {
    return like && spec.section == like->name + ".N" ? parts.section : spec.family() + ".1";
  };
  std::string best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  std::string same_key;  // the same key in another section ("track.mass" -> "sleeper.mass")
  bool section_known = false;
  for (const auto& spec : config_schema()) {
    const std::string candidate_section = spec.numbered() ? instance(spec) : spec.section;
    const std::string candidate = candidate_section + "." + spec.key;
    if (candidate_section == parts.section) section_known = true;
    const std::size_t distance = edit_distance(name, candidate);
    if (distance < best_distance) {
      best_distance = distance;
      best = candidate;
    }
    if (spec.key == parts.key && same_key.empty()) same_key = candidate;
  }
  // A one-letter slip first, then the same key in another section, then any close name.
  const std::size_t threshold = 2 + name.size() / 8;
  std::string reason =
      section_known || parts.section.empty() ? "unknown key" : "unknown section [" + parts.section + "]";
  if (best_distance <= 1) return reason + "; did you mean " + best + "?";
  if (!same_key.empty()) return reason + "; did you mean " + same_key + "?";
  if (best_distance <= threshold) return reason + "; did you mean " + best + "?";
  if (section_known) {
    std::string keys;
    for (const auto& spec : config_schema()) {
      if ((spec.numbered() ? instance(spec) : spec.section) == parts.section) {
        keys += (keys.empty() ? "" : ", ") + spec.key;
      }
    }
    return reason + "; [" + parts.section + "] has " + keys;
  }
  std::string sections;
  for (const auto& section : section_order(config_schema())) {
    sections += (sections.empty() ? "" : ", ") + section;
  }
  return reason + "; the sections are " + sections;
}

[[noreturn]] void refuse(const std::string& origin, const std::string& name, const std::string& value,
                         const std::string& reason) {
  throw ConfigError(origin + ": " + shown(name) + " = " + shown(value) + ": " + reason);
}

void refuse(const std::string& origin, const model::InputError& error, const std::string* written) {
  if (error.key().empty() || error.in_own_words()) throw ConfigError(origin + ": " + error.what());
  refuse(origin, error.key(), written ? *written : error.value(), error.allowed());
}

}  // namespace dati::io::config_detail

namespace dati::io {

using namespace config_detail;

std::vector<std::string> numbered_sections_of(const std::vector<std::string>& names) {
  // Ordered by family (schema order), then by N.
  std::map<std::pair<std::size_t, std::int64_t>, std::string> sections;
  for (const auto& name : names) {
    const std::string section = split_name(name).section;
    const Numbered numbered = numbered_section(section);
    if (!numbered.family) continue;
    const auto family_index = static_cast<std::size_t>(numbered.family - families().data());
    sections.emplace(std::make_pair(family_index, numbered.number), section);
  }
  std::vector<std::string> ordered;
  for (const auto& [key, section] : sections) ordered.push_back(section);
  return ordered;
}

}  // namespace dati::io
