// libFuzzer target for the result readers: `dati info`, `dati report`, `dati compare` (against
// itself and against the pristine seed DATI_FUZZ_RESULT_SEED) and check_result_file, on a mutated
// copy of a real result file. Each may give its text or throw IoError or ConfigError (a damaged or a
// foreign file, io/errors.hpp); anything else is a bug: a crash, an AddressSanitizer report, another
// exception (std::terminate), or an HDF5 identifier left open after the readers returned (trap).
// Built only with clang and -DDATI_BUILD_FUZZ=ON (io/CMakeLists.txt); `cmake --build <dir> --target
// fuzz` runs it for DATI_FUZZ_SECONDS on a copy of the corpus tests/fuzz/results (see .ci/run).
#include <hdf5.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "io/compare.hpp"
#include "io/errors.hpp"
#include "io/hdf5_file.hpp"
#include "io/report.hpp"
#include "io/result_check.hpp"

#ifndef DATI_FUZZ_RESULT_SEED
#error "DATI_FUZZ_RESULT_SEED: the path of the pristine seed result file"
#endif

/// LeakSanitizer: HDF5 1.10.8 itself leaks small blocks on some error paths (reading a damaged
/// object); only leaks whose allocation is in dati's code count.
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libhdf5_serial.so\n";
}

namespace {

/// The input, written to a file of its own for this process (HDF5 reads files, not buffers).
const std::string& input_path() {
  static const std::string path = "/tmp/dati-fuzz-results-" + std::to_string(getpid()) + ".h5";
  return path;
}

template <class Read>
void expect_clean(Read read) {
  try {
    read();
  } catch (const dati::io::IoError&) {
    // A damaged file: the documented refusal.
  } catch (const dati::io::ConfigError&) {
    // Not a dati result file (not HDF5, or another program's HDF5 file).
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Result files of the seed's size (a few hundred KiB at most); larger inputs only slow it down.
  if (size > 1024 * 1024) return 0;
  const std::string& path = input_path();
  {
    std::FILE* out = std::fopen(path.c_str(), "wb");
    if (!out) __builtin_trap();
    if (size > 0 && std::fwrite(data, 1, size, out) != size) __builtin_trap();
    std::fclose(out);
  }
  const dati::io::CompareOptions options;
  expect_clean([&] { (void)dati::io::info_text(path); });
  expect_clean([&] { (void)dati::io::report_text(path); });
  expect_clean([&] { (void)dati::io::compare_files(path, path, options); });
  expect_clean([&] { (void)dati::io::compare_files(path, DATI_FUZZ_RESULT_SEED, options); });
  expect_clean([&] {
    dati::io::h5::Handle file = dati::io::open_result_file(path);
    (void)dati::io::check_result_file(file.get(), path);
  });
  // Every identifier the readers opened is closed again (files, groups, datasets, attributes...).
  if (H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL) != 0) __builtin_trap();
  std::remove(path.c_str());
  return 0;
}
