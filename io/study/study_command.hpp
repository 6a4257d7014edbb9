#pragma once
// `dati study ...` (docs/studies.md):
//
//   dati study plan STUDY.ini -o DIR [--dry-run]   validate every case, write the study directory
//   dati study run DIR [--jobs N] [--case I] [--retry-failed]
//   dati study gather DIR                          DIR/study.h5, DIR/study.csv, DIR/study-statistics.csv
//   dati study status DIR                          done / running / failed / pending
//   dati study --help                              the commands and the study file's vocabulary

#include <iosfwd>
#include <string>
#include <vector>

#include "io/cli.hpp"

namespace dati::io {

/// `dati study ARGUMENTS`; throws ConfigError / IoError like the other commands.
int study_command(const std::vector<std::string>& arguments, std::ostream& out, std::ostream& err,
                  const CliEnvironment& environment);

}  // namespace dati::io
