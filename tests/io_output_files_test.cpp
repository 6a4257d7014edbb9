// Atomic outputs (io/output_files.hpp): an output that is an input or that two outputs share is an
// input error; a second run on the same outputs is refused before it truncates anything; a failed
// run keeps its files as `<name>.failed` and leaves the earlier results whole; a killed run leaves
// `<name>.partial`; SIGHUP is handled as SIGTERM; one moving force works in every output.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/cli.hpp"
#include "io/errors.hpp"
#include "io/hdf5_file.hpp"
#include "io/output_files.hpp"
#include "io_testing.hpp"

namespace dati::io {
namespace {

using testing::BackgroundDati;
using testing::CommandResult;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing::line_count;
using testing::run_dati;
using testing::TempDir;

/// A short dynamic run (a few hundred steps) writing `name`.h5 and `name`.json in the directory.
std::vector<std::string> short_run(const std::string& name, std::vector<std::string> extra = {}) {
  std::vector<std::string> arguments{"run",
                                     "--quiet",
                                     "--track.sleepers=60",
                                     "--time.duration=0.02",
                                     "--output.file=" + name + ".h5",
                                     "--output.summary=" + name + ".json"};
  arguments.insert(arguments.end(), extra.begin(), extra.end());
  return arguments;
}

std::string status_of(const std::string& path) {
  h5::Handle file = h5::open_file(path);
  return h5::string_attribute(h5::open_group(file.get(), "/run").get(), "status");
}

/// The directory's entries without the background process's output files.
std::vector<std::string> results_in(const TempDir& dir) {
  std::vector<std::string> names;
  for (const auto& name : dir.entries())
    if (name.rfind(".bg-", 0) != 0) names.push_back(name);
  return names;
}

TEST(IoOutputFiles, AnOutputThatIsTheInputIsAnInputErrorAndTheInputStaysAsItWas) {
  TempDir dir;
  const std::string ini = "[track]\nsleepers = 60\n[time]\nduration = 0.02\n";
  testing::write_file(dir.file("in.ini"), ini);
  for (const std::string key : {"--output.file=", "--output.summary="}) {
    const CommandResult result = run_dati({"run", "in.ini", key + "in.ini"}, dir);
    EXPECT_EQ(result.status, kExitInputError) << key << result.err;
    EXPECT_THAT(result.err, HasSubstr("in.ini: is the input file of this run"));
    EXPECT_EQ(line_count(result.err), 1u) << result.err;
    EXPECT_EQ(testing::read_file(dir.file("in.ini")), ini);
  }
  // Also through another spelling of the same file, and for a measured profile the run reads.
  const CommandResult dotted = run_dati({"run", "in.ini", "--output.file=./sub/../in.ini"}, dir);
  EXPECT_EQ(dotted.status, kExitIoFailure) << dotted.err;  // ./sub does not exist: nothing written
  std::filesystem::create_directory(dir.path() / "sub");
  const CommandResult through = run_dati({"run", "in.ini", "--output.file=sub/../in.ini"}, dir);
  EXPECT_EQ(through.status, kExitInputError) << through.err;
  testing::write_file(dir.file("profile.csv"), "0,0\n5,0.0001\n10,0\n");
  const CommandResult profile =
      run_dati({"run", "in.ini", "--irregularity.1.type=measured", "--irregularity.1.file=profile.csv",
                "--output.summary=profile.csv"},
               dir);
  EXPECT_EQ(profile.status, kExitInputError) << profile.err;
  EXPECT_THAT(profile.err, HasSubstr("irregularity.1.file of this run"));
  EXPECT_EQ(testing::read_file(dir.file("profile.csv")), "0,0\n5,0.0001\n10,0\n");
  EXPECT_THAT(dir.entries(), ElementsAre("in.ini", "profile.csv", "sub"));
}

TEST(IoOutputFiles, TwoOutputsOnOnePathAreAnInputError) {
  TempDir dir;
  const CommandResult same = run_dati({"run", "--output.file=r.h5", "--output.summary=r.h5"}, dir);
  EXPECT_EQ(same.status, kExitInputError) << same.err;
  EXPECT_THAT(same.err, HasSubstr("output.summary = r.h5: "));
  const CommandResult xdmf = run_dati({"run", "--output.file=r.h5", "--output.summary=r.xmf"}, dir);
  EXPECT_EQ(xdmf.status, kExitInputError) << xdmf.err;
  EXPECT_THAT(xdmf.err, HasSubstr("is also output.file (its XDMF file)"));
  std::filesystem::create_directory(dir.path() / "out.h5");
  const CommandResult directory = run_dati({"run", "--output.file=out.h5"}, dir);
  EXPECT_EQ(directory.status, kExitInputError) << directory.err;
  EXPECT_THAT(directory.err, HasSubstr("output.file = out.h5: is a directory"));
  EXPECT_THAT(dir.entries(), ElementsAre("out.h5"));
}

TEST(IoOutputFiles, ACompletedRunPublishesWholeFilesUnderTheFinalNamesOnly) {
  TempDir dir;
  const CommandResult run = run_dati(short_run("a", {"--output.snapshot_interval=50"}), dir);
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_THAT(dir.entries(), ElementsAre("a.h5", "a.json", "a.xmf"));  // no .partial, no lock file
  EXPECT_EQ(status_of(dir.file("a.h5")), "completed");
  // The XDMF file names the published HDF5 file, not the temporary one.
  const std::string xml = testing::read_file(dir.file("a.xmf"));
  EXPECT_THAT(xml, HasSubstr("a.h5:/snapshots"));
  EXPECT_THAT(xml, ::testing::Not(HasSubstr(".partial")));
  const auto summary = nlohmann::json::parse(testing::read_file(dir.file("a.json")));
  EXPECT_EQ(summary["status"], "completed");
  EXPECT_EQ(summary["output_file"], "a.h5");
  // A rerun without snapshots removes the XDMF file that described the earlier one.
  ASSERT_EQ(run_dati(short_run("a"), dir).status, 0);
  EXPECT_THAT(dir.entries(), ElementsAre("a.h5", "a.json"));
}

TEST(IoOutputFiles, AFailedRunKeepsItsFilesAsFailedAndLeavesTheEarlierResultsWhole) {
  TempDir dir;
  ASSERT_EQ(run_dati(short_run("a"), dir).status, 0);
  const std::string good_h5 = testing::read_file(dir.file("a.h5"));
  const std::string good_json = testing::read_file(dir.file("a.json"));

  // The same run on the same paths, failing at step 10 (as a late scratch error or an internal
  // error would): in process, so that the failure can be injected.
  CliEnvironment environment;
  environment.on_progress = [](std::int64_t step, std::int64_t) {
    if (step == 10) throw std::runtime_error("injected failure at step 10");
  };
  std::vector<std::string> arguments = short_run("a");
  for (auto& argument : arguments) {
    if (argument.rfind("--output.", 0) == 0) {
      const std::size_t equals = argument.find('=');
      argument = argument.substr(0, equals + 1) + dir.file(argument.substr(equals + 1));
    }
  }
  std::ostringstream out, err;
  int status = 0;
  try {
    status = run_cli(arguments, out, err, environment);
  } catch (...) {
    status = report_failure(std::current_exception(), err);
  }
  EXPECT_EQ(status, kExitInternalError);
  EXPECT_THAT(err.str(), HasSubstr("this run's files are kept as " + dir.file("a.h5.failed")));
  EXPECT_THAT(err.str(), HasSubstr("injected failure at step 10"));
  // The earlier results, byte for byte; this run's beside them, saying what happened.
  EXPECT_THAT(dir.entries(), ElementsAre("a.h5", "a.h5.failed", "a.json", "a.json.failed"));
  EXPECT_EQ(testing::read_file(dir.file("a.h5")), good_h5);
  EXPECT_EQ(testing::read_file(dir.file("a.json")), good_json);
  EXPECT_EQ(status_of(dir.file("a.h5.failed")), "failed");
  const auto failed = nlohmann::json::parse(testing::read_file(dir.file("a.json.failed")));
  EXPECT_EQ(failed["status"], "failed");
  EXPECT_EQ(failed["output_file"], dir.file("a.h5.failed"));
  EXPECT_THAT(failed["error"].get<std::string>(), HasSubstr("injected failure"));
  // dati info reads the failed file.
  const CommandResult info = run_dati({"info", "a.h5.failed"}, dir);
  EXPECT_EQ(info.status, 0) << info.err;
  EXPECT_THAT(info.out, HasSubstr("failed"));

  // A later completed run replaces the results and removes the stale .failed files.
  ASSERT_EQ(run_dati(short_run("a"), dir).status, 0);
  EXPECT_THAT(dir.entries(), ElementsAre("a.h5", "a.json"));
}

/// A run that goes on until stopped: the train stands still for 1000 s of 0.1 ms steps.
std::vector<std::string> endless_run(const std::string& name) {
  return {"run", "--vehicle.speed=0", "--time.duration=1000", "--output.file=" + name + ".h5",
          "--output.summary=" + name + ".json"};
}

/// Waits (at most 20 s) until `path` exists.
bool wait_for(const std::string& path) {
  for (int i = 0; i < 4000; ++i) {
    if (std::filesystem::exists(path)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

TEST(IoOutputFiles, ASecondRunOnTheSameOutputsIsRefusedBeforeItTouchesAnything) {
  TempDir dir;
  ASSERT_EQ(run_dati(short_run("a"), dir).status, 0);
  const std::string good_h5 = testing::read_file(dir.file("a.h5"));
  BackgroundDati first(endless_run("a"), dir, true);
  ASSERT_GT(first.pid(), 0);
  ASSERT_TRUE(wait_for(dir.file("a.h5.partial"))) << first.err();
  // Same result file; then only the summary shared.
  std::vector<std::string> summary_only = short_run("b");
  summary_only.back() = "--output.summary=a.json";
  for (const auto& arguments : {short_run("a"), summary_only}) {
    const CommandResult second = run_dati(arguments, dir);
    EXPECT_EQ(second.status, kExitIoFailure) << second.err;
    EXPECT_THAT(second.err,
                HasSubstr("another dati run (pid " + std::to_string(first.pid()) + ") is writing it"));
    EXPECT_EQ(line_count(second.err), 1u) << second.err;
  }
  EXPECT_EQ(testing::read_file(dir.file("a.h5")), good_h5);  // untouched while the first runs
  // The first run, stopped, publishes its (interrupted) results whole under the final names.
  kill(first.pid(), SIGTERM);
  ASSERT_EQ(first.wait(30.0), kExitInterrupted) << first.err();
  EXPECT_EQ(status_of(dir.file("a.h5")), "interrupted");
  EXPECT_EQ(nlohmann::json::parse(testing::read_file(dir.file("a.json")))["status"], "interrupted");
  EXPECT_THAT(results_in(dir), ElementsAre("a.h5", "a.json"));
}

TEST(IoOutputFiles, SighupIsHandledAsSigterm) {
  TempDir dir;
  BackgroundDati run(endless_run("h"), dir, true);
  ASSERT_TRUE(wait_for(dir.file("h.h5.partial"))) << run.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(run.pid(), SIGHUP);
  ASSERT_EQ(run.wait(30.0), kExitInterrupted) << run.err();
  EXPECT_THAT(run.err(), HasSubstr("SIGHUP"));
  EXPECT_EQ(status_of(dir.file("h.h5")), "interrupted");
  EXPECT_EQ(nlohmann::json::parse(testing::read_file(dir.file("h.json")))["status"], "interrupted");
  EXPECT_THAT(results_in(dir), ElementsAre("h.h5", "h.json"));
}

TEST(IoOutputFiles, AKilledRunLeavesItsPartialFileAndTheEarlierResultsWhole) {
  TempDir dir;
  ASSERT_EQ(run_dati(short_run("a"), dir).status, 0);
  const std::string good_h5 = testing::read_file(dir.file("a.h5"));
  const std::string good_json = testing::read_file(dir.file("a.json"));
  {
    BackgroundDati run(endless_run("a"), dir, true);
    ASSERT_TRUE(wait_for(dir.file("a.h5.partial"))) << run.err();
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    kill(run.pid(), SIGKILL);
    EXPECT_EQ(run.wait(20.0), -1);
  }
  EXPECT_EQ(testing::read_file(dir.file("a.h5")), good_h5);
  EXPECT_EQ(testing::read_file(dir.file("a.json")), good_json);
  EXPECT_TRUE(std::filesystem::exists(dir.file("a.h5.partial")));
  // dati info reports the partial file: readable with status running, or detectably incomplete.
  const CommandResult info = run_dati({"info", "a.h5.partial"}, dir);
  if (info.status == 0) {
    EXPECT_THAT(info.out, HasSubstr("running"));
  } else {
    EXPECT_EQ(info.status, kExitIoFailure) << info.err;
    EXPECT_THAT(info.err, HasSubstr("a.h5.partial"));
  }
  // The next run on the same outputs replaces the stale partial file, and says so.
  const CommandResult next = run_dati(short_run("a"), dir);
  ASSERT_EQ(next.status, 0) << next.err;
  EXPECT_THAT(next.err, HasSubstr("replaced a.h5.partial"));
  EXPECT_THAT(dir.entries(), ElementsAre("a.h5", "a.json"));
}

TEST(IoOutputFiles, OneMovingForceWorksInEveryOutput) {
  TempDir dir;
  const CommandResult run =
      run_dati(short_run("m", {"--vehicle.model=moving-force", "--vehicle.wheel_loads=1e5",
                               "--vehicle.wheel_offsets=0", "--output.snapshot_interval=50"}),
               dir);
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_THAT(dir.entries(), ElementsAre("m.h5", "m.json", "m.xmf"));
  h5::Handle file = h5::open_file(dir.file("m.h5"));
  std::vector<hsize_t> shape;
  const std::vector<double> force = h5::read_doubles(file.get(), "/observables/contact_force/value", &shape);
  ASSERT_EQ(shape.size(), 2u);  // rows x wheels, with the wheel scale on the second dimension
  EXPECT_EQ(shape[1], 1u);
  EXPECT_EQ(h5::read_int64s(file.get(), "/train/wheel"), std::vector<std::int64_t>{0});
  ASSERT_FALSE(force.empty());
  EXPECT_NEAR(force.back(), 1e5, 1e-6 * 1e5);
  const auto summary = nlohmann::json::parse(testing::read_file(dir.file("m.json")));
  EXPECT_EQ(summary["status"], "completed");
  EXPECT_NEAR(summary["max"]["wheel_rail_force_N"]["max"].get<double>(), 1e5, 1.0);
  for (const char* command : {"report", "info"}) {
    const CommandResult reader = run_dati({command, "m.h5"}, dir);
    EXPECT_EQ(reader.status, 0) << command << ": " << reader.err;
  }
  const CommandResult compare = run_dati({"compare", "m.h5", "m.h5"}, dir);
  EXPECT_EQ(compare.status, 0) << compare.err;
}

TEST(IoOutputFiles, AnUnwritableSummaryLocationIsRefusedBeforeTheRun) {
  TempDir dir;
  // /proc takes no new files, whoever runs the test (root included).
  std::vector<std::string> arguments = short_run("a");
  arguments.back() = "--output.summary=/proc/dati-summary.json";
  const CommandResult result = run_dati(arguments, dir);
  EXPECT_EQ(result.status, kExitIoFailure) << result.err;
  EXPECT_THAT(result.err,
              HasSubstr("output.summary = /proc/dati-summary.json: cannot create files in /proc"));
  EXPECT_EQ(line_count(result.err), 1u) << result.err;
  EXPECT_THAT(dir.entries(), ElementsAre());  // refused before the result file was created
}

TEST(IoOutputFiles, CheckOutputPathsNamesTheKeyAndTheClash) {
  TempDir dir;
  const std::string input = dir.file("in.ini");
  testing::write_file(input, "");
  EXPECT_THROW(check_output_paths({input, "", dir.file("in.xmf")}, {{input, "the input file"}}), ConfigError);
  EXPECT_THROW(check_output_paths({dir.file("r.h5"), dir.file("r.h5"), dir.file("r.xmf")}, {}), ConfigError);
  EXPECT_THROW(check_output_paths({dir.file("no/r.h5"), "", dir.file("no/r.xmf")}, {}), IoError);
  EXPECT_NO_THROW(check_output_paths({dir.file("r.h5"), dir.file("r.json"), dir.file("r.xmf")},
                                     {{input, "the input file"}}));
  EXPECT_THAT(dir.entries(), ElementsAre("in.ini"));  // checking creates nothing
}

}  // namespace
}  // namespace dati::io
