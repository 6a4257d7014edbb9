// Studies (io/study/, docs/studies.md): the study file's grammar and refusals, the numbering of
// cases and their reproducible draws, the statistics, and `dati study plan / run / gather /
// status` end to end: every case validated before anything is written, a case's result equal to
// `dati run` with the same keys, resumable and idempotent runs, failed and interrupted cases, two
// runners on one directory.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/hdf5_file.hpp"
#include "io/study/draws.hpp"
#include "io/study/gather.hpp"
#include "io/study/study_directory.hpp"
#include "io/study/study_file.hpp"
#include "io/study/study_plan.hpp"
#include "io_testing.hpp"

namespace dati::io::study {
namespace {

namespace fs = std::filesystem;
using testing::BackgroundDati;
using testing::run_dati;
using testing::TempDir;
using testing::write_file;

StudyFile study_of(const std::string& text) {
  return read_study_file({"study.ini", text});
}

/// The ConfigError message of reading `text`, or "" when it is accepted.
std::string refusal_of(const std::string& text) {
  try {
    study_of(text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(StudyFile, RangesIncludeTheirStopAndListsKeepTheirText) {
  const StudyFile study = study_of(
      "[grid]\nvehicle.speed = 20:100:5\npad.stiffness = 0.1:0.3:0.1\nballast.mass = 100:20:-40\n"
      "[zip]\nsleeper.mass = 300, 320,  55.6\nformation.stiffness = 1e8; 2e8; 3e8\n");
  ASSERT_EQ(study.grid.size(), 3u);
  EXPECT_EQ(study.grid[0].values.size(), 17u);
  EXPECT_EQ(study.grid[0].values.front(), "20");
  EXPECT_EQ(study.grid[0].values.back(), "100");
  EXPECT_EQ(study.grid[1].values, (std::vector<std::string>{"0.1", "0.2", "0.3"}));
  EXPECT_EQ(study.grid[2].values, (std::vector<std::string>{"100", "60", "20"}));
  EXPECT_EQ(study.zip[0].values, (std::vector<std::string>{"300", "320", "55.6"}));
  EXPECT_EQ(study.zip[1].values, (std::vector<std::string>{"1e8", "2e8", "3e8"}));
  EXPECT_EQ(study.grid_points(), 17 * 3 * 3 * 3);
  EXPECT_EQ(study.cases(), study.grid_points());
  // ';' separates the values of a key that is itself a list.
  const StudyFile lists = study_of("[grid]\nsleeper.heights = 1, 2; 3, 4\n");
  EXPECT_EQ(lists.grid[0].values, (std::vector<std::string>{"1, 2", "3, 4"}));
}

TEST(StudyFile, RefusalsNameTheLineTheKeyTheValueAndWhatIsAllowed) {
  EXPECT_EQ(refusal_of("[grid]\nvehicle.sped = 1, 2\n"),
            "study.ini:2: grid.vehicle.sped = 1, 2: unknown key; did you mean vehicle.speed?");
  EXPECT_EQ(
      refusal_of("[grid]\nvehicle.speed = 20:100:-5\n"),
      "study.ini:2: grid.vehicle.speed = 20:100:-5: the step has the wrong sign; expected a step of the sign "
      "of stop - start");
  EXPECT_EQ(refusal_of("[grid]\nvehicle.speed = 0:1e9:1\n"),
            "study.ini:2: grid.vehicle.speed = 0:1e9:1: more than 100000 values; expected a larger step");
  EXPECT_EQ(refusal_of("[zip]\nvehicle.speed = 1, 2\npad.stiffness = 1, 2, 3\n"),
            "study.ini:3: zip.pad.stiffness = 1, 2, 3: 3 values; expected as many as zip.vehicle.speed (2, "
            "study.ini:2): [zip] lists vary together");
  EXPECT_EQ(
      refusal_of("[study]\nsamples = 4\n[random]\npad.stiffness = lognormal(-1, 0.2)\n"),
      "study.ini:4: random.pad.stiffness = lognormal(-1, 0.2): expected lognormal(mean > 0, cov >= 0): the "
      "mean and coefficient of variation of the value");
  EXPECT_EQ(
      refusal_of("[study]\nsamples = 4\n[random]\npad.stiffness = gauss(1, 2)\n"),
      "study.ini:4: random.pad.stiffness = gauss(1, 2): expected normal(mean, sd), lognormal(mean, cov), "
      "uniform(a, b) or seed");
  EXPECT_EQ(
      refusal_of("[random]\npad.stiffness = normal(1, 2)\n"),
      "study.ini: study.samples = 0: [random] (study.ini:2) draws per sample; expected study.samples >= 1");
  EXPECT_EQ(
      refusal_of("[grid]\noutput.file = a.h5, b.h5\n"),
      "study.ini:2: grid.output.file = a.h5, b.h5: the study names each case's outputs (DIR/cases/<case>/); "
      "expected any other input key");
  EXPECT_EQ(
      refusal_of("[study]\nsamples = 2\n[grid]\npad.stiffness = 1, 2\n[random]\npad.stiffness = seed\n"),
      "study.ini:6: random.pad.stiffness = seed: given twice (also at study.ini:4); expected each input key "
      "in "
      "one section");
  EXPECT_EQ(refusal_of("[slurm]\npartition = a b\n"),
            "study.ini:2: slurm.partition = a b: expected a word without blanks, quotes or shell characters");
  EXPECT_EQ(refusal_of("[study]\nsamples = -1\n"),
            "study.ini:2: study.samples = -1: out of range; expected an integer in [0, 1000000]");
  EXPECT_EQ(
      refusal_of("[study]\nbasis = x.ini\n"),
      "study.ini:2: study.basis = x.ini: unknown key; expected one of study.base, study.seed, study.samples, "
      "study.name, study.common_draws");
  EXPECT_EQ(refusal_of("[sweep]\nvehicle.speed = 1\n"),
            "study.ini:2: sweep.vehicle.speed = 1: unknown section; expected a key of [study], [set], "
            "[grid], [zip], "
            "[random] or [slurm]");
  EXPECT_EQ(refusal_of("[study]\nsamples = 1000\n[grid]\nvehicle.speed = 1:2000:1\n"),
            "study.ini: 2000 grid points x 1000 samples: more than 1000000 cases; expected fewer values or "
            "samples");
}

TEST(StudyCases, NumberedGridPointTimesSamplesWithTheZipFastest) {
  const StudyFile study = study_of(
      "[study]\nseed = 99\nsamples = 4\n[grid]\nvehicle.speed = 10, 20, 30\n[zip]\npad.stiffness = 1e8, 2e8\n"
      "pad.damping = 1e5, 2e5\n[random]\nirregularity.1.seed = seed\n");
  ASSERT_EQ(study.cases(), 3 * 2 * 4);
  const StudyCase c = study_case(study, 13);  // grid point 3 = speed 20, zip 1; sample 1
  EXPECT_EQ(c.grid_point, 3);
  EXPECT_EQ(c.sample, 1);
  ASSERT_EQ(c.overrides.size(), 4u);
  EXPECT_EQ(c.overrides[0].name, "vehicle.speed");
  EXPECT_EQ(c.overrides[0].value, "20");
  EXPECT_EQ(c.overrides[1].value, "2e8");
  EXPECT_EQ(c.overrides[2].value, "2e5");
  EXPECT_EQ(c.overrides[0].origin, "study.ini:5, case 13");
  // The seed and the draws come from the study seed and the case number alone.
  EXPECT_EQ(c.seed, mix(mix(99) ^ 13));
  EXPECT_EQ(c.overrides[3].value, std::to_string(mix(mix(c.seed ^ 0) ^ 0) >> 11));
  const StudyCase again = study_case(study, 13);
  EXPECT_EQ(again.overrides[3].value, c.overrides[3].value);
  std::set<std::string> seeds;
  for (std::int64_t n = 0; n < study.cases(); ++n) seeds.insert(study_case(study, n).overrides[3].value);
  EXPECT_EQ(seeds.size(), static_cast<std::size_t>(study.cases()));
}

TEST(StudyCases, CommonDrawsGiveEveryGridPointTheSameSamples) {
  const std::string text =
      "[study]\nseed = 3\nsamples = 5\n[grid]\nvehicle.speed = 30, 50\n[random]\npad.stiffness = "
      "lognormal(240e6, 0.2)\nirregularity.1.seed = seed\n";
  const StudyFile own = study_of(text);
  const StudyFile common = study_of(text + "[study]\ncommon_draws = true\n");
  for (std::int64_t s = 0; s < 5; ++s) {
    const StudyCase slow = study_case(common, s), fast = study_case(common, 5 + s);
    EXPECT_EQ(slow.overrides[0].value, "30");
    EXPECT_EQ(fast.overrides[0].value, "50");
    EXPECT_EQ(slow.seed, case_seed(3, s));
    EXPECT_EQ(slow.overrides[1].value, fast.overrides[1].value) << s;
    EXPECT_EQ(slow.overrides[2].value, fast.overrides[2].value) << s;
    // Without: every case draws its own.
    EXPECT_NE(study_case(own, s).overrides[1].value, study_case(own, 5 + s).overrides[1].value) << s;
  }
  EXPECT_EQ(refusal_of("[study]\ncommon_draws = yes\n"),
            "study.ini:2: study.common_draws = yes: expected true or false");
}

TEST(StudyDraws, DistributionsHaveTheirMomentsAndBounds) {
  const RandomAxis lognormal{"pad.stiffness", Distribution::Lognormal, 240e6, 0.2, "", ""};
  const RandomAxis normal{"pad.stiffness", Distribution::Normal, 5.0, 2.0, "", ""};
  const RandomAxis uniform{"pad.stiffness", Distribution::Uniform, 1.0, 3.0, "", ""};
  const RandomAxis seed{"irregularity.1.seed", Distribution::Seed, 0.0, 0.0, "", ""};
  constexpr int kDraws = 40000;
  auto moments = [](const RandomAxis& axis) {
    double sum = 0, squares = 0, low = INFINITY, high = -INFINITY;
    for (int n = 0; n < kDraws; ++n) {
      const double x = draw(axis, 0, case_seed(7, n));
      sum += x;
      squares += x * x;
      low = std::min(low, x);
      high = std::max(high, x);
    }
    const double mean = sum / kDraws;
    return std::array<double, 4>{mean, std::sqrt(squares / kDraws - mean * mean), low, high};
  };
  // Standard errors at 40 000 draws: mean 0.1 % (lognormal), sd about 0.5 %; tolerances ~4 sigma.
  const auto ln = moments(lognormal);
  EXPECT_NEAR(ln[0] / 240e6, 1.0, 0.004);
  EXPECT_NEAR(ln[1] / ln[0], 0.2, 0.006);
  EXPECT_GT(ln[2], 0.0);
  const auto nm = moments(normal);
  EXPECT_NEAR(nm[0], 5.0, 0.04);
  EXPECT_NEAR(nm[1], 2.0, 0.03);
  const auto un = moments(uniform);
  EXPECT_NEAR(un[0], 2.0, 0.02);
  EXPECT_GE(un[2], 1.0);
  EXPECT_LE(un[3], 3.0);
  const auto sd = moments(seed);
  EXPECT_GE(sd[2], 0.0);
  EXPECT_LT(sd[3], 0x1.0p53);
  EXPECT_EQ(sd[3], std::floor(sd[3]));
}

TEST(StudyStatistics, QuantilesInterpolateBetweenOrderStatistics) {
  // numpy.quantile([1, 2, 3, 4], q): 0.05 -> 1.15, 0.5 -> 2.5, 0.95 -> 3.85, 0.99 -> 3.97.
  const std::vector<double> sorted{1, 2, 3, 4};
  EXPECT_DOUBLE_EQ(quantile(sorted, 0.05), 1.15);
  EXPECT_DOUBLE_EQ(quantile(sorted, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile(sorted, 0.95), 3.85);
  EXPECT_DOUBLE_EQ(quantile(sorted, 0.99), 3.97);
  EXPECT_DOUBLE_EQ(quantile({7.0}, 0.95), 7.0);
  EXPECT_DOUBLE_EQ(quantile(sorted, 1.0), 4.0);
}

// ---- end to end, with the real dati ----

/// Short cases: 0.02 s of the default run (200 steps).
constexpr const char* kShort = "[set]\ntime.duration = 0.02\n";

std::string read_text(const fs::path& path) {
  return dati::test_support::read_file(path.string());
}

/// The number of attempts at a case (header lines of its log).
int attempts(const fs::path& case_dir) {
  const std::string log = read_text(case_dir / "log.txt");
  int count = 0;
  for (std::size_t at = log.find("== "); at != std::string::npos; at = log.find("\n== ", at + 1)) ++count;
  return count;
}

TEST(StudyCommand, AnInvalidCaseIsRefusedBeforeAnythingIsWritten) {
  TempDir dir;
  write_file(dir.file("s.ini"), std::string(kShort) + "[grid]\nvehicle.speed = 40, -5\n");
  const auto r = run_dati({"study", "plan", "s.ini", "-o", "out"}, dir);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("s.ini:4, case 1: vehicle.speed = -5:"), std::string::npos) << r.err;
  EXPECT_EQ(testing::line_count(r.err), 1u) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "out"));
  EXPECT_FALSE(fs::exists(dir.path() / "out.partial"));
  // A directory that holds anything is not planned into.
  fs::create_directory(dir.path() / "full");
  write_file(dir.file("full/x"), "x");
  write_file(dir.file("ok.ini"), std::string(kShort) + "[grid]\nvehicle.speed = 40\n");
  const auto full = run_dati({"study", "plan", "ok.ini", "-o", "full"}, dir);
  EXPECT_EQ(full.status, 2);
  EXPECT_NE(full.err.find("full: not empty"), std::string::npos) << full.err;
  // --dry-run predicts and writes nothing.
  const auto dry = run_dati({"study", "plan", "ok.ini", "--dry-run"}, dir);
  EXPECT_EQ(dry.status, 0) << dry.err;
  EXPECT_NE(dry.out.find("cases: 1 "), std::string::npos) << dry.out;
  EXPECT_NE(dry.out.find("predicted_cpu_s: "), std::string::npos) << dry.out;
  EXPECT_NE(dry.out.find("predicted_disk_bytes: "), std::string::npos) << dry.out;
  EXPECT_EQ(dry.out.find("MaxArraySize"), std::string::npos) << dry.out;
  // An array beyond Slurm's default MaxArraySize is pointed out, with the cases_per_task that fits.
  write_file(dir.file("many.ini"), std::string(kShort) +
                                       "[study]\nsamples = 1200\n[random]\npad.stiffness = "
                                       "uniform(239e6, 241e6)\n");
  const auto many = run_dati({"study", "plan", "many.ini", "--dry-run"}, dir);
  EXPECT_EQ(many.status, 0) << many.err;
  EXPECT_NE(
      many.out.find("note: slurm.sbatch is an array of 1200 tasks (ids 0-1199); Slurm's default "
                    "MaxArraySize = 1001 allows ids up to 1000: set [slurm] cases_per_task = 2 or more"),
      std::string::npos)
      << many.out;
}

TEST(StudyCommand, ARandomFieldsSeedIsAStudyKey) {
  TempDir dir;
  write_file(dir.file("base.ini"), "[field.1]\nkey = ballast.stiffness\ncov = 0.2\n");
  write_file(
      dir.file("s.ini"),
      "[study]\nbase = base.ini\nsamples = 2\n[set]\ntime.duration = 0.02\n[grid]\nfield.1.seed = 3, 4\n"
      "[random]\nfield.2.seed = seed\n");
  const StudyFile study = read_study_file({dir.file("s.ini"), testing::read_file(dir.file("s.ini"))});
  ASSERT_EQ(study.cases(), 4);
  const StudyCase c = study_case(study, 3);
  ASSERT_EQ(c.overrides.size(), 2u);
  EXPECT_EQ(c.overrides[0].name, "field.1.seed");
  EXPECT_EQ(c.overrides[0].value, "4");
  EXPECT_EQ(c.overrides[1].name, "field.2.seed");
  EXPECT_NE(c.overrides[1].value, study_case(study, 2).overrides[1].value);
  // Every case is validated as `dati run` validates it.
  const auto plan = run_dati({"study", "plan", "s.ini", "--dry-run"}, dir);
  EXPECT_EQ(plan.status, 0) << plan.err;
  EXPECT_NE(plan.out.find("cases: 4 "), std::string::npos) << plan.out;
  write_file(dir.file("bad.ini"), "[study]\nbase = base.ini\n[grid]\nfield.1.seed = 3, -4\n");
  const auto bad = run_dati({"study", "plan", "bad.ini", "--dry-run"}, dir);
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("bad.ini:4, case 1: field.1.seed = -4: out of range; expected an integer >= 0"),
            std::string::npos)
      << bad.err;
  EXPECT_EQ(testing::line_count(bad.err), 1u) << bad.err;
}

TEST(StudyCommand, ACaseEqualsDatiRunWithTheSameKeysAndRunsAreResumable) {
  TempDir dir;
  write_file(dir.file("s.ini"), std::string(kShort) + "[grid]\nvehicle.speed = 30, 50\n");
  ASSERT_EQ(run_dati({"study", "plan", "s.ini", "-o", "st"}, dir).status, 0);
  const fs::path st = dir.path() / "st";
  for (const char* name : {"manifest.json", "slurm.sbatch", "study.ini", "base.ini", "cases/000000/input.ini",
                           "cases/000001/input.ini"})
    EXPECT_TRUE(fs::exists(st / name)) << name;
  const auto run = run_dati({"study", "run", "st", "--jobs", "2"}, dir);
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.err.find("2 done, 0 failed, 0 running, of 2"), std::string::npos) << run.err;

  const auto direct = run_dati(
      {"run", "--time.duration=0.02", "--vehicle.speed=50", "--output.file=direct.h5", "--quiet"}, dir);
  ASSERT_EQ(direct.status, 0) << direct.err;
  const auto same = run_dati({"compare", "st/cases/000001/result.h5", "direct.h5"}, dir);
  EXPECT_EQ(same.status, 0) << same.out << same.err;
  EXPECT_NE(same.out.find("agree within rtol = 0, atol = 0"), std::string::npos) << same.out;

  // Idempotent: nothing runs again; a case whose result went missing runs again, alone.
  ASSERT_EQ(run_dati({"study", "run", "st"}, dir).status, 0);
  EXPECT_EQ(attempts(st / "cases/000000"), 1);
  EXPECT_EQ(attempts(st / "cases/000001"), 1);
  fs::remove(st / "cases/000001/summary.json");
  EXPECT_NE(run_dati({"study", "status", "st"}, dir).out.find("1 done, 0 running, 0 failed, 1 pending"),
            std::string::npos);
  ASSERT_EQ(run_dati({"study", "run", "st"}, dir).status, 0);
  EXPECT_EQ(attempts(st / "cases/000000"), 1);
  EXPECT_EQ(attempts(st / "cases/000001"), 2);
  ASSERT_EQ(attempts(st / "cases/000001"), 2);
  const auto one = run_dati({"study", "run", "st", "--case", "1"}, dir);
  EXPECT_EQ(one.status, 0);
  EXPECT_NE(one.err.find("case 1: skipped: done already"), std::string::npos) << one.err;
  const auto bad = run_dati({"study", "run", "st", "--case", "2"}, dir);
  EXPECT_EQ(bad.status, 2);
  EXPECT_EQ(bad.err, "dati: command line: --case 2: too large: at most 1; expected an integer in [0, 1]\n");
}

TEST(StudyCommand, AFailedCaseNeverStopsTheOthersAndRunsAgainWithRetryFailed) {
  TempDir dir;
  const std::string scratch = dir.file("scratch-made-later");
  write_file(
      dir.file("s.ini"),
      std::string(kShort) + "solver.memory_budget = 4K\n[grid]\nsolver.scratch_dir = , " + scratch + "\n");
  ASSERT_EQ(run_dati({"study", "plan", "s.ini", "-o", "st"}, dir).status, 0);
  const auto run = run_dati({"study", "run", "st", "-j", "2"}, dir);
  EXPECT_EQ(run.status, 5) << run.err;
  EXPECT_NE(run.err.find("1 of 2 cases failed"), std::string::npos) << run.err;
  const fs::path st = dir.path() / "st";
  EXPECT_TRUE(fs::exists(st / "cases/000000/summary.json"));
  const auto record = nlohmann::json::parse(read_text(st / "cases/000001/failed.json"));
  EXPECT_EQ(record.at("exit_status"), 4);
  EXPECT_NE(record.at("message").get<std::string>().find("scratch-made-later"), std::string::npos);
  const auto status = run_dati({"study", "status", "st"}, dir);
  EXPECT_NE(status.out.find("1 done, 0 running, 1 failed, 0 pending"), std::string::npos) << status.out;
  EXPECT_NE(status.out.find("failed: case 1: dati: I/O failure: solver.scratch_dir"), std::string::npos)
      << status.out;
  // Without --retry-failed a failed case stays failed; with it, it runs again.
  EXPECT_EQ(run_dati({"study", "run", "st"}, dir).status, 5);
  EXPECT_EQ(attempts(st / "cases/000001"), 1);
  fs::create_directory(scratch);
  EXPECT_EQ(run_dati({"study", "run", "st", "--retry-failed"}, dir).status, 0);
  EXPECT_FALSE(fs::exists(st / "cases/000001/failed.json"));
  EXPECT_EQ(attempts(st / "cases/000001"), 2);
}

TEST(StudyCommand, TwoRunnersOnOneDirectoryRunEachCaseOnce) {
  TempDir dir;
  // Whole default runs (about 0.2 s each), so that the two runners overlap.
  write_file(dir.file("s.ini"), "[grid]\nvehicle.speed = 20:60:5\n");
  ASSERT_EQ(run_dati({"study", "plan", "s.ini", "-o", "st"}, dir).status, 0);
  BackgroundDati first({"study", "run", "st", "-j", "1"}, dir, true);
  const auto second = run_dati({"study", "run", "st", "-j", "1"}, dir);
  EXPECT_EQ(second.status, 0) << second.err;
  EXPECT_EQ(first.wait(120), 0) << first.err();
  for (int n = 0; n < 9; ++n) EXPECT_EQ(attempts(dir.path() / "st" / case_directory(n)), 1) << n;
  EXPECT_NE(run_dati({"study", "status", "st"}, dir).out.find("9 done"), std::string::npos);
}

TEST(StudyCommand, AnInterruptedRunLeavesItsCasesPendingAndGoesOnLater) {
  TempDir dir;
  // Whole default runs (about 0.2 s each): the signal arrives while cases run.
  write_file(dir.file("s.ini"), "[grid]\nvehicle.speed = 30:70:5\n");
  ASSERT_EQ(run_dati({"study", "plan", "s.ini", "-o", "st"}, dir).status, 0);
  BackgroundDati runner({"study", "run", "st", "-j", "2"}, dir, true);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(runner.pid(), SIGTERM);
  EXPECT_EQ(runner.wait(60), 130) << runner.err();
  const auto status = run_dati({"study", "status", "st"}, dir);
  EXPECT_NE(status.out.find(" 0 running, 0 failed, "), std::string::npos) << status.out;
  EXPECT_EQ(status.out.find(" 9 done"), std::string::npos) << status.out;
  ASSERT_EQ(run_dati({"study", "run", "st"}, dir).status, 0);
  EXPECT_NE(run_dati({"study", "status", "st"}, dir).out.find("9 done, 0 running, 0 failed, 0 pending"),
            std::string::npos);
}

TEST(StudyCommand, GatherTabulatesEveryMaximumAndItsStatistics) {
  TempDir dir;
  write_file(dir.file("s.ini"),
             std::string(kShort) +
                 "[study]\nseed = 5\nsamples = 3\n[grid]\nvehicle.speed = 30, 50\n[random]\n"
                 "pad.stiffness = lognormal(240e6, 0.2)\n");
  ASSERT_EQ(run_dati({"study", "plan", "s.ini", "-o", "st"}, dir).status, 0);
  ASSERT_EQ(run_dati({"study", "run", "st"}, dir).status, 0);
  const auto gather = run_dati({"study", "gather", "st"}, dir);
  ASSERT_EQ(gather.status, 0) << gather.err;
  const fs::path st = dir.path() / "st";
  std::vector<double> forces;
  for (int n = 0; n < 6; ++n) {
    const auto summary = nlohmann::json::parse(read_text(st / case_directory(n) / "summary.json"));
    forces.push_back(summary.at("max").at("wheel_rail_force_N").at("max"));
  }
  h5::Handle file = h5::open_file((st / "study.h5").string());
  EXPECT_EQ(h5::string_attribute(file.get(), "format"), "dati-study");
  EXPECT_EQ(h5::read_vector(file.get(), "cases/max/wheel_rail_force_N.max"), forces);
  EXPECT_EQ(h5::read_int64s(file.get(), "cases/grid_point"), (std::vector<std::int64_t>{0, 0, 0, 1, 1, 1}));
  EXPECT_EQ(h5::read_vector(file.get(), "grid/parameters/vehicle.speed"), (std::vector<double>{30, 50}));
  const auto stiffness = h5::read_vector(file.get(), "cases/parameters/pad.stiffness");
  for (int n = 0; n < 6; ++n) {
    const std::string input = read_text(st / case_directory(n) / "input.ini");
    EXPECT_NE(input.find("stiffness = " + format_real(stiffness[static_cast<std::size_t>(n)])),
              std::string::npos);
  }
  const auto q50 = h5::read_vector(file.get(), "statistics/wheel_rail_force_N.max/q50");
  const auto mean = h5::read_vector(file.get(), "statistics/wheel_rail_force_N.max/mean");
  for (std::size_t g = 0; g < 2; ++g) {
    std::vector<double> three(forces.begin() + 3 * g, forces.begin() + 3 * g + 3);
    std::sort(three.begin(), three.end());
    EXPECT_EQ(q50[g], three[1]);
    EXPECT_NEAR(mean[g], (three[0] + three[1] + three[2]) / 3.0, 1e-9 * mean[g]);
  }
  EXPECT_EQ(h5::read_int64s(file.get(), "statistics/count"), (std::vector<std::int64_t>{3, 3}));
  const std::string csv = read_text(st / "study.csv");
  EXPECT_EQ(testing::line_count(csv), 7u);
  EXPECT_EQ(csv.rfind("case,grid_point,sample,status,vehicle.speed,pad.stiffness,", 0), 0u)
      << csv.substr(0, 200);
  // A summary damaged by hand is no result: the case is pending, the others are gathered.
  write_file((st / case_directory(5) / "summary.json").string(), "{\"status\": \"completed\", \"max\": ");
  const auto damaged = run_dati({"study", "gather", "st"}, dir);
  EXPECT_EQ(damaged.status, 0) << damaged.err;
  EXPECT_NE(damaged.out.find("5 of 6 cases completed (0 failed, 0 running, 1 pending)"), std::string::npos)
      << damaged.out;
  // Planning again gives the same cases, bit for bit.
  ASSERT_EQ(run_dati({"study", "plan", "s.ini", "-o", "again"}, dir).status, 0);
  for (int n = 0; n < 6; ++n)
    EXPECT_EQ(read_text(dir.path() / "again" / case_directory(n) / "input.ini"),
              read_text(st / case_directory(n) / "input.ini"));
}

TEST(StudyCommand, ABaseWithARelativeProfileRunsFromTheStudyDirectory) {
  // The base input names its measured profile relative to its own directory; the cases run from
  // the study directory's copy of the base (elsewhere), and must read the same profile.
  TempDir dir;
  fs::create_directories(dir.path() / "inputs/profiles");
  write_file(dir.file("inputs/profiles/dip.csv"), "x,r\n20,0\n20.3,1e-3\n20.6,0\n");
  write_file(dir.file("inputs/base.ini"),
             "[irregularity.1]\ntype = measured\nfile = profiles/dip.csv\n[time]\nduration = 0.05\n");
  write_file(dir.file("inputs/s.ini"), "[study]\nbase = base.ini\n[grid]\nvehicle.speed = 30, 40\n");
  ASSERT_EQ(run_dati({"study", "plan", "inputs/s.ini", "-o", "st"}, dir).status, 0);
  TempDir elsewhere;
  const auto run = run_dati({"study", "run", (dir.path() / "st").string()}, elsewhere);
  ASSERT_EQ(run.status, 0) << run.err;
  const auto direct =
      run_dati({"run", "inputs/base.ini", "--vehicle.speed=40", "--output.file=direct.h5", "--quiet"}, dir);
  ASSERT_EQ(direct.status, 0) << direct.err;
  const auto same = run_dati({"compare", "st/cases/000001/result.h5", "direct.h5"}, dir);
  EXPECT_EQ(same.status, 0) << same.out;
}

TEST(StudyCommand, CommandLineErrorsAreOneLine) {
  TempDir dir;
  EXPECT_EQ(
      run_dati({"study", "run", "nowhere"}, dir).err,
      "dati: command line: nowhere: not a directory; expected a study directory (dati study plan -o DIR)\n");
  fs::create_directory(dir.path() / "empty");
  EXPECT_EQ(run_dati({"study", "gather", "empty"}, dir).status, 2);
  EXPECT_EQ(
      run_dati({"study", "frobnicate"}, dir).err,
      "dati: command line: dati study frobnicate: unknown command; expected plan, run, gather, status or "
      "--help\n");
  EXPECT_EQ(run_dati({"study", "plan", "x.ini", "--jobs", "2"}, dir).err,
            "dati: command line: dati study plan: --jobs: not an option of plan\n");
  const auto help = run_dati({"study", "--help"}, dir);
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("[random]"), std::string::npos);
}

}  // namespace
}  // namespace dati::io::study
