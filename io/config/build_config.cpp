// Assignments -> model::Config (io/config.hpp build_config, parse_config) and, for a Config
// already accepted, where each key was set (KeySources).
#include <map>
#include <stdexcept>

#include "io/config/internal.hpp"

namespace dati::io {
namespace {

using namespace config_detail;

/// The element index of a numbered section in its family's vector.
std::size_t numbered_index(const Config& config, const Family& f, const std::string& section) {
  for (std::size_t i = 0; i < f.size(config); ++i) {
    if (f.section(config, i) == section) return i;
  }
  throw std::logic_error("numbered section " + section + " was not created");
}

}  // namespace

Config build_config(const std::vector<Assignment>& file, const std::vector<Assignment>& command_line,
                    const std::string& input_name) {
  Config config;
  // The numbered sections of both sources, each family ordered by N.
  std::vector<std::string> names;
  for (const auto* list : {&file, &command_line}) {
    for (const auto& a : *list) names.push_back(a.name);
  }
  for (const auto& section : numbered_sections_of(names)) family_like(section)->add(config, section);

  std::map<std::string, Assignment> given;  // the assignment in force for each key
  for (const auto* list : {&file, &command_line}) {
    std::map<std::string, std::string> seen;  // duplicates within one source
    for (const auto& a : *list) {
      const KeySpec* spec = find_key(a.name);
      if (!spec) refuse(a.origin, a.name, a.value, unknown_key_reason(a.name));
      if (const auto [it, inserted] = seen.emplace(a.name, a.origin); !inserted) {
        refuse(a.origin, a.name, a.value,
               "given twice; expected each key once (first at " + it->second + ")");
      }
      const std::string section = split_name(a.name).section;
      const std::size_t index = spec->numbered() ? numbered_index(config, *family_like(section), section) : 0;
      if (const std::string reason = spec->parse(config, index, a.value); !reason.empty()) {
        refuse(a.origin, a.name, a.value, reason);
      }
      given[a.name] = a;
    }
  }
  const Origins where(given, input_name);
  resolve_irregularities(config, given, where);
  resolve_support_table(config, given, where);
  check_cross_keys(config, where);
  return config;
}

Config parse_config(const InputSource& source, const std::vector<Assignment>& command_line) {
  return build_config(read_ini(source), command_line, source.name);
}

KeySources::KeySources(const InputSource& source, const std::vector<Assignment>& command_line)
    : input_name_(source.name), given_(read_ini(source)) {
  given_.insert(given_.end(), command_line.begin(), command_line.end());
}

int KeySources::rank(const std::string& key) const {
  for (auto it = given_.rbegin(); it != given_.rend(); ++it) {
    if (it->name == key) return it->origin == "command line" ? 2 : 1;
  }
  return 0;
}

std::string KeySources::size_key() const {
  return config_detail::size_key(rank("track.sleepers"), rank("track.elements_per_bay"));
}

void KeySources::refuse(const Config& config, const std::string& key, const std::string& reason) const {
  for (auto it = given_.rbegin(); it != given_.rend(); ++it) {
    if (it->name == key) config_detail::refuse(it->origin, key, it->value, reason);
  }
  config_detail::refuse(input_name_, key, field_text(config, key), reason);
}

void KeySources::refuse(const model::InputError& error) const {
  for (auto it = given_.rbegin(); it != given_.rend(); ++it) {
    if (it->name == error.key()) config_detail::refuse(it->origin, error, &it->value);
  }
  config_detail::refuse(input_name_, error, nullptr);
}

}  // namespace dati::io
