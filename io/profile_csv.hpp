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

#include <istream>
#include <string>
#include <vector>

#include "io/errors.hpp"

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

}  // namespace dati::io
