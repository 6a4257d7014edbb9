#pragma once
// The input of a benchmark program: an INI file's name and text, or the embedded default input.

#include <cstdio>
#include <stdexcept>
#include <string>

#include "io/config.hpp"
#include "io/default_input.hpp"

namespace dati::bench {

/// The text of `file` (the embedded default input when empty); `program` names the caller in errors.
inline io::InputSource read_input_source(const std::string& file, const std::string& program) {
  if (file.empty()) return {io::kDefaultInputName, std::string(io::kDefaultInputText)};
  std::FILE* f = std::fopen(file.c_str(), "rb");
  if (f == nullptr) throw std::runtime_error(program + ": cannot open " + file);
  std::string text;
  char buffer[4096];
  for (std::size_t got; (got = std::fread(buffer, 1, sizeof buffer, f)) > 0;) text.append(buffer, got);
  std::fclose(f);
  return {file, text};
}

}  // namespace dati::bench
