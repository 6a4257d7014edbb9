#pragma once
// The input vocabulary of dati (docs/input.md) as ONE table, the schema: every key with its
// section, unit, allowed values and help text, and how it is parsed into and printed from
// model::Config. The same table drives parsing, validation, --help, --print-config and
// docs/input.md, so they cannot drift apart.
//
// Syntax: INI files (`[section]`, `key = value`, `#` starts a comment anywhere on a line, values are
// taken literally: no quotes, no escapes; the whole grammar is stated in io/config/ini_reader.cpp,
// which is the only reader of INI text) and `--section.key=value` on the command line, which
// overrides the file. Numbered sections `[irregularity.N]`,
// `[defect.N]`, `[wheel_defect.N]`, `[zone.N]` and `[field.N]` (N an integer >= 1, any number of them)
// each become one element of Config::irregularities / defects / wheel_defects / zones / fields,
// ordered by N, named "irregularity.N" / "defect.N" / ... The keys of a [zone.N] include the support
// keys, which hold a dot themselves: "zone.1.pad.stiffness" is the key pad.stiffness of [zone.1].
//
// Errors: every failure is a ConfigError with a one-line message
//   <file>:<line>: <section.key> = <value>: <what is allowed>
// ("command line" instead of <file>:<line> for arguments; the input's name alone for a check that
// concerns a key nobody set).

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "io/errors.hpp"
#include "model/input_error.hpp"
#include "model/parameters.hpp"

namespace boost::program_options {
class options_description;
}

namespace dati::io {

/// The text of an INI input and the name used for it in messages.
struct InputSource {
  std::string name;  ///< a path, or "embedded:paper-ice2.ini" for the built-in default
  std::string text;
};

/// One `section.key = value` as given, and where.
struct Assignment {
  std::string name;    ///< full key, e.g. "track.sleepers", "irregularity.2.depth"
  std::string value;   ///< as written, blanks trimmed
  std::string origin;  ///< "paper.ini:12" or "command line"
};

/// One key of the input.
struct KeySpec {
  std::string section;  ///< "track", ...; "irregularity.N" for the keys of every [irregularity.N] (a
                        ///< numbered family: irregularity.N, defect.N)
  std::string key;      ///< "sleepers"
  std::string unit;     ///< SI unit ("m", "N s/m", "bytes"), empty when dimensionless or a word
  std::string allowed;  ///< the allowed values in words: "an integer >= 3", "timoshenko | euler-bernoulli"
  std::string help;     ///< one sentence
  /// Parses `value` into the field (for numbered keys: of element `index` of the family's vector).
  /// Returns an empty string on success, otherwise why it was refused and what is allowed
  /// ("not a real number; expected a real number > 0 (m)").
  std::function<std::string(model::Config&, std::size_t index, const std::string& value)> parse;
  /// The field's value as it would be written in an INI file (parse(print(x)) == x exactly).
  std::function<std::string(const model::Config&, std::size_t index)> print;
  /// Printed by format_config only when its value is not empty (a zone's support keys: only those
  /// the zone sets).
  bool printed_when_set = false;

  /// A key of a numbered family of sections ([irregularity.N], [defect.N]).
  bool numbered() const { return section.size() > 2 && section.compare(section.size() - 2, 2, ".N") == 0; }
  /// The family of a numbered key ("irregularity"); the section itself otherwise.
  std::string family() const { return numbered() ? section.substr(0, section.size() - 2) : section; }
  std::string name() const { return section + "." + key; }
};

/// Every key, in the order of docs/input.md (sections analysis ... output, then the numbered ones).
const std::vector<KeySpec>& config_schema();

/// The numbered sections ("irregularity.2", "defect.1") that the full key names `names` use, each
/// once, by family then N. Other names are ignored.
std::vector<std::string> numbered_sections_of(const std::vector<std::string>& names);

/// The Boost option descriptions of every key (values as strings), with the numbered keys
/// instantiated for each of `numbered_sections` ("irregularity.1", "defect.3", ...), for the command
/// line (io/run_command.cpp); INI text is read by read_ini alone.
boost::program_options::options_description config_options(const std::vector<std::string>& numbered_sections);

/// The assignments of an INI text, in file order, each with its origin "<name>:<line>" (the grammar:
/// io/config/ini_reader.cpp; a leading UTF-8 byte-order mark is skipped). Refuses lines that are not
/// INI, unknown keys and sections (with a "did you mean"), and a key given twice. Throws ConfigError.
std::vector<Assignment> read_ini(const InputSource& source);

/// The `key = value` lines of an INI text by read_ini's grammar (the section's name before each key:
/// "grid.vehicle.speed"), in file order with their origins, without checking the names against the
/// schema or for repeats: for INI files of another vocabulary (the study file, io/study/).
std::vector<Assignment> read_ini_lines(const InputSource& source);

/// The schema's entry of a full key name ("irregularity.2.depth"), or nullptr when it is none.
const KeySpec* find_input_key(const std::string& name);
/// "" when `name` is an input key, else why not with a suggestion ("unknown key; did you mean
/// track.sleepers?").
std::string input_key_refusal(const std::string& name);

/// Defaults (model/parameters.hpp), then the file's assignments, then the command line's (they win);
/// each value checked against its key's rule, then the defaults that need the track or a file
/// ([irregularity.N] end = the track's end for corrugation and random; a measured profile's CSV read,
/// a relative `file` taken from the directory of the INI file that names it, `file` replaced by the
/// absolute path read), then the checks that need no model object (output.summary differs from
/// output.file; the track's DOFs within the frontal solver's int32 index). The rules of the physics
/// (integrator stability, damping, the train's geometry and place on the track, the time steps, the
/// contact patch, every irregularity, track defect and wheel defect) apply when the run is planned:
/// io/run_validation.hpp (validate_input = parse_config + plan_run).
/// `input_name` names the input in messages that concern no single assignment. Throws ConfigError.
model::Config build_config(const std::vector<Assignment>& file, const std::vector<Assignment>& command_line,
                           const std::string& input_name);

/// read_ini + build_config.
model::Config parse_config(const InputSource& source, const std::vector<Assignment>& command_line = {});

/// Where each key in force was set, for messages about a Config that parse_config accepted (the
/// check of the run's sizes against the machine, io/run_limits.hpp): the command line's assignment,
/// else the file's, else the input's name (a default).
class KeySources {
 public:
  /// Reads `source` again (read_ini); throws ConfigError as read_ini does.
  KeySources(const InputSource& source, const std::vector<Assignment>& command_line);
  /// Throws ConfigError "<origin>: <key> = <value as written, or config's value>: <reason>".
  [[noreturn]] void refuse(const model::Config& config, const std::string& key,
                           const std::string& reason) const;
  /// A refusal of the model as a ConfigError: "<origin>: <key> = <value as written, or
  /// error.value()>: <error.allowed()>"; "<input name>: <what>" when it names no key.
  [[noreturn]] void refuse(const model::InputError& error) const;
  /// 2 for a key set on the command line, 1 in the file, 0 for a default.
  int rank(const std::string& key) const;
  /// The key to name for a track too large: track.elements_per_bay when a more senior source set it
  /// than track.sleepers, else track.sleepers.
  std::string size_key() const;

 private:
  std::string input_name_;
  std::vector<Assignment> given_;  ///< the file's, then the command line's (the last one wins)
};

/// The configuration as a loadable INI, every key with its value and a `# unit, allowed` comment;
/// parse_config of the result gives back `config` exactly (doubles in shortest round-trip form).
std::string format_config(const model::Config& config);

/// Every key with unit, default and allowed values, for --help.
std::string format_keys_help();

/// The reference of every key as Markdown (docs/input.md is this text).
std::string format_keys_markdown();

/// A number in the shortest form that reads back to the same double.
std::string format_real(double value);

}  // namespace dati::io
