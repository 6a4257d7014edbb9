// The commands and robustness paths, on the real `dati` executable:
// report and info, compare's exit codes on equal, perturbed and reshaped files, --dry-run's figures
// against an actual run, SIGINT / SIGTERM (once and twice) sent to a running dati, SIGKILL mid-run
// and what the file holds afterwards (readable up to its last flush, C API and h5py, or refused on
// one line by info, report and compare; both outcomes also made deterministically), and a full
// output disk (RLIMIT_FSIZE, /dev/full).
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/cli.hpp"
#include "io/hdf5_file.hpp"
#include "io_testing.hpp"

namespace dati::io {
namespace {

using testing::BackgroundDati;
using testing::CommandResult;
using ::testing::HasSubstr;
using testing::line_count;
using ::testing::Not;
using testing::run_dati;
using testing::TempDir;

/// A short dynamic run of the default case: 0.05 s (500 steps), enough for every series.
const std::vector<std::string> kShortRun = {"run", "--time.duration=0.05", "--quiet"};

std::vector<std::string> with(std::vector<std::string> arguments, const std::vector<std::string>& more) {
  arguments.insert(arguments.end(), more.begin(), more.end());
  return arguments;
}

/// The scratch files (the frontal solver's) in a directory.
std::vector<std::string> scratch_files(const TempDir& dir) {
  std::vector<std::string> names;
  for (const auto& name : dir.entries())
    if (name.rfind("dati", 0) == 0 && name.find(".h5") == std::string::npos &&
        name.find(".json") == std::string::npos)
      names.push_back(name);
  return names;
}

TEST(IoCommands, ReportPrintsTheTableOfTheRunAndInfoItsMetadata) {
  TempDir dir;
  for (const bool dynamic : {true, false}) {
    const std::vector<std::string> run =
        dynamic ? std::vector<std::string>{"run", "--time.duration=0.05", "--output.file=r.h5"}
                : std::vector<std::string>{"run", "--analysis.type=static", "--output.file=r.h5"};
    const CommandResult ran = run_dati(run, dir);
    ASSERT_EQ(ran.status, 0) << ran.err;
    const CommandResult report = run_dati({"report", "r.h5"}, dir);
    EXPECT_EQ(report.status, 0) << report.err;
    EXPECT_EQ(report.out, ran.out) << "the table of `dati report` differs from the run's";
    const CommandResult info = run_dati({"info", "r.h5"}, dir);
    ASSERT_EQ(info.status, 0) << info.err;
    EXPECT_THAT(info.out, HasSubstr("status:        completed\n"));
    EXPECT_THAT(info.out, HasSubstr("input:         embedded:paper-ice2.ini\n"));
    EXPECT_THAT(info.out, HasSubstr("DOFs:          598\n"));
    EXPECT_THAT(info.out, HasSubstr("track:         199 rail nodes, 100 sleepers\n"));
    EXPECT_THAT(info.out, HasSubstr("solver:        frontal, max front "));
    EXPECT_THAT(info.out, ::testing::ContainsRegex("started: +20[0-9][0-9]-"));
    EXPECT_THAT(info.out, ::testing::ContainsRegex("libraries: +HDF5 1\\.10"));
    if (dynamic) {
      EXPECT_THAT(info.out, HasSubstr("steps:         501 written of 500 planned"));
      // The windowed step (default window_tolerance 1e-12): what it solved and what it dropped.
      EXPECT_THAT(info.out, ::testing::ContainsRegex("window: +mean [0-9.]+ DOFs per step, largest [0-9]+, "
                                                     "largest state dropped [0-9.e+-]+ of the maxima\n"));
    } else {
      EXPECT_THAT(info.out, ::testing::Not(HasSubstr("window:")));
    }
  }
  // Usage and file errors.
  EXPECT_EQ(run_dati({"report"}, dir).status, kExitInputError);
  EXPECT_EQ(run_dati({"info", "a.h5", "b.h5"}, dir).status, kExitInputError);
  const CommandResult missing = run_dati({"report", "missing.h5"}, dir);
  EXPECT_EQ(missing.status, kExitIoFailure);
  EXPECT_EQ(line_count(missing.err), 1u) << missing.err;
  EXPECT_THAT(missing.err, HasSubstr("missing.h5"));
}

/// Multiplies one value of a dataset in place by (1 + relative).
void perturb(const std::string& path, const std::string& dataset, hsize_t row, hsize_t column,
             double relative) {
  h5::Handle file = h5::open_file(path, true);
  h5::Handle data = h5::open_dataset(file.get(), dataset);
  h5::Handle space(H5Dget_space(data.get()), "space");
  const hsize_t start[2] = {row, column}, count[2] = {1, 1};
  h5::check(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr), "select");
  h5::Handle memory(H5Screate_simple(1, count, nullptr), "memory");
  double value = 0.0;
  h5::check(H5Dread(data.get(), H5T_NATIVE_DOUBLE, memory.get(), space.get(), H5P_DEFAULT, &value), "read");
  value *= 1.0 + relative;
  h5::check(H5Dwrite(data.get(), H5T_NATIVE_DOUBLE, memory.get(), space.get(), H5P_DEFAULT, &value), "write");
}

TEST(IoCommands, CompareInCoreAgainstOutOfCoreIsIdentityAndPerturbationsAreFound) {
  TempDir dir;
  ASSERT_EQ(run_dati(with(kShortRun, {"--output.file=a.h5"}), dir).status, 0);
  ASSERT_EQ(run_dati(with(kShortRun, {"--output.file=b.h5", "--solver.memory_budget=1M",
                                      "--solver.scratch_dir=" + dir.path().string()}),
                     dir)
                .status,
            0);
  // In-core and out-of-core frontal runs: bitwise identical (rtol = atol = 0).
  const CommandResult same = run_dati({"compare", "a.h5", "b.h5"}, dir);
  EXPECT_EQ(same.status, 0) << same.out;
  EXPECT_THAT(same.out, HasSubstr("a.h5 and b.h5 agree within rtol = 0, atol = 0"));
  EXPECT_THAT(same.out, HasSubstr("not compared"));

  // One value changed by 1e-6 (relative): found with its dataset and index; within rtol 1e-5 it agrees.
  std::filesystem::copy_file(dir.file("a.h5"), dir.file("c.h5"));
  perturb(dir.file("c.h5"), "/observables/contact_force/value", 100, 1, 1e-6);
  const CommandResult changed = run_dati({"compare", "a.h5", "c.h5"}, dir);
  EXPECT_EQ(changed.status, kExitDifferent) << changed.out;
  EXPECT_THAT(changed.out,
              HasSubstr("/observables/contact_force/value: 1 of 2004 values differ; worst at [100, 1]"));
  EXPECT_EQ(run_dati({"compare", "a.h5", "c.h5", "--rtol", "1e-5"}, dir).status, 0);
  EXPECT_EQ(run_dati({"compare", "a.h5", "c.h5", "--rtol=1e-7"}, dir).status, kExitDifferent);
  // |a - b| ~ 0.1 N at ~1e5 N: an absolute tolerance of 1 N accepts it.
  EXPECT_EQ(run_dati({"compare", "--atol=1", "a.h5", "c.h5"}, dir).status, 0);

  // A dataset present in one file only, and datasets of another shape (a longer run).
  std::filesystem::copy_file(dir.file("a.h5"), dir.file("d.h5"));
  {
    h5::Handle file = h5::open_file(dir.file("d.h5"), true);
    h5::check(H5Ldelete(file.get(), "/envelopes/max/rail", H5P_DEFAULT), "delete");
  }
  const CommandResult missing = run_dati({"compare", "a.h5", "d.h5", "--rtol=1"}, dir);
  EXPECT_EQ(missing.status, kExitDifferent);
  EXPECT_THAT(missing.out, HasSubstr("/envelopes/max/rail: only in a.h5"));
  ASSERT_EQ(run_dati({"run", "--time.duration=0.06", "--quiet", "--output.file=e.h5"}, dir).status, 0);
  const CommandResult longer = run_dati({"compare", "a.h5", "e.h5", "--rtol=1"}, dir);
  EXPECT_EQ(longer.status, kExitDifferent);
  EXPECT_THAT(longer.out, HasSubstr("shape 501 x 4 in a.h5, 601 x 4 in e.h5"));

  // Usage errors exit 2, unreadable files 4.
  EXPECT_EQ(run_dati({"compare", "a.h5"}, dir).status, kExitInputError);
  EXPECT_EQ(run_dati({"compare", "a.h5", "b.h5", "--rtol=-1"}, dir).status, kExitInputError);
  EXPECT_EQ(run_dati({"compare", "a.h5", "b.h5", "--tol=1"}, dir).status, kExitInputError);
  EXPECT_EQ(run_dati({"compare", "a.h5", "nothing.h5"}, dir).status, kExitIoFailure);
}

/// The integer after "<name>: " in `text`, or -1.
long long figure(const std::string& text, const std::string& name) {
  // A plain search (std::regex trips GCC 12's -Wmaybe-uninitialized in the asan preset's build).
  const std::string key = name + ": ";
  for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1)) {
    const std::size_t digits = at + key.size();
    if ((at == 0 || text[at - 1] == '\n') && digits < text.size() &&
        std::isdigit(static_cast<unsigned char>(text[digits])))
      return std::stoll(text.substr(digits));
  }
  return -1;
}

TEST(IoCommands, DryRunFiguresMatchAnActualRunAndNothingIsWritten) {
  TempDir dir;
  const std::vector<std::string> run = {"run",
                                        "--time.duration=0.05",
                                        "--solver.memory_budget=1M",
                                        "--solver.scratch_dir=" + dir.path().string(),
                                        "--output.file=r.h5",
                                        "--output.snapshot_interval=100",
                                        "--quiet"};
  const CommandResult dry = run_dati(with(run, {"--dry-run"}), dir);
  ASSERT_EQ(dry.status, 0) << dry.err;
  EXPECT_EQ(dir.entries(), std::vector<std::string>{}) << "a dry run writes nothing";
  const CommandResult real = run_dati(with(run, {"--output.summary=s.json"}), dir);
  ASSERT_EQ(real.status, 0) << real.err;
  const auto summary = nlohmann::json::parse(testing::read_file(dir.file("s.json")));
  EXPECT_EQ(figure(dry.out, "dofs"), summary["dofs"].get<long long>());
  EXPECT_EQ(figure(dry.out, "steps"), summary["steps"].get<long long>());
  EXPECT_EQ(figure(dry.out, "max_front"), summary["run"]["max_front"].get<long long>());
  EXPECT_EQ(figure(dry.out, "predicted_factor_bytes"), summary["run"]["factor_bytes"].get<long long>());
  // The windowed step (the default window_tolerance = 1e-12) reports its window: the reach of K^-1,
  // the DOFs solved per step (fewer than the track's), and the largest state it set to zero relative
  // to the maxima, which never exceeds the tolerance.
  const auto& window = summary["window"];
  EXPECT_EQ(window["tolerance"].get<double>(), 1e-12);
  EXPECT_GT(window["reach_dofs"].get<long long>(), 0);
  EXPECT_GT(window["mean_dofs"].get<double>(), 0.0);
  EXPECT_LE(window["mean_dofs"].get<double>(), window["largest_dofs"].get<double>());
  EXPECT_LE(window["largest_dofs"].get<long long>(), summary["dofs"].get<long long>());
  EXPECT_GE(window["largest_dropped"].get<double>(), 0.0);
  EXPECT_LE(window["largest_dropped"].get<double>(), 1e-12);
  // The scratch file holds whole blocks: its size is what one factorization writes.
  EXPECT_EQ(figure(dry.out, "scratch_bytes"), summary["run"]["scratch_bytes_written"].get<long long>());
  // The output estimate is an upper bound (no compression counted); deflate on these smooth series
  // saves 10-30 %, so the file is at least half of it: a looser bound would not catch a missing term.
  const auto file_bytes = static_cast<long long>(std::filesystem::file_size(dir.file("r.h5")));
  EXPECT_LE(file_bytes, figure(dry.out, "output_bytes"));
  EXPECT_GE(2 * file_bytes, figure(dry.out, "output_bytes"));
  // Snapshots at steps 0, 100, ..., 500.
  EXPECT_EQ(figure(dry.out, "snapshots"), 6);
  h5::Handle file = h5::open_file(dir.file("r.h5"));
  EXPECT_EQ(h5::read_int64s(file.get(), "/snapshots/step").size(), 6u);
}

/// A run long enough to be stopped: the train stands still (speed 0) for 1000 s of 0.1 ms steps,
/// the factor out of core in `dir` (so a scratch file exists).
std::vector<std::string> long_run(const TempDir& dir) {
  return {"run",
          "--vehicle.speed=0",
          "--time.duration=1000",
          "--solver.memory_budget=1M",
          "--solver.scratch_dir=" + dir.path().string(),
          "--output.file=" + dir.file("long.h5"),
          "--output.summary=" + dir.file("long.json")};
}

/// Waits until the scratch file exists (the factorization has started), at most 10 s.
bool wait_for_scratch(const TempDir& dir) {
  for (int i = 0; i < 2000; ++i) {
    if (!scratch_files(dir).empty()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

TEST(IoCommands, SigintAndSigtermFinishTheStepWriteEverythingAndExit130) {
  for (const int number : {SIGINT, SIGTERM}) {
    TempDir dir;
    BackgroundDati dati(long_run(dir), dir);
    ASSERT_GT(dati.pid(), 0);
    ASSERT_TRUE(wait_for_scratch(dir)) << dati.err();
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // well into the step loop
    kill(dati.pid(), number);
    // Finishing a step and writing takes milliseconds; 20 s is for a loaded machine.
    ASSERT_EQ(dati.wait(20.0), kExitInterrupted) << dati.err();
    EXPECT_THAT(dati.err(), HasSubstr("finishing the current step"));
    EXPECT_EQ(scratch_files(dir), std::vector<std::string>{}) << "the scratch file must be removed";
    const auto summary = nlohmann::json::parse(testing::read_file(dir.file("long.json")));
    EXPECT_EQ(summary["status"], "interrupted");
    const long long steps = summary["steps"].get<long long>();
    EXPECT_GT(steps, 0);
    h5::Handle file = h5::open_file(dir.file("long.h5"));
    h5::Handle run = h5::open_group(file.get(), "/run");
    EXPECT_EQ(h5::string_attribute(run.get(), "status"), "interrupted");
    // Every step done is in the file: the initial state and steps 1 .. steps.
    EXPECT_EQ(h5::int_attribute(run.get(), "steps_written"), steps + 1);
    EXPECT_EQ(h5::read_doubles(file.get(), "/observables/pad_force/value").size(),
              static_cast<std::size_t>(steps + 1));
    EXPECT_TRUE(h5::exists(file.get(), "/maxima"));
  }
}

TEST(IoCommands, ASecondSignalEndsAtOnceAndRemovesTheScratchFile) {
  TempDir dir;
  BackgroundDati dati(long_run(dir), dir);
  ASSERT_TRUE(wait_for_scratch(dir)) << dati.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  // Back to back: the second arrives microseconds after the first, long before the orderly end
  // (which flushes the file and writes the summary, milliseconds). Two different signals, since two
  // of one kind sent before the first is delivered merge into one pending signal.
  kill(dati.pid(), SIGINT);
  kill(dati.pid(), SIGTERM);
  ASSERT_EQ(dati.wait(20.0), kExitInterrupted) << dati.err();
  EXPECT_THAT(dati.err(), HasSubstr("second signal: stopped at once"));
  EXPECT_EQ(scratch_files(dir), std::vector<std::string>{});
}

/// The two outcomes a reader of a killed run's file may report (io/result_check.hpp).
enum class KilledFile { Readable, Incomplete };

/// What `dati info`, `report` and `compare` must say of a file whose run did not end, and which
/// outcome info found. Readable: info prints the metadata with status "running" (exit 0); report
/// has no maxima and compare refuses the file (exit 4, one line each, naming the file).
/// Incomplete: all three refuse it on one line naming the file (exit 4), never a crash.
KilledFile expect_readers_agree(const std::string& path, const TempDir& dir) {
  const CommandResult info = run_dati({"info", path}, dir);
  const CommandResult report = run_dati({"report", path}, dir);
  const CommandResult compare = run_dati({"compare", path, path}, dir);
  for (const CommandResult* refused : {&report, &compare}) {
    EXPECT_EQ(refused->status, kExitIoFailure) << refused->err;  // not a signal (-1), not 0
    EXPECT_EQ(line_count(refused->err), 1u) << refused->err;
    EXPECT_THAT(refused->err, HasSubstr("dati: I/O failure: "));
    EXPECT_THAT(refused->err, HasSubstr(path));
    EXPECT_EQ(refused->out, "");
  }
  if (info.status == kExitSuccess) {
    EXPECT_THAT(info.out, HasSubstr("status:        running (the run did not end"));
    EXPECT_EQ(info.err, "");
    EXPECT_THAT(report.err, HasSubstr(path + ": no maxima: the run did not end (status running)"));
    EXPECT_THAT(compare.err, HasSubstr(path + ": the run did not end (status running"));
    return KilledFile::Readable;
  }
  EXPECT_EQ(info.status, kExitIoFailure) << info.err;
  EXPECT_EQ(line_count(info.err), 1u) << info.err;
  EXPECT_THAT(info.err, HasSubstr(path));
  EXPECT_THAT(info.err, ::testing::ContainsRegex("incomplete result file|cannot open file"));
  EXPECT_EQ(info.out, "");
  return KilledFile::Incomplete;
}

/// Waits (at most 20 s) until the file has at least `bytes` bytes.
bool wait_for_size(const std::string& path, std::uintmax_t bytes) {
  for (int i = 0; i < 4000; ++i) {
    std::error_code error;
    if (std::filesystem::file_size(path, error) >= bytes && !error) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

TEST(IoCommands, SigkillLeavesAFileReadableUpToItsLastFlushOrDetectablyIncomplete) {
  // A kill lands in a flush about once in 200 (docs/results-format.md): such a file must be refused
  // on one line by every reader (checked), and the run is killed again in a fresh directory until a
  // readable file, whose contents are checked below, comes out (5 tries: a spurious failure once in
  // 200^5).
  std::unique_ptr<TempDir> kept;
  for (int attempt = 0; attempt < 5 && !kept; ++attempt) {
    auto candidate = std::make_unique<TempDir>();
    const TempDir& dir = *candidate;
    BackgroundDati dati(long_run(dir), dir);
    ASSERT_TRUE(wait_for_scratch(dir)) << dati.err();
    // 1 MiB of results: about 7 flushes of 1024 steps (~140 KiB each) are on disk, whatever the
    // machine's load. Then a kill at a time that varies from run to run within a flush interval
    // (~17 ms unloaded), so that it lands in the step loop or, now and then, in a flush.
    ASSERT_TRUE(wait_for_size(dir.file("long.h5.partial"), std::uintmax_t{1} << 20)) << dati.err();
    std::this_thread::sleep_for(std::chrono::microseconds(std::random_device{}() % 20000));
    kill(dati.pid(), SIGKILL);
    EXPECT_EQ(dati.wait(20.0), -1);  // killed: no exit status
    // HDF5 1.10 without SWMR promises nothing after a kill: the file is either readable up to its
    // last flush or detectably incomplete (a kill during a flush). dati info decides which.
    const KilledFile outcome = expect_readers_agree(dir.file("long.h5.partial"), dir);
    std::printf("[  KILLED  ] the file is %s\n", outcome == KilledFile::Readable ? "readable" : "incomplete");
    if (outcome == KilledFile::Readable) kept = std::move(candidate);
  }
  ASSERT_TRUE(kept) << "five kills in a row left an incomplete file";
  const TempDir& dir = *kept;
  const std::string path = dir.file("long.h5.partial");

  // Readable: what the C API reads. Status "running" (the run never ended), steps_written a whole
  // number of flushes, and every series readable (fletcher32 checked) for at least those rows.
  {
    h5::Handle file = h5::open_file(path);
    h5::Handle run = h5::open_group(file.get(), "/run");
    EXPECT_EQ(h5::string_attribute(run.get(), "status"), "running");
    const std::int64_t written = h5::int_attribute(run.get(), "steps_written");
    EXPECT_GT(written, 0);
    EXPECT_EQ(written % 1024, 0);
    const std::vector<std::int64_t> steps = h5::read_int64s(file.get(), "/observables/wheel_position/step");
    ASSERT_GE(steps.size(), static_cast<std::size_t>(written));
    for (std::int64_t i = 0; i < written; ++i) ASSERT_EQ(steps[static_cast<std::size_t>(i)], i);
    for (const char* series :
         {"contact_force", "pad_force", "rail_midspan_acceleration", "vehicle_displacement"}) {
      std::vector<hsize_t> shape;
      EXPECT_NO_THROW(h5::read_doubles(file.get(), std::string("/observables/") + series + "/value", &shape))
          << series;
      EXPECT_GE(shape.empty() ? 0 : shape[0], static_cast<hsize_t>(written)) << series;
    }
  }
  // h5py reads the same.
  if (std::system("/usr/bin/python3 -c 'import h5py' 2>/dev/null") != 0) GTEST_SKIP() << "no h5py";
  const std::string command =
      "/usr/bin/python3 -c 'import sys, h5py; f = h5py.File(sys.argv[1], \"r\"); n = "
      "f[\"run\"].attrs[\"steps_written\"]; "
      "assert f[\"run\"].attrs[\"status\"] == \"running\"; "
      "assert (f[\"observables/pad_force/step\"][:n] == range(n)).all(); "
      "assert f[\"observables/contact_force/value\"][:n].shape == (n, 4)' " +
      testing::shell_quoted(path);
  EXPECT_EQ(std::system(command.c_str()), 0);
}

/// Overwrites `bytes` bytes of a file at `offset` with a pattern (what a torn write leaves).
void scribble(const std::string& path, haddr_t offset, std::size_t bytes) {
  const int fd = open(path.c_str(), O_WRONLY);
  ASSERT_GE(fd, 0) << path;
  const std::vector<char> junk(bytes, '\x5a');
  ASSERT_EQ(pwrite(fd, junk.data(), junk.size(), static_cast<off_t>(offset)), static_cast<ssize_t>(bytes));
  close(fd);
}

/// The file address of the chunk holding row `row` of a dataset.
haddr_t chunk_address(const std::string& path, const std::string& dataset, hsize_t row) {
  h5::Handle file = h5::open_file(path);
  h5::Handle data = h5::open_dataset(file.get(), dataset);
  const hsize_t offset[2] = {row, 0};
  unsigned filters = 0;
  haddr_t address = HADDR_UNDEF;
  hsize_t size = 0;
  h5::check(H5Dget_chunk_info_by_coord(data.get(), offset, &filters, &address, &size), "locate a chunk");
  return address;
}

TEST(IoCommands, WhatAKillCanLeaveIsReadUpToTheLastFlushOrRefusedOnOneLine) {
  // Deterministic versions of the outcomes of a kill, made from a finished file: 0.25 s = 2500
  // steps, two whole flushes and the rows of the end.
  TempDir dir;
  ASSERT_EQ(run_dati({"run", "--time.duration=0.25", "--output.file=done.h5", "--quiet"}, dir).status, 0);
  auto variant = [&dir](const std::string& name, std::int64_t steps_written) {
    std::filesystem::copy_file(dir.file("done.h5"), dir.file(name));
    h5::Handle file = h5::open_file(dir.file(name), true);
    h5::Handle run = h5::open_group(file.get(), "/run");
    h5::set_attribute(run.get(), "status", "running");  // as a run killed before its end leaves it
    h5::set_attribute(run.get(), "steps_written", steps_written);
    return dir.file(name);
  };
  // A kill between two flushes: status running, the rows of the last flush vouched for. Readable.
  const std::string between = variant("between.h5", 2048);
  EXPECT_EQ(expect_readers_agree(between, dir), KilledFile::Readable);

  // A kill during a flush, which wrote the counts but not all the rows they vouch for.
  const std::string short_rows = variant("short.h5", 4096);
  EXPECT_EQ(expect_readers_agree(short_rows, dir), KilledFile::Incomplete);
  EXPECT_THAT(
      run_dati({"info", short_rows}, dir).err,
      HasSubstr(short_rows + ": incomplete result file (status running: the run was killed or is still being "
                             "written): /observables/"));
  EXPECT_THAT(run_dati({"info", short_rows}, dir).err, HasSubstr("2501 rows, /run says 4096 are on disk"));

  // A chunk the index points to but whose bytes are not what was written: fletcher32 says so.
  const std::string torn = variant("torn.h5", 2048);
  scribble(torn, chunk_address(torn, "/observables/contact_force/value", 1024) + 16, 64);
  EXPECT_EQ(expect_readers_agree(torn, dir), KilledFile::Incomplete);
  EXPECT_THAT(run_dati({"info", torn}, dir).err, HasSubstr("/observables/contact_force/value"));

  // Metadata never written (the superblock says the file is longer): HDF5 cannot open it.
  const std::string cut = variant("cut.h5", 2048);
  std::filesystem::resize_file(cut, std::filesystem::file_size(cut) / 2);
  EXPECT_EQ(expect_readers_agree(cut, dir), KilledFile::Incomplete);
  EXPECT_THAT(run_dati({"info", cut}, dir).err, HasSubstr("cannot open file " + cut));
  EXPECT_THAT(run_dati({"info", cut}, dir).err, HasSubstr("damaged or left incomplete"));

  // The finished file itself: info and report read it, compare finds it equal to itself.
  EXPECT_EQ(run_dati({"info", dir.file("done.h5")}, dir).status, 0);
  EXPECT_EQ(run_dati({"report", dir.file("done.h5")}, dir).status, 0);
  EXPECT_EQ(run_dati({"compare", dir.file("done.h5"), dir.file("done.h5")}, dir).status, 0);
}

TEST(IoCommands, ProgressIsPlainLinesOnAFileABarOnATerminalAndNothingWhenQuiet) {
  TempDir dir;
  // stderr to a file: one line per 10 %.
  const CommandResult lines = run_dati({"run", "--time.duration=0.05", "--output.file=r.h5"}, dir);
  ASSERT_EQ(lines.status, 0) << lines.err;
  EXPECT_EQ(line_count(lines.err), 10u) << lines.err;
  EXPECT_THAT(lines.err, HasSubstr("dati: 10 % (50 of 500 steps"));
  EXPECT_THAT(lines.err, HasSubstr("dati: 100 % (500 of 500 steps"));
  EXPECT_EQ(lines.err.find('\r'), std::string::npos);
  // --quiet: nothing at all.
  const CommandResult quiet = run_dati({"run", "--time.duration=0.05", "--output.file=r.h5", "--quiet"}, dir);
  EXPECT_EQ(quiet.err, "");
  EXPECT_EQ(quiet.out, "");
  // A terminal: script(1) gives dati a pseudo-terminal; the bar is redrawn with carriage returns.
  if (std::system("command -v script > /dev/null 2>&1") != 0) GTEST_SKIP() << "no script(1) for a terminal";
  const std::string command = "cd " + testing::shell_quoted(dir.path().string()) + " && script -qec " +
                              testing::shell_quoted(testing::shell_quoted(DATI_EXE) +
                                                    " run --time.duration=0.05 --output.file=t.h5") +
                              " /dev/null > tty.txt 2>&1 < /dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0);
  const std::string terminal = testing::read_file(dir.file("tty.txt"));
  EXPECT_THAT(terminal, HasSubstr("\r["));
  EXPECT_THAT(terminal, HasSubstr("100.0 %  500/500 steps"));
  EXPECT_THAT(terminal, ::testing::ContainsRegex("steps/s  ETA 0:00"));
  EXPECT_EQ(terminal.find("dati: 10 %"), std::string::npos);
}

TEST(IoCommands, AFullOutputDiskIsOneLineAndExitFour) {
  TempDir dir;
  // The result file may not grow beyond 300 KiB (RLIMIT_FSIZE set by the shell's ulimit; SIGXFSZ
  // ignored so that write(2) fails with EFBIG): the run fails at a flush.
  const std::string command =
      "cd " + testing::shell_quoted(dir.path().string()) + " && sh -c \"ulimit -f 300; trap '' XFSZ; exec " +
      testing::shell_quoted(DATI_EXE) + " run --quiet --output.file=r.h5\" > out.txt 2> err.txt";
  const int raw = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(raw));
  EXPECT_EQ(WEXITSTATUS(raw), kExitIoFailure);
  const std::string err = testing::read_file(dir.file("err.txt"));
  // The error, and where the failed run's file is kept.
  EXPECT_EQ(line_count(err), 2u) << err;
  EXPECT_THAT(err, HasSubstr("dati: I/O failure: HDF5: cannot "));
  EXPECT_THAT(err, HasSubstr("File too large"));
  EXPECT_THAT(err, HasSubstr("this run's files are kept as r.h5.failed"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("r.h5")));
  // The failed file is never taken for a complete one: `dati info` refuses it in one line as
  // damaged or incomplete (its metadata could not all be written), or it says it is not completed.
  const CommandResult info = run_dati({"info", "r.h5.failed"}, dir);
  if (info.status == 0) {
    EXPECT_THAT(info.out, Not(HasSubstr("status:        completed"))) << info.out;
  } else {
    EXPECT_EQ(info.status, kExitIoFailure);
    EXPECT_EQ(line_count(info.err), 1u) << info.err;
    EXPECT_THAT(info.err, ::testing::AnyOf(HasSubstr("damaged"), HasSubstr("incomplete"))) << info.err;
  }

  // A summary path that is no regular file (/dev/full) is refused before anything is created:
  // dati writes whole files under a temporary name and renames them into place.
  const CommandResult summary = run_dati(
      {"run", "--analysis.type=static", "--output.file=s.h5", "--output.summary=/dev/full", "--quiet"}, dir);
  EXPECT_EQ(summary.status, kExitInputError);
  EXPECT_THAT(summary.err, HasSubstr("dati: output.summary = /dev/full: is not a regular file"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("s.h5")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("s.h5.partial")));
}

}  // namespace
}  // namespace dati::io
