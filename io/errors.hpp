#pragma once
// The two error classes of io/, each mapped to an exit status by the command line (io/cli.hpp).
//
// ConfigError: bad input (unknown key, malformed or out-of-range value, inconsistent keys, a train
//   that leaves the track). The message is ONE line:
//     <file>:<line>: <section.key> = <value>: <what is allowed>
//   with "command line" in place of <file>:<line> for --section.key=value arguments. Exit status 2.
// IoError: a result file (HDF5, JSON) that cannot be created or written. The message names the path
//   and the operation. Exit status 4.

#include <stdexcept>
#include <string>

namespace dati::io {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace dati::io
