// The defaults of [irregularity.N] that need the track or a file (internal.hpp
// resolve_irregularities): the track's end, and a measured profile's CSV file read; and the CSV
// file of measured support values (resolve_support_table).
#include <filesystem>
#include <system_error>
#include <utility>

#include "io/config/internal.hpp"
#include "io/profile_csv.hpp"
#include "model/input_error.hpp"
#include "model/support_profile.hpp"

namespace dati::io::config_detail {
namespace {

/// line", "embedded:paper-ice2.ini:3") is taken: the INI file's, or the working directory's ("").
std::filesystem::path directory_of_origin(const std::string& origin) {
  if (origin == "command line" || origin.rfind("embedded:", 0) == 0) return {};
  const auto colon = origin.rfind(':');
  const std::string file = colon == std::string::npos ? origin : origin.substr(0, colon);
  return std::filesystem::path(file).parent_path();
}

/// `file` as set at `origin`, made absolute: a relative path from the directory of the INI file that
/// set it.
std::filesystem::path absolute_path(const std::string& file, const std::string* origin) {
  std::filesystem::path path(file);
  if (path.is_relative() && origin) path = directory_of_origin(*origin) / path;
  std::error_code error;
  const std::filesystem::path absolute = std::filesystem::absolute(path, error);
  if (!error) path = absolute.lexically_normal();
  return path;
}

}  // namespace

/// The defaults of [irregularity.N] that need the track or a file, before the model checks them:
///  - corrugation and random without `end`: the track's end, the last sleeper's x;
///  - measured: `file` read (io/profile_csv) into profile_x, profile_r; a relative path is taken from
///    the directory of the INI file that set it (the working directory for the command line), and
///    `file` becomes the absolute path read, so that a printed configuration loads from anywhere.
void resolve_irregularities(Config& c, const std::map<std::string, Assignment>& given, const Origins& where) {
  // The last sleeper's x; zones that cannot be resolved are refused later with their own key, the
  // nominal length standing in until then.
  double track_end = static_cast<double>(c.track.sleepers - 1) * c.track.sleeper_spacing;
  try {
    track_end = model::track_length(c);
  } catch (const model::InputError&) {
  }
  for (auto& section : c.irregularities) {
    if ((section.type == "corrugation" || section.type == "random") && !section.end) {
      if (!(section.start < track_end)) {
        where.refuse(section.name + ".start", format_real(section.start),
                     "expected < the track's end (the last sleeper's x) = " + format_real(track_end) +
                         " (m), where " + section.name + ".end defaults; or set " + section.name + ".end");
      }
      section.end = track_end;
    }
    if (section.type != "measured") continue;
    const std::string key = section.name + ".file";
    if (section.file.empty()) {
      where.refuse(key, "",
                   "empty; type = measured needs a CSV file of x,r rows (m), relative to the INI file's "
                   "directory");
    }
    const auto it = given.find(key);
    const std::filesystem::path path =
        absolute_path(section.file, it == given.end() ? nullptr : &it->second.origin);
    try {
      ProfileTable table = read_profile_csv(path.string());
      section.profile_x = std::move(table.x);
      section.profile_r = std::move(table.r);
    } catch (const ConfigError& e) {
      where.refuse(key, section.file, e.what());
    }
    section.file = path.string();
  }
}

void resolve_support_table(Config& c, const std::map<std::string, Assignment>& given, const Origins& where) {
  if (!c.support_table) return;
  const std::string key = "track.supports_file";
  const std::string file = c.support_table->file;
  const auto it = given.find(key);
  const std::filesystem::path path = absolute_path(file, it == given.end() ? nullptr : &it->second.origin);
  try {
    c.support_table = read_support_csv(path.string(), c.track.sleepers);
  } catch (const ConfigError& e) {
    where.refuse(key, file, e.what());
  }
  c.support_table->file = path.string();
}

}  // namespace dati::io::config_detail
