// Input errors before work: values whose counts (DOFs, steps) overflow their integer types, and
// runs whose predicted memory, scratch or result file exceed the machine, are exit 2 with one line
// naming the key, before any allocation of their size or any file (io/run_limits.hpp,
// io/config/cross_checks.cpp).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include "io/cli.hpp"
#include "io/config.hpp"
#include "io/default_input.hpp"
#include "io/result_writer.hpp"
#include "io/run_limits.hpp"
#include "io_testing.hpp"
#include "model/track.hpp"
#include "model/train.hpp"
#include "model/vehicle.hpp"
#include "solver/linear_solver.hpp"
#include "solver/results.hpp"
#include "solver/track_matrix.hpp"

namespace dati::io {
namespace {

using testing::CommandResult;
using ::testing::HasSubstr;
using testing::run_dati;
using ::testing::StartsWith;
using testing::TempDir;

const InputSource kDefault{kDefaultInputName, std::string(kDefaultInputText)};

/// `dati run <arguments>` in a fresh directory: exit 2, one line on stderr holding every part, and
/// no file created (the output would go to the directory).
void expect_refused(const std::vector<std::string>& arguments, const std::vector<std::string>& parts) {
  TempDir dir;
  std::vector<std::string> full{"run"};
  full.insert(full.end(), arguments.begin(), arguments.end());
  const CommandResult result = run_dati(full, dir);
  EXPECT_EQ(result.status, kExitInputError) << result.err << result.out;
  EXPECT_THAT(result.err, StartsWith("dati: "));
  EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1) << result.err;
  for (const auto& part : parts) EXPECT_THAT(result.err, HasSubstr(part));
  EXPECT_TRUE(dir.entries().empty()) << "an input error must not create any file";
}

std::uint64_t physical_memory() {
  return static_cast<std::uint64_t>(sysconf(_SC_PHYS_PAGES)) *
         static_cast<std::uint64_t>(sysconf(_SC_PAGE_SIZE));
}

TEST(IoInputLimits, ADirectoryAsInputIsAnInputError) {
  TempDir input;
  expect_refused({input.path().string()}, {input.path().string() + ": a directory, not an input file"});
}

TEST(IoInputLimits, DofsBeyondTheFrontalSolversInt32AreRefusedWithTheLargestTrack) {
  for (const bool dry : {true, false}) {
    std::vector<std::string> arguments{"--track.sleepers=1000000000000"};
    if (dry) arguments.push_back("--dry-run");
    expect_refused(arguments,
                   {"command line: track.sleepers = 1000000000000: the track would have 5999999999998 DOFs",
                    "at most 2147483647 DOFs", "track.sleepers <= 357913941"});
  }
}

TEST(IoInputLimits, AnInCoreFactorLargerThanThePhysicalMemoryIsRefused) {
  if (physical_memory() > (std::uint64_t{64} << 30)) GTEST_SKIP() << "this machine holds the factor";
  for (const bool dry : {true, false}) {
    std::vector<std::string> arguments{"--track.sleepers=300000000"};
    if (dry) arguments.push_back("--dry-run");
    expect_refused(arguments, {"command line: track.sleepers = 300000000: the in-core factor would need",
                               "GiB; this machine has", "use solver.memory_budget"});
  }
}

TEST(IoInputLimits, AMemoryBudgetLargerThanThePhysicalMemoryIsRefused) {
  for (const bool dry : {true, false}) {
    std::vector<std::string> arguments{"--solver.memory_budget=99999999G"};
    if (dry) arguments.push_back("--dry-run");
    expect_refused(arguments,
                   {"command line: solver.memory_budget = 99999999G: more than the physical memory; this "
                    "machine has "});
  }
}

TEST(IoInputLimits, ZeroStepsAndTooManyStepsAreRefused) {
  expect_refused({"--time.step=0.1", "--time.duration=0.01"},
                 {"command line: time.duration = 0.01: shorter than one time.step = 0.1 s: 0 time steps"});
  expect_refused({"--vehicle.speed=0"}, {"command line: vehicle.speed = 0: the train stands still",
                                         "expected > 0 (m/s), or set time.duration"});
  expect_refused({"--vehicle.speed=0", "--dry-run"}, {"vehicle.speed = 0"});
  expect_refused({"--time.step=1e-300", "--dry-run"},
                 {"command line: time.step = 1e-300: time.duration / time.step", "too many; at most 2^53"});
  expect_refused(
      {"--vehicle.start_position=50"},
      {"command line: vehicle.start_position = 50: the last wheel starts at or past x = ", "0 time steps"});
  // A standing train with a duration of its own is a run.
  const model::Config standing = parse_config(
      kDefault, {{"vehicle.speed", "0", "command line"}, {"time.duration", "0.001", "command line"}});
  EXPECT_EQ(standing.vehicle.speed, 0.0);
}

TEST(IoInputLimits, ATrainLongerThanTheTrackIsRefusedBeforeItsWheelsAreListed) {
  expect_refused({"--vehicle.count=10000", "--dry-run"},
                 {"track.sleepers = 100: the train leaves the modelled track (vehicle.count = 10000 "
                  "vehicles are"});
}

TEST(IoInputLimits, HugeCountsOfOtherKeysAreRefusedBeforeTheyAreBuilt) {
  // Rail elements: the band solver has no int32 limit; the memory check refuses (the prediction's
  // short tracks keep at most 16 elements per bay). Only elements_per_bay was given: it is named.
  if (physical_memory() < (std::uint64_t{1} << 50)) {
    expect_refused({"--track.elements_per_bay=2147483647", "--solver.type=band", "--contact.patch_length=0",
                    "--dry-run"},
                   {"command line: track.elements_per_bay = 2147483647: the in-core factor would need ",
                    "use solver.type = frontal"});
  }
  expect_refused({"--track.elements_per_bay=2147483647", "--dry-run"},
                 {"command line: track.elements_per_bay = 2147483647: the track would have ",
                  "at most 2147483647 DOFs, track.elements_per_bay <= 10845875 with track.sleepers = 100"});
  // Both given: the number of sleepers is named.
  expect_refused({"--track.elements_per_bay=100000", "--track.sleepers=30000", "--dry-run"},
                 {"command line: track.sleepers = 30000: the track would have ",
                  "track.sleepers <= 10738 with track.elements_per_bay = 100000"});
  expect_refused({"--vehicle.count=10001"}, {"vehicle.count = 10001: too large: at most 10000"});
}

TEST(IoInputLimits, DryRunPrintsTheLimitsItCheckedAgainst) {
  TempDir dir;
  const CommandResult result = run_dati({"run", "--dry-run"}, dir);
  ASSERT_EQ(result.status, kExitSuccess) << result.err;
  EXPECT_THAT(result.out, HasSubstr("memory_needed_bytes: "));
  EXPECT_THAT(result.out,
              HasSubstr("memory_limit_bytes: " + std::to_string(physical_memory()) + " (physical memory)"));
  EXPECT_THAT(result.out, HasSubstr("output_free_bytes: "));
  const CommandResult ooc = run_dati({"run", "--dry-run", "--solver.memory_budget=1M"}, dir);
  ASSERT_EQ(ooc.status, kExitSuccess) << ooc.err;
  EXPECT_THAT(ooc.out, HasSubstr("scratch_free_bytes: "));
  EXPECT_TRUE(dir.entries().empty());
}

// --- The predictions, against the solver's own figures ---

/// The solver's predicted factor bytes for `config`, from analyze on the whole track.
double analyzed_factor_bytes(const model::Config& config) {
  const model::Track track(config);
  const solver::TrackMatrixStream stream(track, 1.0, 0.0, 0.0);
  const auto linear = solver::make_linear_solver(config.solver);
  linear->analyze(stream);
  return static_cast<double>(linear->statistics().predicted_factor_bytes);
}

model::Config with(const std::vector<Assignment>& keys) {
  return parse_config(kDefault, keys);
}

TEST(IoInputLimits, PredictedFactorMatchesTheSolversAnalyze) {
  // Up to kProbeSleepers the whole track is analyzed; beyond, two short tracks are extrapolated.
  for (const char* solver : {"frontal", "band", "cholmod"}) {
    for (const char* sleepers : {"100", "1000", "4001"}) {
      const model::Config config =
          with({{"track.sleepers", sleepers, "command line"}, {"solver.type", solver, "command line"}});
      const double predicted = predict_run(solver::RunPlan(config), 0).factor_bytes;
      const double analyzed = analyzed_factor_bytes(config);
      EXPECT_NEAR(predicted, analyzed, 0.01 * analyzed) << solver << " " << sleepers;
      if (config.track.sleepers <= kProbeSleepers) {
        EXPECT_EQ(predicted, analyzed) << solver;
      }
    }
  }
  // A beam sleeper and more rail elements per bay change the cross-section; defects do not.
  const model::Config beam = with({{"track.sleepers", "3001", "command line"},
                                   {"sleeper.model", "beam", "command line"},
                                   {"track.elements_per_bay", "4", "command line"},
                                   {"defect.1.type", "fastening", "command line"},
                                   {"defect.1.sleeper", "700", "command line"},
                                   {"defect.1.stiffness_factor", "0.5", "command line"}});
  EXPECT_NEAR(predict_run(solver::RunPlan(beam), 0).factor_bytes, analyzed_factor_bytes(beam),
              0.01 * analyzed_factor_bytes(beam));
  // More rail elements per bay than the probes have: extrapolated in DOFs.
  for (const char* sleepers : {"100", "2001"}) {
    const model::Config fine = with({{"track.sleepers", sleepers, "command line"},
                                     {"track.elements_per_bay", "40", "command line"},
                                     {"contact.patch_length", "0", "command line"},
                                     {"solver.type", "band", "command line"}});
    EXPECT_NEAR(predict_run(solver::RunPlan(fine), 0).factor_bytes, analyzed_factor_bytes(fine),
                0.02 * analyzed_factor_bytes(fine))
        << sleepers;
  }
}

TEST(IoInputLimits, PredictedCountsAndResultBytesAreTheRunsOwn) {
  const model::Config config = with(
      {{"output.snapshot_interval", "100", "command line"}, {"output.record_interval", "7", "command line"}});
  const std::uint64_t text_bytes = 12345;
  const RunPrediction p = predict_run(solver::RunPlan(config), text_bytes);
  const model::Track track(config);
  EXPECT_EQ(p.dofs, static_cast<double>(track.dofs().size()));
  EXPECT_EQ(p.rail_nodes, static_cast<double>(track.dofs().rail_nodes()));
  EXPECT_EQ(p.steps, 6063.0);  // the paper's case, as the maxima table reports it
  EXPECT_FALSE(p.out_of_core);
  EXPECT_EQ(p.scratch_bytes, 0.0);

  const model::TrainModel train = model::make_train(config.vehicle);
  solver::RunLayout layout;
  layout.analysis = config.analysis.type;
  layout.dofs = track.dofs().size();
  layout.rail_node_x.assign(static_cast<std::size_t>(track.dofs().rail_nodes()), 0.0);
  layout.sleeper_x.assign(static_cast<std::size_t>(track.dofs().sleepers()), 0.0);
  layout.wheels = static_cast<int>(train.wheels.size());
  layout.vehicle_dofs = train.dofs();
  layout.steps = 6063;
  EXPECT_EQ(p.output_bytes,
            static_cast<double>(estimate_result_bytes(layout, 6063 / 100 + 1, text_bytes, 7)));

  const model::Config out_of_core = with({{"solver.memory_budget", "1M", "command line"}});
  const RunPrediction q = predict_run(solver::RunPlan(out_of_core), 0);
  EXPECT_TRUE(q.out_of_core);
  EXPECT_GE(q.scratch_bytes, q.factor_bytes);
  EXPECT_EQ(q.memory_bytes, 1048576.0 + q.state_bytes);
}

// --- The check, against injected limits ---

MachineLimits ample() {
  MachineLimits limits;
  limits.memory_bytes = std::uint64_t{1} << 40;
  limits.scratch_directory = "/scratch";
  limits.scratch_free_bytes = std::uint64_t{1} << 40;
  limits.output_directory = "results";
  limits.output_free_bytes = std::uint64_t{1} << 40;
  return limits;
}

/// The message of check_run_limits for `config` read from `ini` and `command_line`, "" if accepted.
std::string refusal(const std::string& ini, const std::vector<Assignment>& command_line,
                    const MachineLimits& limits) {
  const InputSource source{"case.ini", ini};
  const model::Config config = parse_config(source, command_line);
  try {
    check_run_limits(config, predict_run(solver::RunPlan(config), ini.size()), limits,
                     KeySources(source, command_line));
  } catch (const ConfigError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    return message;
  }
  return "";
}

TEST(IoInputLimits, CheckNamesTheKeyTheValueAndTheLimit) {
  EXPECT_EQ(refusal("", {}, ample()), "");

  MachineLimits small = ample();
  small.memory_bytes = 40 * 1024;  // the default case needs ~80 KiB
  EXPECT_THAT(refusal("[track]\nsleepers = 100\n", {}, small),
              StartsWith("case.ini:2: track.sleepers = 100: the in-core factor would need "));
  EXPECT_THAT(
      refusal("[track]\nsleepers = 100\n", {}, small),
      HasSubstr("; this machine has 40.0 KiB (use solver.memory_budget to keep the factor out of core)"));
  // A key nobody set is named with the input's name and its default.
  EXPECT_THAT(refusal("", {}, small), StartsWith("case.ini: track.sleepers = 100: "));
  EXPECT_THAT(refusal("", {{"solver.type", "band", "command line"}}, small),
              HasSubstr("(use solver.type = frontal with solver.memory_budget"));

  EXPECT_THAT(
      refusal("[solver]\nmemory_budget = 64K\n", {}, small),
      StartsWith("case.ini:2: solver.memory_budget = 64K: more than the physical memory; this machine "
                 "has 40.0 KiB"));
  small.memory_bytes = 100 * 1024 * 1024;
  EXPECT_EQ(refusal("[solver]\nmemory_budget = 64K\n", {}, small), "");

  MachineLimits no_scratch = ample();
  no_scratch.scratch_free_bytes = 1024;
  EXPECT_THAT(
      refusal("", {{"solver.memory_budget", "1M", "command line"}}, no_scratch),
      StartsWith("case.ini: track.sleepers = 100: the out-of-core factor would need 1.00 MiB of scratch "
                 "in /scratch; it has 1.00 KiB free"));
  EXPECT_EQ(refusal("", {}, no_scratch), "") << "in core, no scratch file";

  MachineLimits no_disk = ample();
  no_disk.output_free_bytes = 100 * 1024;
  EXPECT_THAT(refusal("[output]\nfile = results/x.h5\n", {}, no_disk),
              StartsWith("case.ini:2: output.file = results/x.h5: the result file would need up to "));
  EXPECT_THAT(refusal("[output]\nfile = results/x.h5\n", {}, no_disk),
              HasSubstr("(6063 steps, output.record_interval = 1, output.snapshot_interval = 0); results has "
                        "100 KiB free"));
  // The command line wins over the file, in the message as in the run.
  EXPECT_THAT(refusal("[track]\nsleepers = 100\n", {{"track.sleepers", "+120", "command line"}},
                      MachineLimits{1024, "/s", 0, "", 0}),
              StartsWith("command line: track.sleepers = +120: "));
}

TEST(IoInputLimits, FormatBytes) {
  EXPECT_EQ(format_bytes(512), "512 B");
  EXPECT_EQ(format_bytes(1536), "1.50 KiB");
  EXPECT_EQ(format_bytes(23.4 * 1073741824.0), "23.4 GiB");
  EXPECT_EQ(format_bytes(1.2e12), "1.09 TiB");
  EXPECT_EQ(format_bytes(5e20), "434 EiB");
}

}  // namespace
}  // namespace dati::io
