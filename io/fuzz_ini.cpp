// libFuzzer target for the INI reader (io/config/ini_reader.cpp, the only reader of INI text) and
// the configuration builder (io/config.hpp): any bytes must either give a Config or a ConfigError;
// anything else (another exception, a crash, a leak, an out-of-bounds access under
// AddressSanitizer) is a bug. A Config accepted must print (format_config) as an INI that reads
// back to the same Config, which prints as the same text, and its run plan (io/run_validation.hpp:
// the model's rules, solver/run_plan.hpp) must either be built or refused with a ConfigError — for
// tracks and trains small enough to plan quickly (the sizes below). Built only with clang and
// -DDATI_BUILD_FUZZ=ON (io/CMakeLists.txt); `cmake --build <dir> --target fuzz` runs it for
// DATI_FUZZ_SECONDS on the corpus in tests/fuzz/ini (see .ci/run).
#include <cstddef>
#include <cstdint>
#include <string>

#include "io/config.hpp"
#include "io/run_validation.hpp"

namespace {

/// Small enough to plan in well under a millisecond or so: the model objects of a plan grow with
/// the track, the train and the irregularities' spans.
bool small_enough_to_plan(const dati::model::Config& config) {
  if (config.track.sleepers > 2000 || config.track.elements_per_bay > 16) return false;
  if (config.vehicle.count > 8 || config.vehicle.wheel_loads.size() > 64) return false;
  if (config.track.sleeper_spacing * static_cast<double>(config.track.sleepers) > 2000.0) return false;
  if (config.irregularities.size() > 8 || config.defects.size() > 8 || config.wheel_defects.size() > 8)
    return false;
  // A zone with a short sleeper_spacing puts many sleepers in few metres: the track's length is
  // bounded by the sleepers' count above, whatever the spacing; fields cost one pass per field.
  if (config.zones.size() > 8 || config.fields.size() > 8) return false;
  // A random profile is sampled at construction on a grid set by its shortest wavelength: its cost
  // is the keys' to choose, not the plan's.
  for (const auto& irregularity : config.irregularities)
    if (irregularity.type == "random") return false;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Inputs are text files of a few KiB; longer ones only slow the search down.
  if (size > 16 * 1024) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const dati::io::InputSource source{"fuzz.ini", text};
    const dati::model::Config config = dati::io::build_config(dati::io::read_ini(source), {}, source.name);
    // What is accepted must print as a loadable INI that gives the same text again.
    const std::string printed = dati::io::format_config(config);
    const dati::model::Config again = dati::io::parse_config({"printed.ini", printed});
    if (dati::io::format_config(again) != printed) __builtin_trap();
    // The model's rules: a plan, or a ConfigError naming where.
    if (small_enough_to_plan(config)) (void)dati::io::plan_run(config, dati::io::KeySources(source, {}));
  } catch (const dati::io::ConfigError&) {
    // The expected refusal of a bad input.
  }
  return 0;
}
