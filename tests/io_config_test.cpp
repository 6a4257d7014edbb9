// The input: INI + command line -> model::Config (io/config.hpp). Every error path names the key,
// the value, what is allowed and where (file:line or "command line"), on one line.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "io/config.hpp"
#include "io/default_input.hpp"
#include "io_testing.hpp"

namespace dati::io {
namespace {

using testing::expect_same_config;
using ::testing::HasSubstr;
using ::testing::Not;

model::Config parse(const std::string& ini, const std::vector<Assignment>& command_line = {}) {
  return parse_config({"case.ini", ini}, command_line);
}

Assignment argument(const std::string& name, const std::string& value) {
  return {name, value, "command line"};
}

/// The ConfigError message of an input that must be refused.
std::string error_of(const std::string& ini, const std::vector<Assignment>& command_line = {}) {
  try {
    parse(ini, command_line);
  } catch (const ConfigError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << "not one line: " << message;
    return message;
  }
  ADD_FAILURE() << "accepted:\n" << ini;
  return "";
}

TEST(IoConfig, EmptyInputGivesTheDefaultsOfParameters) {
  expect_same_config(parse(""), model::Config{});
  expect_same_config(parse("# only a comment\n\n[track]\n"), model::Config{});
}

TEST(IoConfig, EmbeddedDefaultIsTheExampleFileAndThePapersCase) {
  const std::string example = testing::read_file(DATI_SOURCE_DIR "/examples/paper-ice2.ini");
  ASSERT_FALSE(example.empty());
  EXPECT_EQ(std::string(kDefaultInputText), example);  // byte for byte: embedded at build time
  const model::Config embedded = parse_config({kDefaultInputName, std::string(kDefaultInputText)});
  expect_same_config(embedded, parse_config({"examples/paper-ice2.ini", example}));
  // The paper's case is also what model/parameters.hpp defaults to (shared/INPUT.md).
  expect_same_config(embedded, model::Config{});
}

TEST(IoConfig, ValuesOfEveryKind) {
  const model::Config c = parse(
      "[analysis]\ntype = static\nstart = rest\n"
      "[track]\nsleepers = 120\nsleeper_spacing = 0.6\nelements_per_bay = 4\nends = clamped\n"
      "[rail]\nbeam = euler-bernoulli\nyoungs_modulus = +2.1e11\n"
      "[vehicle]\nmodel = moving-force\nwheel_loads = 1e5, 2.5e4\nwheel_offsets = 0,2.5\nstart_position = "
      "30\n"
      "[solver]\ntype = band\nmemory_budget = 64M\nscratch_dir = /var/tmp/dati scratch\n"
      "[output]\nfile = out.h5\nsummary = s.json\n");
  EXPECT_EQ(c.analysis.type, model::AnalysisType::Static);
  EXPECT_EQ(c.analysis.start, model::StartState::Rest);
  EXPECT_EQ(c.track.sleepers, 120);
  EXPECT_EQ(c.track.sleeper_spacing, 0.6);
  EXPECT_EQ(c.track.elements_per_bay, 4);
  EXPECT_EQ(c.track.ends, model::TrackEnds::Clamped);
  EXPECT_EQ(c.rail.beam, model::BeamTheory::EulerBernoulli);
  EXPECT_EQ(c.rail.youngs_modulus, 2.1e11);
  EXPECT_EQ(c.vehicle.model, model::VehicleModel::MovingForce);
  EXPECT_EQ(c.vehicle.wheel_loads, (std::vector<double>{1e5, 2.5e4}));
  EXPECT_EQ(c.vehicle.wheel_offsets, (std::vector<double>{0.0, 2.5}));
  ASSERT_TRUE(c.vehicle.start_position.has_value());
  EXPECT_EQ(*c.vehicle.start_position, 30.0);
  EXPECT_EQ(c.solver.type, model::SolverType::Band);
  EXPECT_EQ(c.solver.memory_budget, std::uint64_t{64} << 20);
  EXPECT_EQ(c.solver.scratch_dir, "/var/tmp/dati scratch");
  EXPECT_EQ(c.output.file, "out.h5");
  EXPECT_EQ(c.output.summary, "s.json");
  EXPECT_FALSE(parse("[vehicle]\nstart_position = auto\n").vehicle.start_position.has_value());
}

TEST(IoConfig, MemoryBudgetSuffixesArePowersOf1024) {
  EXPECT_EQ(parse("[solver]\nmemory_budget = 0\n").solver.memory_budget, 0u);
  EXPECT_EQ(parse("[solver]\nmemory_budget = 4096\n").solver.memory_budget, 4096u);
  EXPECT_EQ(parse("[solver]\nmemory_budget = 512k\n").solver.memory_budget, 512u * 1024u);
  EXPECT_EQ(parse("[solver]\nmemory_budget = 3G\n").solver.memory_budget, std::uint64_t{3} << 30);
}

TEST(IoConfig, InlineCommentsBlanksAndCrlfLineEnds) {
  const model::Config c =
      parse("[track]\r\n  sleepers=120   # a comment\r\n# sleepers = 7\r\nends = free#no blank\r\n");
  EXPECT_EQ(c.track.sleepers, 120);
  EXPECT_EQ(c.track.ends, model::TrackEnds::Free);
}

TEST(IoConfig, CommandLineOverridesTheFile) {
  const std::string ini = "[track]\nsleepers = 120\nsleeper_spacing = 0.6\n";
  const model::Config c =
      parse(ini, {argument("track.sleepers", "150"), argument("analysis.type", "static")});
  EXPECT_EQ(c.track.sleepers, 150);         // the command line wins
  EXPECT_EQ(c.track.sleeper_spacing, 0.6);  // the file's other keys stay
  EXPECT_EQ(c.analysis.type, model::AnalysisType::Static);
}

TEST(IoConfig, IrregularitySectionsInOrderOfTheirNumber) {
  const model::Config c = parse(
      "[irregularity.12]\ntype = cosine-dip\nstart = 10\nlength = 1.2\ndepth = 5e-4\n"
      "[irregularity.2]\ndepth = 1e-3\n",
      {argument("irregularity.7.start", "20")});
  ASSERT_EQ(c.irregularities.size(), 3u);
  EXPECT_EQ(c.irregularities[0].name, "irregularity.2");
  EXPECT_EQ(c.irregularities[0].type, model::IrregularityParams{}.type);  // unset keys keep the defaults
  EXPECT_EQ(c.irregularities[0].depth, 1e-3);
  EXPECT_EQ(c.irregularities[1].name, "irregularity.7");
  EXPECT_EQ(c.irregularities[1].start, 20.0);
  EXPECT_EQ(c.irregularities[2].name, "irregularity.12");
  EXPECT_EQ(c.irregularities[2].type, "cosine-dip");
  EXPECT_EQ(c.irregularities[2].start, 10.0);
  EXPECT_EQ(c.irregularities[2].length, 1.2);
  EXPECT_EQ(c.irregularities[2].depth, 5e-4);
  EXPECT_TRUE(parse("").irregularities.empty());
}

TEST(IoConfig, DefectSectionsAndTheFlexibleSleeper) {
  const model::Config c = parse(
      "[sleeper]\nmodel = beam\nelements = 6\nheights = 0.2, 0.21, 0.214, 0.2, 0.18, 0.175\n"
      "foundation_stiffness = 8e7\n"
      "[defect.2]\ntype = rail-joint\nx = 10\nbending_factor = 0.5\n"
      "[defect.1]\ntype = fastening\nsleeper = 40\nstiffness_factor = 0\ndamping_factor = 0\n");
  EXPECT_EQ(c.sleeper.model, model::SleeperModel::Beam);
  EXPECT_EQ(c.sleeper.elements, 6);
  EXPECT_EQ(c.sleeper.heights.size(), 6u);
  ASSERT_TRUE(c.sleeper.foundation_stiffness.has_value());
  EXPECT_EQ(*c.sleeper.foundation_stiffness, 8e7);
  EXPECT_FALSE(c.sleeper.foundation_damping.has_value());  // auto
  ASSERT_EQ(c.defects.size(), 2u);
  EXPECT_EQ(c.defects[0].name, "defect.1");
  EXPECT_EQ(c.defects[0].type, model::TrackDefectType::Fastening);
  ASSERT_TRUE(c.defects[0].sleeper.has_value());
  EXPECT_EQ(*c.defects[0].sleeper, 40);
  EXPECT_EQ(c.defects[0].stiffness_factor, 0.0);
  EXPECT_FALSE(c.defects[0].x.has_value());
  EXPECT_EQ(c.defects[1].name, "defect.2");
  EXPECT_EQ(c.defects[1].type, model::TrackDefectType::RailJoint);
  ASSERT_TRUE(c.defects[1].x.has_value());
  EXPECT_EQ(*c.defects[1].x, 10.0);
  EXPECT_EQ(c.defects[1].bending_factor, 0.5);
  EXPECT_TRUE(parse("").defects.empty());
}

TEST(IoConfig, PrintedConfigurationReadsBackExactly) {
  // Non-default values in every section, awkward doubles included (shortest round-trip printing).
  const std::string ini =
      "[analysis]\ntype = static\nstart = rest\n"
      "[track]\nsleepers = 77\nsleeper_spacing = 0.6000000000000001\nelements_per_bay = 3\nends = free\n"
      "[rail]\nbeam = euler-bernoulli\nyoungs_modulus = 2.1e11\nshear_modulus = 8e10\narea = 7.69e-3\n"
      "second_moment = 3.055e-5\nshear_coefficient = 0.34\nmass_per_length = 60.21\ndamping_ratio_1 = 0.01\n"
      "damping_frequency_1 = 50\ndamping_ratio_2 = 0.02\ndamping_frequency_2 = 1000\n"
      "[pad]\nstiffness = 1.1e8\ndamping = 1e4\n"
      "[sleeper]\nmass = 150.5\nlength = 1.25\nrail_seat = 0.45\nelements = 5\nyoungs_modulus = 4e10\n"
      "shear_modulus = 1.6e10\nshear_coefficient = 0.8\ndensity = 2400\nheight = 0.22\nwidth = 0.25\n"
      "centre_length = 0.3\ncentre_height = 0.18\ncentre_width = 0.21\nheights = 0.2, 0.2, 0.2, 0.18, 0.18\n"
      "widths =\nfoundation_stiffness = 9.5e7\nfoundation_damping = auto\ncentre_factor = 0.5\n"
      "[ballast]\nmass = 683\nstiffness = 1.2e8\ndamping = 5.88e4\nshear_stiffness = 7.84e7\nshear_damping = "
      "8e4\n"
      "[formation]\nstiffness = 6.5e7\ndamping = 3.1e4\n"
      "[vehicle]\nmodel = moving-force\nwheel_loads = 97854.75, 1e5\nwheel_offsets = 0, 0.1\ncount = 3\n"
      "length = 27\ncarbody_mass = 40000\ncarbody_pitch_inertia = 2e6\nbogie_mass = 3000\n"
      "bogie_pitch_inertia = 3000\nwheelset_mass = 1800\nprimary_stiffness = 2e6\nprimary_damping = 3e4\n"
      "secondary_stiffness = 1e6\nsecondary_damping = 4e4\nbogie_spacing = 18\nwheelbase = 2.7\nspeed = 0.1\n"
      "start_position = 20.125\n"
      "[contact]\nmodel = linear\nhertz_coefficient = 8.7e10\nwheel_radius = 0.43\nlinear_stiffness = 1.5e9\n"
      "[irregularity.3]\ntype = cosine-dip\nstart = -1\nlength = 0.3\ndepth = -1e-4\n"
      "[irregularity.1]\nstart = 30\n"
      "[defect.4]\ntype = hanging-sleeper\nsleeper = 12\ngap = 1e-3\n"
      "[defect.1]\ntype = ballast\nstart = 5\nend = 7.5\nstiffness_factor = 0.25\ndamping_factor = 0.5\n"
      "[time]\nstep = 2.5e-5\nduration = 0.125\nnewmark_beta = 0.3025\nnewmark_gamma = 0.6\n"
      "[solver]\ntype = cholmod\nscratch_dir = /tmp/x\nmemory_budget = 1536K\nwindow_tolerance = 0\n"
      "[output]\nfile = a b.h5\nsummary = s.json\n";
  const model::Config original = parse(ini);
  const std::string printed = format_config(original);
  expect_same_config(parse_config({"printed.ini", printed}), original);
  // Every key of the schema is printed, with its unit comment.
  for (const auto& spec : config_schema()) {
    if (!spec.numbered()) {
      EXPECT_THAT(printed, HasSubstr("\n" + spec.key + " = ")) << spec.name();
    }
  }
  EXPECT_THAT(printed, HasSubstr("[irregularity.1]"));
  EXPECT_THAT(printed, HasSubstr("[irregularity.3]"));
  EXPECT_THAT(printed, HasSubstr("[defect.1]"));
  EXPECT_THAT(printed, HasSubstr("[defect.4]"));
  EXPECT_THAT(printed, HasSubstr("sleeper_spacing = 0.6000000000000001"));
  EXPECT_THAT(printed, HasSubstr("memory_budget = 1536K"));
  EXPECT_THAT(printed, HasSubstr("# m, a real number > 0"));
  // And the defaults too.
  expect_same_config(parse_config({"printed.ini", format_config(model::Config{})}), model::Config{});
}

TEST(IoConfig, ShortestRoundTripNumbers) {
  EXPECT_EQ(format_real(0.1), "0.1");
  EXPECT_EQ(format_real(1e-4), "1e-04");  // the shortest form wins
  EXPECT_EQ(format_real(206e9), "2.06e+11");
  EXPECT_EQ(format_real(44.444), "44.444");
  EXPECT_EQ(format_real(100.0), "100");
}

// ---- Every error path: the exact message for a few, the essential parts for the rest. -------

TEST(IoConfigErrors, UnknownKeyWithSuggestion) {
  EXPECT_EQ(error_of("[track]\nsleepers = 100\nsleeprs = 100\n"),
            "case.ini:3: track.sleeprs = 100: unknown key; did you mean track.sleepers?");
  // The same key in another section.
  EXPECT_EQ(error_of("[track]\nmass = 320\n"),
            "case.ini:2: track.mass = 320: unknown key; did you mean sleeper.mass?");
  // Nothing close: the section's keys are listed.
  EXPECT_THAT(error_of("[pad]\nzzzzzzzzzzzzzzzz = 1\n"),
              HasSubstr("pad.zzzzzzzzzzzzzzzz = 1: unknown key; [pad] has stiffness, damping"));
  // A key before any section.
  EXPECT_EQ(error_of("sleepers = 100\n"),
            "case.ini:1: sleepers = 100: unknown key; did you mean track.sleepers?");
}

TEST(IoConfigErrors, UnknownSection) {
  EXPECT_EQ(error_of("\n[trak]\nsleepers = 100\n"),
            "case.ini:3: trak.sleepers = 100: unknown section [trak]; did you mean track.sleepers?");
  EXPECT_THAT(
      error_of("[irregularity.0]\ntype = v-shape\n"),
      HasSubstr("case.ini:2: irregularity.0.type = v-shape: unknown section [irregularity.0]; irregularity "
                "sections are [irregularity.N], N an integer >= 1"));
  EXPECT_THAT(error_of("[irregularity.a]\ntype = v-shape\n"), HasSubstr("unknown section [irregularity.a]"));
}

TEST(IoConfigErrors, UnknownKeyInAnIrregularitySection) {
  EXPECT_EQ(error_of("[irregularity.3]\ntype = v-shape\ndeph = 1e-3\n"),
            "case.ini:3: irregularity.3.deph = 1e-3: unknown key; did you mean irregularity.3.depth?");
}

TEST(IoConfigErrors, DefectKeysAndModelChecks) {
  EXPECT_EQ(
      error_of("[defect.1]\ntype = fastening\nstifness_factor = 0.5\n"),
      "case.ini:3: defect.1.stifness_factor = 0.5: unknown key; did you mean defect.1.stiffness_factor?");
  EXPECT_THAT(error_of("[defect]\ntype = fastening\n"),
              HasSubstr("unknown section [defect]; defect sections are [defect.N], N an integer >= 1"));
  EXPECT_THAT(
      error_of("[defect.1]\ntype = loose\n"),
      HasSubstr(
          "case.ini:2: defect.1.type = loose: unknown word; expected one of hanging-sleeper | fastening"));
  EXPECT_THAT(
      error_of("[defect.1]\ntype = rail-joint\nx = 3\nbending_factor = 0\n"),
      HasSubstr("case.ini:4: defect.1.bending_factor = 0: out of range; expected a real number in (0, 1]"));
  // What model/ checks (a sleeper outside the track) is reported at the key model/ names.
  const std::string outside = error_of("[defect.1]\ntype = fastening\nsleeper = 500\n");
  EXPECT_THAT(outside, HasSubstr("case.ini:3: defect.1.sleeper = 500"));
}

TEST(IoConfigErrors, MalformedNumbers) {
  EXPECT_EQ(error_of("[track]\nsleeper_spacing = 0.55m\n"),
            "case.ini:2: track.sleeper_spacing = 0.55m: not a real number; expected a real number > 0 (m)");
  EXPECT_EQ(error_of("[track]\nsleepers = 1e2\n"),
            "case.ini:2: track.sleepers = 1e2: not an integer; expected an integer >= 3");
  EXPECT_THAT(error_of("[rail]\nyoungs_modulus = inf\n"),
              HasSubstr("rail.youngs_modulus = inf: not a real number"));
  EXPECT_THAT(error_of("[rail]\nyoungs_modulus = nan\n"),
              HasSubstr("rail.youngs_modulus = nan: not a real number"));
  EXPECT_THAT(error_of("[rail]\nyoungs_modulus = 1e999\n"), HasSubstr("not a real number"));
  EXPECT_THAT(
      error_of("[rail]\nyoungs_modulus =\n"),
      HasSubstr(
          "case.ini:2: rail.youngs_modulus = \"\": not a real number; expected a real number > 0 (Pa)"));
  EXPECT_THAT(
      error_of("[vehicle]\nmodel = moving-force\nwheel_loads = 1e5, x\nwheel_offsets = 0, 1\n"),
      HasSubstr("case.ini:3: vehicle.wheel_loads = 1e5, x: item 2 'x' is not a real number; expected a "
                "comma-separated list of real numbers > 0 (may be empty) (N)"));
  EXPECT_THAT(
      error_of("[vehicle]\nstart_position = far\n"),
      HasSubstr(
          "vehicle.start_position = far: not a real number nor auto; expected auto | a real number (m)"));
}

TEST(IoConfigErrors, OutOfRangeValues) {
  EXPECT_EQ(error_of("[sleeper]\nmass = -320\n"),
            "case.ini:2: sleeper.mass = -320: out of range; expected a real number > 0 (kg)");
  EXPECT_EQ(error_of("[track]\nsleeper_spacing = 0\n"),
            "case.ini:2: track.sleeper_spacing = 0: out of range; expected a real number > 0 (m)");
  EXPECT_EQ(error_of("[track]\nsleepers = 2\n"),
            "case.ini:2: track.sleepers = 2: out of range; expected an integer >= 3");
  EXPECT_EQ(error_of("[track]\nelements_per_bay = 0\n"),
            "case.ini:2: track.elements_per_bay = 0: out of range; expected an integer >= 1");
  EXPECT_EQ(error_of("[time]\nstep = -1e-4\n"),
            "case.ini:2: time.step = -1e-4: out of range; expected a real number > 0 (s)");
  EXPECT_EQ(error_of("[time]\nstep = 0\n"),
            "case.ini:2: time.step = 0: out of range; expected a real number > 0 (s)");
  EXPECT_EQ(error_of("[pad]\ndamping = -1\n"),
            "case.ini:2: pad.damping = -1: out of range; expected a real number >= 0 (N s/m)");
  EXPECT_EQ(error_of("[rail]\ndamping_ratio_1 = 1\n"),
            "case.ini:2: rail.damping_ratio_1 = 1: out of range; expected a real number in [0, 1)");
  EXPECT_EQ(error_of("[vehicle]\ncount = 0\n"),
            "case.ini:2: vehicle.count = 0: out of range; expected an integer >= 1");
  EXPECT_THAT(error_of("[vehicle]\ncount = 99999999999\n"),
              HasSubstr("vehicle.count = 99999999999: out of range"));
  EXPECT_EQ(error_of("[time]\nnewmark_gamma = 0.4\n"),
            "case.ini:2: time.newmark_gamma = 0.4: out of range; expected a real number >= 0.5");
}

TEST(IoConfigErrors, NewmarkStabilityNamesBothParameters) {
  const std::string message = error_of("[time]\nnewmark_gamma = 0.6\nnewmark_beta = 0.25\n");
  EXPECT_THAT(
      message,
      HasSubstr("case.ini:3: time.newmark_beta = 0.25: expected >= (1/2 + newmark_gamma)^2 / 4 = 0.302"));
  EXPECT_THAT(message, HasSubstr("(time.newmark_gamma = 0.6)"));
  // From the command line, the message says so.
  EXPECT_THAT(error_of("", {argument("time.newmark_beta", "0.2")}),
              HasSubstr("command line: time.newmark_beta = 0.2:"));
  // At the bound exactly it is accepted (0.3025 is not exactly representable: tolerance 1e-12).
  EXPECT_EQ(parse("[time]\nnewmark_gamma = 0.6\nnewmark_beta = 0.3025\n").time.newmark_beta, 0.3025);
}

TEST(IoConfigErrors, UnknownEnumWord) {
  EXPECT_EQ(
      error_of("[rail]\nbeam = timoschenko\n"),
      "case.ini:2: rail.beam = timoschenko: unknown word; expected one of timoshenko | euler-bernoulli");
  EXPECT_EQ(error_of("[solver]\ntype = lu\n"),
            "case.ini:2: solver.type = lu: unknown word; expected one of frontal | band | cholmod");
  EXPECT_THAT(
      error_of("[irregularity.1]\ntype = bump\n"),
      HasSubstr(
          "case.ini:2: irregularity.1.type = bump: unknown word; expected one of v-shape | cosine-dip"));
}

TEST(IoConfigErrors, BadByteSuffix) {
  EXPECT_EQ(
      error_of("[solver]\nmemory_budget = 64X\n"),
      "case.ini:2: solver.memory_budget = 64X: not a byte count; expected a non-negative integer with an "
      "optional K, M or G suffix (x 1024, 1024^2, 1024^3) (bytes)");
  EXPECT_THAT(error_of("[solver]\nmemory_budget = -1M\n"),
              HasSubstr("solver.memory_budget = -1M: not a byte count"));
  EXPECT_THAT(error_of("[solver]\nmemory_budget = 99999999999999G\n"), HasSubstr("too large"));
}

TEST(IoConfigErrors, DuplicateKeyNamesBothLines) {
  EXPECT_EQ(error_of("[track]\nsleepers = 100\n\n[rail]\narea = 1e-3\n[track]\nsleepers = 120\n"),
            "case.ini:7: track.sleepers = 120: given twice; expected each key once (first at line 2)");
  EXPECT_THAT(error_of("", {argument("track.sleepers", "100"), argument("track.sleepers", "120")}),
              HasSubstr("command line: track.sleepers = 120: given twice"));
}

TEST(IoConfigErrors, LinesThatAreNotIni) {
  EXPECT_EQ(error_of("[track]\nsleepers\n"),
            "case.ini:2: sleepers: not an INI line; expected 'key = value' or '[section]'");
  EXPECT_THAT(error_of("[ track ]\nsleepers = 100\n"),
              HasSubstr("case.ini:1: [ track ]: malformed section header"));
}

TEST(IoConfigErrors, CommandLineErrorsSayCommandLine) {
  EXPECT_EQ(error_of("", {argument("track.sleeprs", "5")}),
            "command line: track.sleeprs = 5: unknown key; did you mean track.sleepers?");
  EXPECT_EQ(error_of("", {argument("track.sleepers", "two")}),
            "command line: track.sleepers = two: not an integer; expected an integer >= 3");
}

TEST(IoConfigErrors, MovingForceListsMustMatch) {
  EXPECT_EQ(
      error_of("[vehicle]\nmodel = moving-force\nwheel_loads = 1e5, 1e5\nwheel_offsets = 0\n"),
      "case.ini:4: vehicle.wheel_offsets = 0: 1 offsets for 2 vehicle.wheel_loads; expected one offset (m) "
      "per load");
  EXPECT_THAT(
      error_of("[vehicle]\nmodel = moving-force\n"),
      HasSubstr(
          "case.ini: vehicle.wheel_loads = \"\": empty; vehicle.model = moving-force needs at least one "
          "load (N)"));
  EXPECT_THAT(
      error_of("[vehicle]\nwheel_loads = 1e5\n"),
      HasSubstr("case.ini:2: vehicle.wheel_loads = 1e5: only used with vehicle.model = moving-force"));
}

TEST(IoConfigErrors, VehicleGeometry) {
  EXPECT_THAT(
      error_of("[vehicle]\ncount = 2\nlength = 20\n"),
      HasSubstr("case.ini:3: vehicle.length = 20: expected > vehicle.bogie_spacing + vehicle.wheelbase = "
                "21.5 (m): consecutive vehicles overlap"));
  EXPECT_THAT(error_of("[vehicle]\nwheelbase = 20\n"),
              HasSubstr("case.ini:2: vehicle.wheelbase = 20: expected < vehicle.bogie_spacing = 19 (m)"));
}

TEST(IoConfigErrors, RayleighDampingNeedsTwoFrequenciesInOrder) {
  EXPECT_THAT(
      error_of("[rail]\ndamping_ratio_1 = 0.02\ndamping_frequency_1 = 2000\ndamping_frequency_2 = 100\n"),
      HasSubstr(
          "case.ini:4: rail.damping_frequency_2 = 100: expected > rail.damping_frequency_1 = 2000 (Hz)"));
  // A second ratio so small that beta < 0 (C would not be positive semi-definite).
  EXPECT_THAT(error_of("[rail]\ndamping_ratio_1 = 0.05\ndamping_ratio_2 = 0.001\n"),
              HasSubstr("rail.damping_ratio_2 = 0.001: gives a negative stiffness-proportional coefficient"));
  EXPECT_NO_THROW(parse("[rail]\ndamping_ratio_1 = 0.02\ndamping_ratio_2 = 0.02\n"));
}

TEST(IoConfigErrors, TrainMustStayOnTheTrack) {
  // The default coach is 21.5 m long: 20 sleepers (10.45 m) cannot hold it.
  const std::string message = error_of("[track]\nsleepers = 20\n");
  EXPECT_THAT(message, HasSubstr("case.ini:2: track.sleepers = 20: the train leaves the modelled track"));
  EXPECT_THAT(message, HasSubstr("use track.sleepers >= "));
  // A start position that puts the last wheel behind x = 0 is reported at that key.
  EXPECT_EQ(error_of("[vehicle]\nstart_position = 1.0\n"),
            "case.ini:2: vehicle.start_position = 1.0: puts the last wheel at x = -20.5 m, behind the track "
            "(x >= 0); "
            "expected >= 21.5 (the train's length, m) or auto");
  // A start position too far ahead: the leading wheel runs off the end.
  EXPECT_THAT(error_of("[vehicle]\nstart_position = 60\n"), HasSubstr("use track.sleepers >= "));
}

TEST(IoConfigErrors, OutputFileMustBeNamed) {
  EXPECT_EQ(error_of("[output]\nfile =\n"),
            "case.ini:2: output.file = \"\": empty; expected any non-empty text");
  EXPECT_THAT(error_of("[output]\nfile = a.h5\nsummary = a.h5\n"),
              HasSubstr("case.ini:3: output.summary = a.h5: the same path as output.file"));
}

TEST(IoConfigErrors, EveryMessageIsOneLineWithKeyAndValue) {
  // A sweep: one bad value per numeric key; each message names the key and the value.
  for (const auto& spec : config_schema()) {
    const std::string section = spec.numbered() ? spec.family() + ".1" : spec.section;
    if (spec.allowed.find("real number") == std::string::npos &&
        spec.allowed.find("integer") == std::string::npos) {
      continue;
    }
    const std::string name = section + "." + spec.key;
    const std::string message = error_of("[" + section + "]\n" + spec.key + " = 1.5.5\n");
    EXPECT_THAT(message, HasSubstr("case.ini:2: " + name + " = 1.5.5: ")) << name;
    EXPECT_THAT(message, HasSubstr("expected")) << name;
  }
}

}  // namespace
}  // namespace dati::io
