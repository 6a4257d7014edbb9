// The input: INI + command line -> model::Config (io/config.hpp), validated as a run validates it
// (io/run_validation.hpp). Every error path names the key,
// the value, what is allowed and where (file:line or "command line"), on one line.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "io/config.hpp"
#include "io/default_input.hpp"
#include "io/run_validation.hpp"
#include "io_testing.hpp"
#include "model/irregularity.hpp"

namespace dati::io {
namespace {

using testing::argument;
using testing::error_of;
using testing::expect_same_config;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::parse;

TEST(IoConfig, EmptyInputGivesTheDefaultsOfParameters) {
  expect_same_config(parse(""), model::Config{});
  expect_same_config(parse("# only a comment\n\n[track]\n"), model::Config{});
}

TEST(IoConfig, EmbeddedDefaultIsTheExampleFileAndThePapersCase) {
  const std::string example = testing::read_file(DATI_SOURCE_DIR "/examples/paper-ice2.ini");
  ASSERT_FALSE(example.empty());
  EXPECT_EQ(std::string(kDefaultInputText), example);  // byte for byte: embedded at build time
  const model::Config embedded = validate_input({kDefaultInputName, std::string(kDefaultInputText)})->config;
  expect_same_config(embedded, validate_input({"examples/paper-ice2.ini", example})->config);
  // The paper's case is also what model/parameters.hpp defaults to (docs/input.md).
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

TEST(IoConfig, ContactPatchLengthIsAutoAPointLoadOrALength) {
  // Absent or "auto": empty, the solver derives the Hertz chord (model/contact.hpp); 0: a point load.
  EXPECT_FALSE(parse("").contact.patch_length.has_value());
  EXPECT_FALSE(parse("[contact]\npatch_length = auto\n").contact.patch_length.has_value());
  const model::Config given = parse("[contact]\npatch_length = 0.012\n");
  ASSERT_TRUE(given.contact.patch_length.has_value());
  EXPECT_EQ(*given.contact.patch_length, 0.012);
  const model::Config point = parse("", {argument("contact.patch_length", "0")});
  ASSERT_TRUE(point.contact.patch_length.has_value());
  EXPECT_EQ(*point.contact.patch_length, 0.0);
  // Printed as it reads back.
  EXPECT_THAT(format_config(model::Config{}), HasSubstr("\npatch_length = auto"));
  EXPECT_THAT(format_config(given), HasSubstr("\npatch_length = 0.012"));
  // A patch exactly one rail element long (0.55 m / 2) is still allowed.
  EXPECT_EQ(*parse("[contact]\npatch_length = 0.275\n").contact.patch_length, 0.275);
}

TEST(IoConfig, RecordIntervalIsAPositiveStepCount) {
  EXPECT_EQ(parse("").output.record_interval, 1);
  EXPECT_EQ(parse("[output]\nrecord_interval = 7\n").output.record_interval, 7);
  EXPECT_EQ(parse("", {argument("output.record_interval", "+1000")}).output.record_interval, 1000);
  EXPECT_THAT(format_config(parse("[output]\nrecord_interval = 7\n")), HasSubstr("\nrecord_interval = 7"));
}

TEST(IoConfig, CompressionIsADeflateLevel) {
  EXPECT_EQ(parse("").output.compression, 0);
  EXPECT_EQ(parse("[output]\ncompression = 9\n").output.compression, 9);
  EXPECT_THAT(format_config(parse("[output]\ncompression = 1\n")), HasSubstr("\ncompression = 1"));
  EXPECT_THAT(error_of("[output]\ncompression = 10\n"), HasSubstr("output.compression = 10"));
  EXPECT_THAT(error_of("[output]\ncompression = -1\n"), HasSubstr("output.compression = -1"));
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

// The INI grammar (io/config/ini_reader.cpp), case by case.

TEST(IoIniGrammar, AssignmentsCarryTheirFullKeyTrimmedValueAndLine) {
  const std::vector<Assignment> read = read_ini(
      {"case.ini", "# head\n[track]\n\n  sleepers=120 \r\n\tends\t=\tfree\t# x\n[output]\nsummary =\n"});
  ASSERT_EQ(read.size(), 3u);
  EXPECT_EQ(read[0].name, "track.sleepers");
  EXPECT_EQ(read[0].value, "120");
  EXPECT_EQ(read[0].origin, "case.ini:4");
  EXPECT_EQ(read[1].name, "track.ends");
  EXPECT_EQ(read[1].value, "free");
  EXPECT_EQ(read[1].origin, "case.ini:5");
  EXPECT_EQ(read[2].name, "output.summary");
  EXPECT_EQ(read[2].value, "");
  EXPECT_EQ(read[2].origin, "case.ini:7");
}

TEST(IoIniGrammar, KeyEqualsValueWithoutBlanks) {
  const model::Config c = parse("[time]\nstep=2e-4\n[solver]\nmemory_budget=64M\n");
  EXPECT_EQ(c.time.step, 2e-4);
  EXPECT_EQ(c.solver.memory_budget, std::uint64_t{64} << 20);
}

TEST(IoIniGrammar, AHashAlwaysStartsAComment) {
  // No quotes or escapes: what follows '#' is never part of the value, blank before it or not.
  EXPECT_EQ(parse("[output]\nfile = run#2.h5\n").output.file, "run");
  EXPECT_EQ(parse("[output]\nsummary = # none\n").output.summary, "");
  EXPECT_EQ(error_of("[output]\nfile = #result.h5\n"),
            "case.ini:2: output.file = \"\": empty; expected any non-empty text");
  // A header followed by a comment is still a header.
  EXPECT_EQ(parse("[track]  # the track\nsleepers = 120\n").track.sleepers, 120);
}

TEST(IoIniGrammar, BlanksAroundLinesKeysAndValuesDoNotCountButBlanksInsideAValueDo) {
  const model::Config c = parse("  \t[solver]\t \n\t scratch_dir \t=  my scratch dir \t\n   \n\t\n");
  EXPECT_EQ(c.solver.scratch_dir, "my scratch dir");
}

TEST(IoIniGrammar, AnEmptyValueIsTheEmptyText) {
  EXPECT_EQ(parse("[output]\nsummary = run.json\n", {}).output.summary, "run.json");
  EXPECT_EQ(parse("[output]\nsummary =\n").output.summary, "");
  EXPECT_EQ(parse("[output]\nsummary=   \r\n").output.summary, "");
  // Whether empty is allowed is the key's rule.
  EXPECT_EQ(error_of("[track]\nsleepers =\n"),
            "case.ini:2: track.sleepers = \"\": not an integer; expected an integer >= 3");
}

TEST(IoIniGrammar, TheFirstEqualsSignSplitsTheLine) {
  EXPECT_EQ(parse("[output]\nfile = a=b.h5\n").output.file, "a=b.h5");
  EXPECT_EQ(parse("[output]\nfile == b.h5\n").output.file, "= b.h5");
  EXPECT_THAT(error_of("[track]\n= 120\n"), HasSubstr("case.ini:2: track. = 120: unknown key"));
}

TEST(IoIniGrammar, CrlfLineEndsAndALastLineWithoutEnd) {
  const model::Config c = parse("[track]\r\nsleepers = 120\r\n\r\nends = free");
  EXPECT_EQ(c.track.sleepers, 120);
  EXPECT_EQ(c.track.ends, model::TrackEnds::Free);
  // A CR alone does not end a line: the two keys are one value.
  EXPECT_THAT(error_of("[track]\nsleepers = 120\rends = free\n"),
              HasSubstr("case.ini:2: track.sleepers = 120\\rends = free: not an integer"));
}

TEST(IoIniGrammar, SectionsAndFullNames) {
  // A section may come back; its keys may not.
  const model::Config c = parse("[track]\nsleepers = 100\n[rail]\narea = 1e-3\n[track]\nends = free\n");
  EXPECT_EQ(c.track.sleepers, 100);
  EXPECT_EQ(c.track.ends, model::TrackEnds::Free);
  EXPECT_EQ(c.rail.area, 1e-3);
  // A header ending in '.' gets no second dot; before any header a key is taken as its full name.
  EXPECT_EQ(parse("[track.]\nsleepers = 120\n").track.sleepers, 120);
  EXPECT_EQ(parse("track.sleepers = 120\n[rail]\narea = 1e-3\n").track.sleepers, 120);
  EXPECT_EQ(error_of("track.sleepers = 100\n[track]\nsleepers = 120\n"),
            "case.ini:3: track.sleepers = 120: given twice; expected each key once (first at line 1)");
  // Headers: no blank, no '=', not empty.
  EXPECT_THAT(error_of("[]\n"), HasSubstr("case.ini:1: [\"\"]: malformed section header"));
  EXPECT_THAT(error_of("[track\tx]\n"), HasSubstr("case.ini:1: [track\\tx]: malformed section header"));
  EXPECT_THAT(error_of("[a=b]\n"), HasSubstr("case.ini:1: [a=b]: malformed section header"));
  // An unclosed header is a line without '='.
  EXPECT_EQ(error_of("[track\n"),
            "case.ini:1: [track: not an INI line; expected 'key = value' or '[section]'");
}

TEST(IoIniGrammar, TheSyntaxOfTheWholeTextIsCheckedBeforeItsKeys) {
  EXPECT_EQ(error_of("[track]\nsleeprs = 100\nnot a line\n"),
            "case.ini:3: not a line: not an INI line; expected 'key = value' or '[section]'");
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
      "patch_length = 0.0125\n"
      "[irregularity.3]\ntype = cosine-dip\nstart = -0.1\nlength = 0.3\ndepth = -1e-4\n"
      "[irregularity.1]\nstart = 30\n"
      "[defect.4]\ntype = hanging-sleeper\nsleeper = 12\ngap = 1e-3\n"
      "[defect.1]\ntype = ballast\nstart = 5\nend = 7.5\nstiffness_factor = 0.25\ndamping_factor = 0.5\n"
      "[time]\nstep = 2.5e-5\nduration = 0.125\nnewmark_beta = 0.3025\nnewmark_gamma = 0.6\n"
      "[solver]\ntype = cholmod\nscratch_dir = /tmp/x\nmemory_budget = 1536K\nwindow_tolerance = 0\n"
      "[output]\nfile = a b.h5\nsummary = s.json\nsnapshot_interval = 50\nrecord_interval = 3\n";
  const model::Config original = parse(ini);
  const std::string printed = format_config(original);
  expect_same_config(validate_input({"printed.ini", printed})->config, original);
  // Every key of the schema is printed, with its unit comment.
  // ([settlement] only in a settlement run: tests/io_settlement_config_test.cpp.)
  for (const auto& spec : config_schema()) {
    if (!spec.numbered() && spec.section.rfind("settlement", 0) != 0) {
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
  expect_same_config(validate_input({"printed.ini", format_config(model::Config{})})->config,
                     model::Config{});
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

TEST(IoConfigErrors, TheFamilyPlaceholderIsNoSection) {
  // The docs write the numbered sections as [defect.N]; N must be a number in the input.
  EXPECT_EQ(error_of("[defect.N]\ntype = fastening\n"),
            "case.ini:2: defect.N.type = fastening: unknown section [defect.N]; defect sections are "
            "[defect.N], N an integer >= 1");
  EXPECT_THAT(error_of("", {argument("irregularity.N.type", "v-shape")}),
              HasSubstr("command line: irregularity.N.type = v-shape: unknown section [irregularity.N]"));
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
            "case.ini:2: vehicle.count = 0: out of range; expected an integer in [1, 10000]");
  EXPECT_EQ(
      error_of("[vehicle]\ncount = 99999999999\n"),
      "case.ini:2: vehicle.count = 99999999999: too large: at most 10000; expected an integer in [1, 10000]");
  EXPECT_EQ(error_of("[time]\nnewmark_gamma = 0.4\n"),
            "case.ini:2: time.newmark_gamma = 0.4: out of range; expected a real number >= 0.5");
}

TEST(IoConfigErrors, IntegersBeyondTheirTypeAreTooLargeNotMalformed) {
  EXPECT_EQ(error_of("[track]\nsleepers = 99999999999999999999\n"),
            "case.ini:2: track.sleepers = 99999999999999999999: too large: at most 9223372036854775807; "
            "expected an integer >= 3");
  EXPECT_EQ(error_of("[track]\nelements_per_bay = 3000000000\n"),
            "case.ini:2: track.elements_per_bay = 3000000000: too large: at most 2147483647; expected an "
            "integer >= 1");
  EXPECT_EQ(error_of("[irregularity.1]\ntype = random\nharmonics = 1000001\n"),
            "case.ini:3: irregularity.1.harmonics = 1000001: too large: at most 1000000; expected an integer "
            "in [1, 1000000]");
  EXPECT_THAT(error_of("[defect.1]\ntype = fastening\nsleeper = 99999999999999999999\n"),
              HasSubstr("defect.1.sleeper = 99999999999999999999: too large: at most 9223372036854775807"));
  EXPECT_THAT(error_of("[wheel_defect.1]\ntype = flat\nwheels = 1, 99999999999\n"),
              HasSubstr("wheel_defect.1.wheels = 1, 99999999999: item 2 is too large: at most 2147483647"));
  EXPECT_EQ(error_of("[track]\nsleepers = -99999999999999999999\n"),
            "case.ini:2: track.sleepers = -99999999999999999999: out of range; expected an integer >= 3");
  EXPECT_EQ(error_of("[track]\nsleepers = 1e3\n"),
            "case.ini:2: track.sleepers = 1e3: not an integer; expected an integer >= 3");
}

TEST(IoConfigErrors, LongAndBinaryValuesAreCutAndEscapedInTheMessage) {
  const std::string long_value(1 << 20, '7');
  const std::string message = error_of("[track]\nsleeper_spacing = " + long_value + "x\n");
  EXPECT_EQ(message, "case.ini:2: track.sleeper_spacing = " + std::string(60, '7') +
                         "... (1048577 bytes): not a real number; expected a real number > 0 (m)");
  EXPECT_EQ(error_of("", {argument("track.sleeper_spacing", std::string("0.5\x00\x01\xff", 6))}),
            "command line: track.sleeper_spacing = 0.5\\x00\\x01\\xff: not a real number; expected a real "
            "number > 0 (m)");
  // UTF-8 text stays as written.
  EXPECT_THAT(error_of("[contact]\nmodel = h\xc3\xa9rtz\n"),
              HasSubstr("contact.model = h\xc3\xa9rtz: unknown word"));
  // A line of raw bytes that is not INI.
  const std::string binary(
      "\x7f"
      "ELF\x02\x01\x01\x00\x00",
      9);
  EXPECT_EQ(error_of(binary + std::string(100, 'A') + "\n"),
            "case.ini:1: \\x7fELF\\x02\\x01\\x01\\x00\\x00" + std::string(51, 'A') +
                "... (109 bytes): not an INI line; expected 'key = value' or '[section]'");
}

TEST(IoConfig, AByteOrderMarkBeforeTheFirstLineIsSkipped) {
  const model::Config c = parse("\xEF\xBB\xBF[track]\nsleepers = 120\n");
  EXPECT_EQ(c.track.sleepers, 120);
  EXPECT_EQ(parse("\xEF\xBB\xBF# comment\r\n[time]\r\nstep = 2e-4\r\n").time.step, 2e-4);
  // Elsewhere it is not blank space.
  EXPECT_THAT(error_of("[track]\n\xEF\xBB\xBFsleepers = 120\n"), HasSubstr("\\xef\\xbb\\xbf"));
}

TEST(IoConfigErrors, AnIrregularityWhollyOffTheTrackIsRefused) {
  // The default track spans x = 0 .. 54.45 m.
  EXPECT_EQ(error_of("[irregularity.1]\ntype = v-shape\nstart = 60\nlength = 1\ndepth = 1e-3\n"),
            "case.ini:3: irregularity.1.start = 60: the irregularity spans x = 60 .. 61 m, wholly off the "
            "track, which spans x = 0 .. 54.45 m (to the last sleeper); expected a profile that "
            "reaches the track");
  EXPECT_THAT(error_of("[irregularity.2]\ntype = bad-weld\nstart = -3\nlength = 0.5\ndepth = 1e-4\n"),
              HasSubstr("case.ini:3: irregularity.2.start = -3: the irregularity spans x = -3 .. -2.5 m"));
  EXPECT_THAT(error_of("[irregularity.1]\ntype = corrugation\nstart = -10\nend = -1\nwavelength = 0.05\n"
                       "amplitude = 1e-5\n"),
              HasSubstr("irregularity.1.start = -10: the irregularity spans x = -10 .. -1 m, wholly off"));
  // Partly on the track is fine.
  EXPECT_NO_THROW(parse("[irregularity.1]\ntype = v-shape\nstart = 54\nlength = 1\ndepth = 1e-3\n"));
  // A measured profile: named by its file.
  testing::TempDir dir;
  testing::write_file(dir.file("far.csv"), "x,r\n100,0\n101,1e-4\n102,0\n");
  try {
    validate_input({dir.file("case.ini"), "[irregularity.3]\ntype = measured\nfile = far.csv\n"})->config;
    ADD_FAILURE() << "a profile off the track was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              dir.file("case.ini") +
                  ":3: irregularity.3.file = far.csv: the profile spans x = "
                  "100 .. 102 m, wholly off the track, which spans x = 0 .. 54.45 m (to the last "
                  "sleeper); expected a profile that reaches the track");
  }
}

TEST(IoConfigErrors, ContactPatchLengthMustBeNonNegativeAndFitInARailElement) {
  EXPECT_EQ(error_of("[contact]\npatch_length = -0.01\n"),
            "case.ini:2: contact.patch_length = -0.01: out of range; expected auto | a real number >= 0 (m)");
  EXPECT_EQ(error_of("[contact]\npatch_length = short\n"),
            "case.ini:2: contact.patch_length = short: not a real number nor auto; expected auto | a real "
            "number >= 0 (m)");
  // Longer than a rail element (0.55 m / 2 elements per bay): refused before the run, naming both.
  EXPECT_THAT(error_of("[contact]\npatch_length = 0.3\n"),
              HasSubstr("case.ini:2: contact.patch_length = 0.3 m exceeds the rail element length 0.275 m"));
  // auto (the 14 mm Hertz chord of the ICE2) on 1.1 cm elements: the origin is elements_per_bay's line.
  const std::string fine = error_of("[track]\nelements_per_bay = 50\n");
  EXPECT_THAT(fine, HasSubstr("case.ini:2: contact.patch_length = 0.014"));
  EXPECT_THAT(fine, HasSubstr(" m (auto) exceeds the rail element length 0.011 m"));
}

TEST(IoConfigErrors, RecordIntervalMustBeAnIntegerOfAtLeastOne) {
  EXPECT_EQ(error_of("[output]\nrecord_interval = 0\n"),
            "case.ini:2: output.record_interval = 0: out of range; expected an integer >= 1");
  EXPECT_EQ(error_of("[output]\nrecord_interval = -3\n"),
            "case.ini:2: output.record_interval = -3: out of range; expected an integer >= 1");
  EXPECT_EQ(error_of("[output]\nrecord_interval = 2.5\n"),
            "case.ini:2: output.record_interval = 2.5: not an integer; expected an integer >= 1");
  EXPECT_EQ(error_of("", {argument("output.record_interval", "")}),
            "command line: output.record_interval = \"\": not an integer; expected an integer >= 1");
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
  // Generalized-alpha takes its beta and gamma from rho_infinity: the Newmark keys are not used, so
  // they are not held to the Newmark rule.
  EXPECT_NO_THROW(parse("[time]\nintegrator = generalized-alpha\nnewmark_beta = 0.1\n"));
  EXPECT_THAT(error_of("[time]\nintegrator = newmark\nnewmark_beta = 0.1\n"),
              HasSubstr("case.ini:3: time.newmark_beta = 0.1: expected >= (1/2 + newmark_gamma)^2 / 4"));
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

// ---- Every irregularity type, wheel defects and their errors (docs/irregularities.md). ----

/// The irregularity-type and wheel-defect fields of two configurations' irregularity and wheel-defect
/// sections, exactly (io_testing.hpp's expect_same_config compares the older fields).
void expect_same_defect_sections(const model::Config& a, const model::Config& b) {
  ASSERT_EQ(a.irregularities.size(), b.irregularities.size());
  for (std::size_t i = 0; i < a.irregularities.size(); ++i) {
    const auto &x = a.irregularities[i], &y = b.irregularities[i];
    EXPECT_EQ(x.angle, y.angle) << x.name;
    EXPECT_EQ(x.shape, y.shape) << x.name;
    EXPECT_EQ(x.end, y.end) << x.name;
    EXPECT_EQ(x.wavelength, y.wavelength) << x.name;
    EXPECT_EQ(x.amplitude, y.amplitude) << x.name;
    EXPECT_EQ(x.taper, y.taper) << x.name;
    EXPECT_EQ(x.spectrum, y.spectrum) << x.name;
    EXPECT_EQ(x.wavelength_min, y.wavelength_min) << x.name;
    EXPECT_EQ(x.wavelength_max, y.wavelength_max) << x.name;
    EXPECT_EQ(x.harmonics, y.harmonics) << x.name;
    EXPECT_EQ(x.seed, y.seed) << x.name;
    EXPECT_EQ(x.file, y.file) << x.name;
    EXPECT_EQ(x.profile_x, y.profile_x) << x.name;
    EXPECT_EQ(x.profile_r, y.profile_r) << x.name;
  }
  ASSERT_EQ(a.wheel_defects.size(), b.wheel_defects.size());
  for (std::size_t i = 0; i < a.wheel_defects.size(); ++i) {
    const auto &x = a.wheel_defects[i], &y = b.wheel_defects[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.type, y.type) << x.name;
    EXPECT_EQ(x.shape, y.shape) << x.name;
    EXPECT_EQ(x.length, y.length) << x.name;
    EXPECT_EQ(x.depth, y.depth) << x.name;
    EXPECT_EQ(x.wheel_radius, y.wheel_radius) << x.name;
    EXPECT_EQ(x.order, y.order) << x.name;
    EXPECT_EQ(x.amplitude, y.amplitude) << x.name;
    EXPECT_EQ(x.phase, y.phase) << x.name;
    EXPECT_EQ(x.position, y.position) << x.name;
    EXPECT_EQ(x.wheels, y.wheels) << x.name;
  }
}

/// Every irregularity type in one input (a 100-sleeper track: its end is x = 99 * 0.55 = 54.45 m).
const char* const kEveryIrregularity =
    "[irregularity.1]\ntype = v-shape\nstart = 14\nlength = 0.6\ndepth = 2e-3\n"
    "[irregularity.2]\ntype = cosine-dip\nstart = 16\nlength = 1.2\ndepth = 1e-3\n"
    "[irregularity.3]\ntype = dipped-joint\nstart = 18\nlength = 1.0\nangle = 0.02\nshape = cosine\n"
    "[irregularity.4]\ntype = bad-weld\nstart = 20\nlength = 0.1\ndepth = -0.2e-3\n"
    "[irregularity.5]\ntype = rail-joint-step\nstart = 22\nlength = 0.05\ndepth = 0.3e-3\nshape = linear\n"
    "[irregularity.6]\ntype = corrugation\nstart = 24\nwavelength = 0.06\namplitude = 25e-6\n"
    "[irregularity.7]\ntype = random\nstart = 0\nend = 50\nspectrum = german-high\nwavelength_min = 2\n"
    "wavelength_max = 40\nharmonics = 300\nseed = 12345\ntaper = 2.5\n"
    "[irregularity.8]\ntype = measured\nfile = profiles/rail.csv\n";

TEST(IoIrregularities, EveryTypeIsSelectableWithItsKeys) {
  testing::TempDir dir;
  std::filesystem::create_directory(dir.path() / "profiles");
  testing::write_file(dir.file("profiles/rail.csv"), "x,r\n30,0\n30.5,1e-3\n31,0\n");
  const model::Config c = validate_input({dir.file("case.ini"), kEveryIrregularity})->config;
  ASSERT_EQ(c.irregularities.size(), 8u);
  const auto& irr = c.irregularities;
  EXPECT_EQ(irr[2].type, "dipped-joint");
  EXPECT_EQ(irr[2].angle, 0.02);
  EXPECT_EQ(irr[2].shape, "cosine");
  EXPECT_EQ(irr[3].depth, -0.2e-3);
  EXPECT_EQ(irr[4].shape, "linear");
  EXPECT_EQ(irr[5].wavelength, 0.06);
  EXPECT_EQ(irr[5].amplitude, 25e-6);
  EXPECT_FALSE(irr[5].taper.has_value());  // the class's default (one wavelength)
  // An empty end is the track's end, (sleepers - 1) * sleeper_spacing, computed as io/ does.
  ASSERT_TRUE(irr[5].end.has_value());
  EXPECT_EQ(*irr[5].end, 99.0 * 0.55);
  EXPECT_EQ(*irr[6].end, 50.0);  // given: kept
  EXPECT_EQ(irr[6].spectrum, "german-high");
  EXPECT_EQ(irr[6].wavelength_min, 2.0);
  EXPECT_EQ(irr[6].wavelength_max, 40.0);
  EXPECT_EQ(irr[6].harmonics, 300);
  EXPECT_EQ(irr[6].seed, 12345);
  EXPECT_EQ(irr[6].taper, 2.5);
  // The measured file, relative to the INI's directory, read into the points; `file` is the path read.
  EXPECT_EQ(irr[7].profile_x, (std::vector<double>{30.0, 30.5, 31.0}));
  EXPECT_EQ(irr[7].profile_r, (std::vector<double>{0.0, 1e-3, 0.0}));
  EXPECT_EQ(std::filesystem::path(irr[7].file), (dir.path() / "profiles/rail.csv").lexically_normal());

  // The run's profile is their sum; each section at a point where only it is non-zero.
  const model::IrregularityProfile profile = model::make_irregularity_profile(c.irregularities);
  ASSERT_EQ(profile.size(), 8u);
  EXPECT_EQ(profile.section(7).elevation(30.5), 1e-3);
  EXPECT_EQ(profile.section(4).elevation(40.0), 0.3e-3);  // the step stays down after its ramp
  EXPECT_EQ(profile.section(5).support_end(), 99.0 * 0.55);
  // Reading the same input again gives the same random profile bit for bit (same keys and seed).
  const model::IrregularityProfile again = model::make_irregularity_profile(
      validate_input({dir.file("case.ini"), kEveryIrregularity})->config.irregularities);
  for (double x : {0.5, 7.25, 33.3, 49.0}) EXPECT_EQ(again.elevation(x), profile.elevation(x)) << x;
}

TEST(IoIrregularities, PrintedConfigurationWithEveryTypeReadsBackExactly) {
  testing::TempDir dir;
  std::filesystem::create_directory(dir.path() / "profiles");
  testing::write_file(dir.file("profiles/rail.csv"), "30,0\n30.5,1e-3\n31,0\n");
  const std::string ini = std::string(kEveryIrregularity) +
                          "[vehicle]\ncount = 2\n[time]\nduration = 0.1\n"
                          "[wheel_defect.2]\ntype = out-of-round\norder = 3\namplitude = 5e-5\nphase = 0.5\n"
                          "wheel_radius = 0.45\n"
                          "[wheel_defect.1]\ntype = flat\nshape = rounded\nlength = 0.06\ndepth = 0.5e-3\n"
                          "position = 1.25\nwheels = 1, 6\n";
  const model::Config original = validate_input({dir.file("case.ini"), ini})->config;
  const std::string printed = format_config(original);
  // Printed elsewhere (another directory): the measured file is named by its absolute path.
  const model::Config reread = validate_input({"elsewhere/printed.ini", printed})->config;
  expect_same_config(reread, original);
  expect_same_defect_sections(reread, original);
  EXPECT_THAT(printed, HasSubstr("[wheel_defect.1]"));
  EXPECT_THAT(printed, HasSubstr("wheels = 1, 6"));
  ASSERT_EQ(original.wheel_defects.size(), 2u);
  EXPECT_EQ(original.wheel_defects[0].wheels, (std::vector<int>{1, 6}));
  EXPECT_EQ(original.wheel_defects[1].name, "wheel_defect.2");
  EXPECT_EQ(original.wheel_defects[1].order, 3);
  EXPECT_EQ(original.wheel_defects[1].wheel_radius, 0.45);
  EXPECT_FALSE(original.wheel_defects[1].depth.has_value());
  EXPECT_TRUE(original.wheel_defects[1].wheels.empty());  // every wheel
}

TEST(IoIrregularities, TheVShapeExampleIsThePapersCasePlusOneV) {
  // examples/paper-vshape.ini (docs/validation.md, the V-shape study): the paper's case, the V with its
  // bottom over the middle sleeper, and the finer time step; nothing else differs.
  const std::string path = DATI_SOURCE_DIR "/examples/paper-vshape.ini";
  const model::Config v = validate_input({path, testing::read_file(path)})->config;
  ASSERT_EQ(v.irregularities.size(), 1u);
  const model::IrregularityParams& dip = v.irregularities[0];
  EXPECT_EQ(dip.type, "v-shape");
  EXPECT_EQ(dip.length, 0.6);
  EXPECT_EQ(dip.depth, 2e-3);
  const double middle = static_cast<double>((v.track.sleepers - 1) / 2) * v.track.sleeper_spacing;
  EXPECT_NEAR(dip.start + 0.5 * dip.length, middle, 1e-12);  // 26.95 m, up to the decimal inputs' rounding
  model::Config same = v;
  same.irregularities.clear();
  same.time.step = model::Config{}.time.step;
  same.output.file = model::Config{}.output.file;
  expect_same_config(same, model::Config{});
}

TEST(IoConfig, TheLongLineExampleIsThePapersCaseOnTenKilometres) {
  // examples/long-line.ini (README, "Long tracks"; docs/dynamics.md section 10): the paper's case on
  // 10 km with the dissipative Newmark rule, out of core, every 10th step recorded; nothing else.
  const std::string path = DATI_SOURCE_DIR "/examples/long-line.ini";
  const model::Config line = validate_input({path, testing::read_file(path)})->config;
  EXPECT_EQ(line.track.sleepers, 18183);
  EXPECT_EQ(line.time.newmark_gamma, 0.505);
  EXPECT_EQ(line.time.newmark_beta, 0.25250625);  // (1/2 + gamma)^2 / 4
  EXPECT_EQ(line.solver.memory_budget, 32u << 20);
  EXPECT_EQ(line.output.record_interval, 10);
  model::Config same = line;
  const model::Config defaults;
  same.track.sleepers = defaults.track.sleepers;
  same.time.newmark_gamma = defaults.time.newmark_gamma;
  same.time.newmark_beta = defaults.time.newmark_beta;
  same.solver.memory_budget = defaults.solver.memory_budget;
  same.output.record_interval = defaults.output.record_interval;
  same.output.file = defaults.output.file;
  expect_same_config(same, defaults);
}

TEST(IoIrregularities, CommandLineFileIsTakenFromTheWorkingDirectory) {
  testing::TempDir dir;
  testing::write_file(dir.file("rail.csv"), "30,0\n31,1e-4\n");
  // An absolute path on the command line (a relative one would be the working directory's).
  const model::Config c = validate_input({dir.file("case.ini"), "[irregularity.1]\ntype = measured\n"},
                                         {argument("irregularity.1.file", dir.file("rail.csv"))})
                              ->config;
  EXPECT_EQ(c.irregularities[0].profile_r, (std::vector<double>{0.0, 1e-4}));
}

// Each type's input errors through validate_input: one line naming where, the key, the value and
// what is allowed.
TEST(IoIrregularityErrors, EachTypesValuesAreChecked) {
  EXPECT_THAT(error_of("[irregularity.1]\ntype = sine\n"),
              HasSubstr("case.ini:2: irregularity.1.type = sine: unknown word; expected one of v-shape | "
                        "cosine-dip | dipped-joint | bad-weld | rail-joint-step | corrugation | random | "
                        "measured"));
  EXPECT_EQ(error_of("[irregularity.1]\ntype = dipped-joint\nangle = 3.5\n"),
            "case.ini:3: irregularity.1.angle = 3.5: out of range; expected a real number in (0, "
            "3.141592653589793) (rad)");
  EXPECT_EQ(error_of("[irregularity.1]\ntype = dipped-joint\nshape = round\n"),
            "case.ini:3: irregularity.1.shape = round: unknown word; expected one of linear | cosine");
  EXPECT_EQ(error_of("[irregularity.2]\ntype = bad-weld\nlength = 0\n"),
            "case.ini:3: irregularity.2.length = 0: out of range; expected a real number > 0 (m)");
  EXPECT_EQ(error_of("[irregularity.1]\ntype = corrugation\nwavelength = -0.05\n"),
            "case.ini:3: irregularity.1.wavelength = -0.05: out of range; expected a real number > 0 (m)");
  // What the class checks (taper against its end) is reported at the key it names.
  EXPECT_EQ(error_of("[irregularity.1]\ntype = corrugation\nstart = 10\nend = 11\ntaper = 0.6\n"),
            "case.ini:5: irregularity.1.taper = 0.6: must be > 0 and <= (end - start)/2 = 0.5 (m)");
  EXPECT_EQ(error_of("[irregularity.1]\ntype = corrugation\nstart = 10\nend = 9\n"),
            "case.ini:4: irregularity.1.end = 9: must be finite and > start = 10 (m)");
  // The default end (the track's end) behind the start: said so, at the start key.
  EXPECT_EQ(error_of("[irregularity.3]\ntype = random\nstart = 60\n"),
            "case.ini:3: irregularity.3.start = 60: expected < the track's end (the last sleeper's x) "
            "= 54.45 (m), where irregularity.3.end defaults; or set irregularity.3.end");
  EXPECT_EQ(
      error_of("[irregularity.1]\ntype = random\nspectrum = fra-7\n"),
      "case.ini:3: irregularity.1.spectrum = fra-7: unknown word; expected one of fra-1 | fra-2 | fra-3 | "
      "fra-4 | fra-5 | fra-6 | german-low | german-high");
  EXPECT_EQ(error_of("[irregularity.1]\ntype = random\nharmonics = 0\n"),
            "case.ini:3: irregularity.1.harmonics = 0: out of range; expected an integer in [1, 1000000]");
  EXPECT_EQ(error_of("[irregularity.1]\ntype = random\nseed = -3\n"),
            "case.ini:3: irregularity.1.seed = -3: out of range; expected an integer >= 0");
  EXPECT_THAT(
      error_of("[irregularity.1]\ntype = random\nstart = 0\nwavelength_min = 50\nwavelength_max = 40\n"),
      HasSubstr("case.ini:5: irregularity.1.wavelength_max = 40: "));
}

TEST(IoIrregularityErrors, MeasuredProfileFileErrorsNameTheFileAndLine) {
  testing::TempDir dir;
  const std::string ini_path = dir.file("case.ini");
  const auto measured_error = [&](const std::string& csv) {
    testing::write_file(dir.file("rail.csv"), csv);
    try {
      validate_input({ini_path, "[irregularity.4]\ntype = measured\nfile = rail.csv\n"})->config;
    } catch (const ConfigError& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
      // Where the key is, the key and value as written, then the file's own line.
      EXPECT_THAT(message,
                  HasSubstr(ini_path + ":3: irregularity.4.file = rail.csv: " + dir.file("rail.csv")));
      return message;
    }
    ADD_FAILURE() << "accepted: " << csv;
    return std::string();
  };
  EXPECT_THAT(
      measured_error("x,r\n0,0\n1.25,abc\n"),
      HasSubstr("rail.csv:3: '1.25,abc': r = 'abc' is not a number; expected x,r as two real numbers (m)"));
  EXPECT_THAT(measured_error("0,0\n2,1e-4\n1,0\n"),
              HasSubstr("rail.csv:3: '1,0': x = 1 is not greater than x = 2 on line 2 (unsorted)"));
  EXPECT_THAT(measured_error("0,0\n2,1e-4\n2,0\n"), HasSubstr("(duplicate)"));
  EXPECT_THAT(measured_error("0,0\n"),
              HasSubstr("rail.csv:1: end of file after 1 data row; expected at least 2"));
  EXPECT_THAT(measured_error("0,0,1\n1,0\n"), HasSubstr("rail.csv:1: '0,0,1': 3 columns"));
  // A file that does not exist: its path and the system's reason.
  std::filesystem::remove(dir.file("rail.csv"));
  try {
    validate_input({ini_path, "[irregularity.4]\ntype = measured\nfile = rail.csv\n"})->config;
    ADD_FAILURE() << "a missing file was accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(std::string(e.what()),
                HasSubstr(ini_path + ":3: irregularity.4.file = rail.csv: " + dir.file("rail.csv") +
                          ": cannot open the profile file: No such file or directory"));
  }
  // No file at all.
  EXPECT_EQ(error_of("[irregularity.2]\ntype = measured\n"),
            "case.ini: irregularity.2.file = \"\": empty; type = measured needs a CSV file of x,r rows (m), "
            "relative to the INI file's directory");
}

TEST(IoWheelDefectErrors, EachValueAndTheWheelNumbersAreChecked) {
  EXPECT_EQ(error_of("[wheel_defect.1]\ntype = crack\n"),
            "case.ini:2: wheel_defect.1.type = crack: unknown word; expected one of flat | out-of-round");
  EXPECT_EQ(error_of("[wheel_defect.1]\nshape = square\n"),
            "case.ini:2: wheel_defect.1.shape = square: unknown word; expected one of new | rounded");
  EXPECT_EQ(error_of("[wheel_defect.1]\nlength = -0.05\n"),
            "case.ini:2: wheel_defect.1.length = -0.05: out of range; expected a real number > 0 (m)");
  EXPECT_EQ(error_of("[wheel_defect.1]\ntype = out-of-round\norder = 0\n"),
            "case.ini:3: wheel_defect.1.order = 0: out of range; expected an integer >= 1");
  EXPECT_EQ(error_of("[wheel_defect.1]\nwheels = 1, two\n"),
            "case.ini:2: wheel_defect.1.wheels = 1, two: item 2 'two' is not an integer; expected a "
            "comma-separated list of integers >= 1 (empty: every wheel)");
  // What model/ checks: the chord against the wheel, the depth of a new flat.
  EXPECT_THAT(error_of("[wheel_defect.2]\nlength = 1\n"),
              HasSubstr("case.ini:2: wheel_defect.2.length = 1: "));
  EXPECT_THAT(error_of("[wheel_defect.2]\nlength = 1\n"),
              HasSubstr("0.92"));  // 2 R, R = contact.wheel_radius
  EXPECT_THAT(error_of("[wheel_defect.1]\nshape = new\ndepth = 1e-3\n"),
              HasSubstr("case.ini:3: wheel_defect.1.depth = 1e-3: "));  // the value as written
  // Wheel numbers within the train: one half car has wheels 1 .. 4, two have 1 .. 8.
  EXPECT_EQ(error_of("[wheel_defect.3]\nwheels = 2, 5\n"),
            "case.ini:2: wheel_defect.3.wheels = 2, 5: wheel 5 does not exist; the train has wheels 1 .. 4 "
            "(from the leading wheel)");
  EXPECT_NO_THROW(parse("[vehicle]\ncount = 2\n[time]\nduration = 0.1\n[wheel_defect.3]\nwheels = 2, 5\n"));
  EXPECT_THAT(error_of("[wheel_defect.1]\nwheels = 3, 3\n"),
              HasSubstr("case.ini:2: wheel_defect.1.wheels = 3, 3: wheel 3 is listed twice"));
  EXPECT_THAT(error_of("[wheel_defect]\ntype = flat\n"),
              HasSubstr("unknown section [wheel_defect]; wheel_defect sections are [wheel_defect.N]"));
}

TEST(IoTrackDefectErrors, LocationsAndValuesAreChecked) {
  // A sleeper outside the track (100 sleepers: 0 .. 99), a range with no sleeper, no location.
  EXPECT_EQ(error_of("[defect.2]\ntype = hanging-sleeper\nsleeper = 100\ngap = 1e-3\n"),
            "case.ini:3: defect.2.sleeper = 100: must lie in [0, 99] (track.sleepers = 100)");
  EXPECT_EQ(
      error_of("[defect.1]\ntype = ballast\nstart = 1.0\nend = 1.05\nstiffness_factor = 0.5\n"),
      "case.ini:3: defect.1.start = 1.0: the range [1, 1.05] m contains no sleeper (sleeper i at x = i * "
      "0.55 m, i = 0 .. 99)");
  EXPECT_EQ(error_of("[defect.1]\ntype = fastening\nstiffness_factor = 0\n"),
            "case.ini:2: defect.1.type = fastening: give defect.1.sleeper or defect.1.start and defect.1.end "
            "(m)");
  EXPECT_EQ(error_of("[defect.1]\ntype = hanging-sleeper\nsleeper = 3\ngap = -1e-3\n"),
            "case.ini:4: defect.1.gap = -1e-3: out of range; expected a real number >= 0 (m)");
  EXPECT_EQ(error_of("[defect.1]\ntype = fastening\nsleeper = 3\ndamping_factor = -1\n"),
            "case.ini:4: defect.1.damping_factor = -1: out of range; expected a real number >= 0");
  // The flexible sleeper's keys, and a hanging sleeper on it.
  EXPECT_THAT(error_of("[sleeper]\nmodel = beam\nrail_seat = 1\n"),
              HasSubstr("case.ini:3: sleeper.rail_seat = 1: must lie in [0, sleeper.length - "
                        "sleeper.centre_length = 0.95] m"));
  EXPECT_EQ(
      error_of("[sleeper]\nmodel = beam\n[defect.1]\ntype = hanging-sleeper\nsleeper = 3\n"),
      "case.ini:4: defect.1.type = hanging-sleeper: not available with sleeper.model = beam (the beam's "
      "foundation is distributed; use sleeper.model = rigid)");
}

}  // namespace
}  // namespace dati::io
