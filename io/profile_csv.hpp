#pragma once
// Measured rail profiles as CSV text: the reader behind the `measured` irregularity type
// (model::TabulatedIrregularity takes the points; model/ never reads files).
//
// Format, one point per line:
//   x,r          x along the track (m), r the irregularity (m; r > 0 lowers the rail surface, a dip)
// - a leading UTF-8 byte-order mark is skipped;
// - fields separated by one comma, blanks around them ignored; numbers in C-locale syntax
//   ("1.5", "-2e-4", "+3"); CRLF line ends accepted;
// - `#` starts a comment anywhere on a line; blank and comment-only lines are skipped;
// - the first non-blank line may be a header whose two fields are both non-numeric ("x,r",
//   "x_m, r_m"); any other non-numeric field is an error;
// - at least 2 rows; x strictly increasing; every value finite.
// Errors are io::ConfigError (input error, exit status 2) with a one-line message
//   <source>:<line>: '<the line's text>': <what was expected>
// (the text cut after 60 bytes and its control and non-ASCII bytes escaped as \xNN)
// e.g. "track.csv:7: '1.25,abc': r = 'abc' is not a number; expected x,r as two real numbers (m)".

#include <cstdint>
#include <istream>
#include <string>
#include <vector>

#include "io/errors.hpp"
#include "model/parameters.hpp"

namespace dati::io {

/// The points of a profile, x strictly increasing, all finite, at least 2.
struct ProfileTable {
  std::vector<double> x;  ///< m
  std::vector<double> r;  ///< m, > 0 lowers the rail surface
};

/// Parses the CSV text of `in`; `source_name` names it in messages (a path, "irregularity.2.file").
/// Throws ConfigError.
ProfileTable parse_profile_csv(std::istream& in, std::string source_name);

/// Opens `path` and parses it; a file that cannot be opened or read is a ConfigError naming the path
/// and the system's reason.
ProfileTable read_profile_csv(const std::string& path);

/// Measured support values ([track] supports_file), the same hygiene as the profiles above (byte-order
/// mark, one comma between fields, blanks, CRLF, `#` comments, blank lines, finite numbers, one-line
/// "<source>:<line>: '<text>': <what>" messages), with a header line that is required:
///   x,pad.stiffness,ballast.stiffness      rows at x (m), strictly increasing
///   sleeper,ballast.stiffness              rows at sleeper indices (integers, 0 <= i < sleepers,
///                                          strictly increasing)
/// The other columns are support keys (model::support_key_name; not sleeper_spacing), each once, at
/// least one; every row has every column; the values are >= 0. At least one row. `file` of the result
/// is `source_name`.
model::SupportTableParams parse_support_csv(std::istream& in, std::string source_name, std::int64_t sleepers);

/// Opens `path` and parses it (parse_support_csv); a file that cannot be opened is a ConfigError.
model::SupportTableParams read_support_csv(const std::string& path, std::int64_t sleepers);

}  // namespace dati::io
