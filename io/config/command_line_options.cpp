// The Boost.Program_options descriptions of every key (io/config.hpp config_options), for the
// command line (io/run_command.cpp). INI files are not read with them: ini_reader.cpp reads INI text.
#include <boost/program_options.hpp>

#include "io/config/internal.hpp"

namespace dati::io {

namespace po = boost::program_options;
using namespace config_detail;

po::options_description config_options(const std::vector<std::string>& numbered_sections) {
  po::options_description options("Input keys (see dati run --help)");
  for (const auto& spec : config_schema()) {
    if (spec.numbered()) {
      for (const auto& section : numbered_sections) {
        if (family_like(section)->name != spec.family()) continue;
        options.add_options()((section + "." + spec.key).c_str(), po::value<std::string>(),
                              spec.help.c_str());
      }
    } else {
      options.add_options()(spec.name().c_str(), po::value<std::string>(), spec.help.c_str());
    }
  }
  return options;
}

}  // namespace dati::io
