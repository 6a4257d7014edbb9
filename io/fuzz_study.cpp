// libFuzzer target for the study file (io/study/study_file.hpp) and the cases it makes
// (io/study/study_plan.hpp study_case, io/study/draws.hpp): any bytes must either give a StudyFile
// or a ConfigError; anything else (another exception, a crash, an out-of-bounds access under
// AddressSanitizer) is a bug. For an accepted study of at most kMaxFuzzedCases cases, every case
// must sit on its grid point and sample, set every varied key once, draw finite values, and be the
// same when drawn twice. Built only with clang and -DDATI_BUILD_FUZZ=ON (io/CMakeLists.txt); the
// `fuzz` target runs it on the corpus in tests/fuzz/study (see .ci/run).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "io/config/codecs.hpp"
#include "io/study/study_file.hpp"
#include "io/study/study_plan.hpp"

namespace {

constexpr std::int64_t kMaxFuzzedCases = 1000;

void check_cases(const dati::io::study::StudyFile& study) {
  const std::int64_t cases = study.cases();
  if (cases < 1 || cases > dati::io::study::kMaxCases) __builtin_trap();
  if (cases > kMaxFuzzedCases) return;
  const std::size_t keys = dati::io::study::varied_keys(study).size();
  const std::int64_t samples = study.samples > 0 ? study.samples : 1;
  for (std::int64_t n = 0; n < cases; ++n) {
    const dati::io::study::StudyCase c = dati::io::study::study_case(study, n);
    if (c.overrides.size() != keys || c.grid_point * samples + c.sample != n) __builtin_trap();
    if (c.grid_point < 0 || c.grid_point >= study.grid_points()) __builtin_trap();
    for (std::size_t k = study.grid.size() + study.zip.size(); k < keys; ++k) {
      const auto value = dati::io::config_detail::read_real(c.overrides[k].value);
      if (!value || !std::isfinite(*value)) __builtin_trap();
    }
    const dati::io::study::StudyCase again = dati::io::study::study_case(study, n);
    for (std::size_t k = 0; k < keys; ++k)
      if (again.overrides[k].value != c.overrides[k].value) __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 16 * 1024) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    check_cases(dati::io::study::read_study_file({"fuzz-study.ini", text}));
  } catch (const dati::io::ConfigError&) {
    // The expected refusal of a bad study file.
  }
  return 0;
}
