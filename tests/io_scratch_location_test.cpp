// The real `dati` executable (DATI_EXE) with the system temp directory on a tmpfs: an out-of-core
// run puts its scratch file in /var/tmp instead, says so in one line on stderr, and leaves no
// scratch file anywhere; --dry-run shows that directory; a tmpfs named by solver.scratch_dir is an
// I/O failure whose message names a fix that exists.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/cli.hpp"
#include "io_testing.hpp"

namespace dati::io {
namespace {

using test_support::on_tmpfs;
using test_support::ScopedEnvironment;
using testing::CommandResult;
using ::testing::HasSubstr;
using testing::run_dati;
using testing::TempDir;

/// The frontal solver's scratch files (named dati-frontal-XXXXXX) in `directory`, sorted.
std::vector<std::string> scratch_files(const char* directory) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(directory)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("dati-frontal-", 0) == 0) names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

/// Names in `after` that are not in `before` (both sorted).
std::vector<std::string> new_names(const std::vector<std::string>& before,
                                   const std::vector<std::string>& after) {
  std::vector<std::string> added;
  std::set_difference(after.begin(), after.end(), before.begin(), before.end(), std::back_inserter(added));
  return added;
}

class IoScratchLocation : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!on_tmpfs("/dev/shm")) GTEST_SKIP() << "/dev/shm is not a tmpfs here";
    if (on_tmpfs("/var/tmp") || ::access("/var/tmp", W_OK | X_OK) != 0) {
      GTEST_SKIP() << "/var/tmp is not a writable disk directory here";
    }
  }
};

TEST_F(IoScratchLocation, TmpfsTempDirectoryRunsOutOfCoreInVarTmpWithOneNote) {
  TempDir dir;  // made before TMPDIR changes
  const std::vector<std::string> var_tmp_before = scratch_files("/var/tmp");
  const std::vector<std::string> shm_before = scratch_files("/dev/shm");
  CommandResult run;
  CommandResult quiet;
  {
    ScopedEnvironment tmpdir("TMPDIR", "/dev/shm");
    run = run_dati({"run", "--solver.memory_budget=1M", "--output.summary=s.json"}, dir);
    quiet = run_dati({"run", "--quiet", "--solver.memory_budget=1M", "--output.file=q.h5"}, dir);
  }
  const std::string note =
      "note: the system temp directory /dev/shm (TMPDIR) is a tmpfs (memory, not disk), so the scratch file "
      "goes to /var/tmp instead (solver.scratch_dir chooses the directory)\n";
  EXPECT_EQ(run.status, kExitSuccess) << run.err;
  // Once, before the progress lines.
  EXPECT_EQ(run.err.rfind(note, 0), 0u) << run.err;
  EXPECT_EQ(run.err.find(note, 1), std::string::npos) << run.err;
  EXPECT_EQ(run.err.find("tmpfs", note.size()), std::string::npos) << run.err;
  // --quiet silences the progress, not the note: stderr is that one line.
  EXPECT_EQ(quiet.status, kExitSuccess) << quiet.err;
  EXPECT_EQ(quiet.err, note);
  // The factor really went through the scratch file.
  const auto summary = nlohmann::json::parse(testing::read_file(dir.file("s.json")));
  EXPECT_EQ(summary["status"], "completed") << summary.dump();
  EXPECT_GT(summary["run"]["scratch_bytes_written"].get<std::int64_t>(), 0) << summary.dump();
  EXPECT_EQ(new_names(var_tmp_before, scratch_files("/var/tmp")), std::vector<std::string>{});
  EXPECT_EQ(new_names(shm_before, scratch_files("/dev/shm")), std::vector<std::string>{});
}

TEST_F(IoScratchLocation, DryRunShowsTheResolvedDirectory) {
  TempDir dir;
  ScopedEnvironment tmpdir("TMPDIR", "/dev/shm");
  const CommandResult dry = run_dati({"run", "--dry-run", "--solver.memory_budget=1M"}, dir);
  EXPECT_EQ(dry.status, kExitSuccess) << dry.err;
  EXPECT_THAT(dry.out, HasSubstr("\nscratch_bytes: "));
  EXPECT_THAT(dry.out, HasSubstr(" (in /var/tmp)\n"));
  EXPECT_THAT(dry.out, ::testing::Not(HasSubstr("scratch_bytes: 0 ")));
}

TEST_F(IoScratchLocation, ExplicitTmpfsIsAnIoFailureNamingAFixThatExists) {
  TempDir dir;
  const CommandResult refused = run_dati(
      {"run", "--analysis.type=static", "--solver.memory_budget=1M", "--solver.scratch_dir=/dev/shm"}, dir);
  EXPECT_EQ(refused.status, kExitIoFailure);
  EXPECT_EQ(refused.err,
            "dati: I/O failure: scratch: solver.scratch_dir = /dev/shm: a tmpfs (memory, not disk); choose a "
            "directory on a disk, or solver.memory_budget = 0 to keep the factor in memory\n");
}

}  // namespace
}  // namespace dati::io
