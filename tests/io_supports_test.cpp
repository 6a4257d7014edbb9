// The support that varies along the line, as input: [zone.N], [field.N] and [track] supports_file
// (io/config/schema.cpp, io/profile_csv.hpp) parsed into model::Config, every refusal one line naming
// where, the key, the value and what is allowed; the command line's overrides; the printed
// configuration read back; `dati run --dry-run`'s lines on the zones, fields and table.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "io/config.hpp"
#include "io/profile_csv.hpp"
#include "io/run_validation.hpp"
#include "io_testing.hpp"

namespace dati::io {
namespace {

using model::SupportKey;
using testing::argument;
using testing::error_of;
using ::testing::HasSubstr;
using testing::parse;

using Values = std::vector<std::pair<SupportKey, double>>;

TEST(IoSupports, EveryZoneKeyIsReadInTheOrderGiven) {
  const model::Config c = parse(
      "[zone.2]\nstart = 20\nend = 30\nformation.damping = 3e4\n"
      "[zone.1]\nstart = 5\nend = 15.5\nramp_in = 1\nramp_out = 2.5\n"
      "ballast.stiffness = 2.8e8\npad.stiffness = 9.6e8\npad.damping = 1e4\nsleeper.mass = 150\n"
      "ballast.mass = 400\nballast.damping = 5e4\nballast.shear_stiffness = 7e7\nballast.shear_damping = "
      "8e4\n"
      "formation.stiffness = 1e8\nformation.damping = 9e4\n");
  ASSERT_EQ(c.zones.size(), 2u);
  const model::ZoneParams& z = c.zones[0];
  EXPECT_EQ(z.name, "zone.1");
  EXPECT_EQ(z.start, 5.0);
  EXPECT_EQ(z.end, 15.5);
  EXPECT_EQ(z.ramp_in, 1.0);
  EXPECT_EQ(z.ramp_out, 2.5);
  EXPECT_EQ(z.values, (Values{{SupportKey::BallastStiffness, 2.8e8},
                              {SupportKey::PadStiffness, 9.6e8},
                              {SupportKey::PadDamping, 1e4},
                              {SupportKey::SleeperMass, 150},
                              {SupportKey::BallastMass, 400},
                              {SupportKey::BallastDamping, 5e4},
                              {SupportKey::BallastShearStiffness, 7e7},
                              {SupportKey::BallastShearDamping, 8e4},
                              {SupportKey::FormationStiffness, 1e8},
                              {SupportKey::FormationDamping, 9e4}}));
  EXPECT_EQ(c.zones[1].name, "zone.2");
  EXPECT_EQ(c.zones[1].values, (Values{{SupportKey::FormationDamping, 3e4}}));
  EXPECT_EQ(c.zones[1].ramp_in, 0.0);
  EXPECT_EQ(c.zones[1].ramp_out, 0.0);
  // `ramp` sets both ends; an empty support key leaves the key alone.
  const model::Config ramped = parse("[zone.1]\nstart = 5\nend = 15\nramp = 2\npad.stiffness =\n");
  EXPECT_EQ(ramped.zones[0].ramp_in, 2.0);
  EXPECT_EQ(ramped.zones[0].ramp_out, 2.0);
  EXPECT_TRUE(ramped.zones[0].values.empty());
}

TEST(IoSupports, EveryFieldKeyIsReadAndTheDefaultsAreTheModels) {
  const model::Config c = parse(
      "[field.1]\nkey = pad.damping\ndistribution = normal\nmean = 2e4\ncov = 0.3\n"
      "correlation_length = 1.5\nseed = 42\nstart = 3\nend = 40\n[field.2]\nkey = ballast.stiffness\n");
  ASSERT_EQ(c.fields.size(), 2u);
  const model::SupportFieldParams& f = c.fields[0];
  EXPECT_EQ(f.name, "field.1");
  EXPECT_EQ(f.key, SupportKey::PadDamping);
  EXPECT_EQ(f.distribution, model::FieldDistribution::Normal);
  EXPECT_EQ(f.mean, 2e4);
  EXPECT_EQ(f.cov, 0.3);
  EXPECT_EQ(f.correlation_length, 1.5);
  EXPECT_EQ(f.seed, 42);
  EXPECT_EQ(f.start, 3.0);
  EXPECT_EQ(f.end, 40.0);
  const model::SupportFieldParams defaults;
  EXPECT_EQ(c.fields[1].name, "field.2");
  EXPECT_EQ(c.fields[1].distribution, defaults.distribution);
  EXPECT_FALSE(c.fields[1].mean);
  EXPECT_EQ(c.fields[1].cov, defaults.cov);
  EXPECT_EQ(c.fields[1].seed, defaults.seed);
  EXPECT_FALSE(c.fields[1].start);
  EXPECT_FALSE(c.fields[1].end);
}

TEST(IoSupports, TheCommandLineSetsAndOverridesZonesAndFields) {
  const model::Config c =
      parse("[zone.1]\nstart = 5\nend = 15\npad.stiffness = 9.6e8\n[field.1]\nseed = 3\n",
            {argument("zone.1.pad.stiffness", "5e8"), argument("zone.1.ballast.mass", "300"),
             argument("zone.2.start", "20"), argument("zone.2.end", "30"),
             argument("zone.2.ballast.mass", "900"), argument("field.1.seed", "8")});
  ASSERT_EQ(c.zones.size(), 2u);
  EXPECT_EQ(c.zones[0].values, (Values{{SupportKey::PadStiffness, 5e8}, {SupportKey::BallastMass, 300}}));
  EXPECT_EQ(c.zones[1].start, 20.0);
  EXPECT_EQ(c.zones[1].values, (Values{{SupportKey::BallastMass, 900}}));
  EXPECT_EQ(c.fields[0].seed, 8);
  // An empty value on the command line takes the key out of the zone.
  const model::Config removed =
      parse("[zone.1]\nstart = 5\nend = 15\npad.stiffness = 9.6e8\nballast.mass = 1\n",
            {argument("zone.1.pad.stiffness", "")});
  EXPECT_EQ(removed.zones[0].values, (Values{{SupportKey::BallastMass, 1}}));
}

TEST(IoSupports, TheRealCommandLineTakesZoneAndFieldKeys) {
  testing::TempDir dir;
  const auto r = testing::run_dati({"run", "--print-config", "--zone.1.start=5", "--zone.1.end=9",
                                    "--zone.1.ballast.stiffness=1e8", "--field.3.key=formation.stiffness"},
                                   dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("[zone.1]\nstart = 5 "));
  EXPECT_THAT(r.out, HasSubstr("\nballast.stiffness = 1e+08 "));
  EXPECT_THAT(r.out, HasSubstr("[field.3]\nkey = formation.stiffness "));
  const auto bad = testing::run_dati(
      {"run", "--dry-run", "--zone.1.start=5", "--zone.1.end=9", "--zone.1.ballast.stifness=1e8"}, dir);
  EXPECT_EQ(bad.status, 2);
  EXPECT_THAT(bad.err, HasSubstr("zone.1.ballast.stifness"));
  EXPECT_EQ(testing::line_count(bad.err), 1u) << bad.err;
}

TEST(IoSupports, ThePrintedConfigurationReadsBackExactly) {
  testing::TempDir dir;
  testing::write_file(dir.file("supports.csv"), "sleeper, ballast.damping\n3, 1e4\n7, 2e4\n");
  const std::string ini = dir.file("case.ini");
  const std::string text =
      "[track]\nsupports_file = supports.csv\n"
      "[zone.1]\nstart = 5\nend = 15\nramp = 1.25\nsleeper.mass = 250\npad.stiffness = 9.6e8\n"
      "[zone.3]\nstart = 15\nend = 25\nramp_in = 0.1\npad.stiffness = 1e8\n"
      "[field.1]\nkey = ballast.stiffness\nmean = 8e7\ncov = 0.25\nseed = 11\nend = 30\n"
      "[field.2]\nkey = formation.damping\ndistribution = normal\ncov = 0.01\n";
  const model::Config first = validate_input({ini, text})->config;
  const std::string printed = format_config(first);
  EXPECT_THAT(printed, HasSubstr("supports_file = " + dir.file("supports.csv")));
  EXPECT_THAT(printed, HasSubstr("ramp_in = 1.25"));
  EXPECT_THAT(printed, ::testing::Not(HasSubstr("ramp =")));
  EXPECT_THAT(printed, ::testing::Not(HasSubstr("ballast.mass =")));  // only the keys a zone sets
  // From anywhere: the supports file's path is absolute.
  const model::Config second = validate_input({"elsewhere/printed.ini", printed})->config;
  testing::expect_same_config(first, second);
  ASSERT_TRUE(second.support_table);
  EXPECT_TRUE(second.support_table->by_sleeper);
  EXPECT_EQ(second.support_table->position, (std::vector<double>{3, 7}));
}

TEST(IoSupportErrors, ZoneValuesAndBoundsNameTheKeyAndValue) {
  const std::string zone = "[zone.1]\nstart = 5\nend = 15\n";
  EXPECT_EQ(error_of("[zone.1]\nstart = -1\nend = 15\n"),
            "case.ini:2: zone.1.start = -1: out of range; expected a real number >= 0 (m)");
  EXPECT_EQ(error_of("[zone.1]\nstart = 15\nend = 15\n"),
            "case.ini:3: zone.1.end = 15: expected > zone.1.start = 15 (m)");
  EXPECT_EQ(error_of("[zone.1]\nstart = 15\n"), "case.ini: zone.1.end = 0: expected > zone.1.start = 15 (m)");
  EXPECT_EQ(
      error_of(zone + "pad.stiffness = -1\n"),
      "case.ini:4: zone.1.pad.stiffness = -1: out of range; expected empty (not set) | a real number >= 0 "
      "(N/m)");
  EXPECT_EQ(error_of(zone + "ballast.damping = inf\n"),
            "case.ini:4: zone.1.ballast.damping = inf: not a real number; expected empty (not set) | a real "
            "number >= 0 (N s/m)");
  EXPECT_EQ(
      error_of(zone + "sleeper_spacing = 0\n"),
      "case.ini:4: zone.1.sleeper_spacing = 0: out of range; expected empty (not set) | a real number > 0 "
      "(m)");
  EXPECT_EQ(error_of(zone + "ramp_in = -0.5\n"),
            "case.ini:4: zone.1.ramp_in = -0.5: out of range; expected a real number >= 0 (m)");
  // Ramps: both or one, within the zone.
  EXPECT_EQ(
      error_of(zone + "ramp = 1\nramp_out = 2\n"),
      "case.ini:4: zone.1.ramp = 1: given with zone.1.ramp_out (at case.ini:5); expected ramp (both ends) "
      "or ramp_in / ramp_out");
  EXPECT_EQ(
      error_of(zone + "ramp = 6\n"),
      "case.ini:4: zone.1.ramp = 6: ramp_in + ramp_out = 12 is longer than the zone (10 m from start 5 to "
      "end 15); expected ramp_in + ramp_out <= end - start (m)");
  EXPECT_EQ(
      error_of(zone + "ramp_in = 4\nramp_out = 7\n"),
      "case.ini:5: zone.1.ramp_out = 7: ramp_in + ramp_out = 11 is longer than the zone (10 m from start 5 "
      "to end 15); expected ramp_in + ramp_out <= end - start (m)");
  // An unknown key: the usual suggestion, or the keys of the section.
  EXPECT_EQ(error_of(zone + "pad.stifness = 1e8\n"),
            "case.ini:4: zone.1.pad.stifness = 1e8: unknown key; did you mean zone.1.pad.stiffness?");
  EXPECT_THAT(
      error_of(zone + "wheel.mass = 1\n"),
      HasSubstr("case.ini:4: zone.1.wheel.mass = 1: unknown key; [zone.1] has start, end, ramp, ramp_in, "
                "ramp_out, pad.stiffness, pad.damping, sleeper.mass, ballast.mass, ballast.stiffness, "
                "ballast.damping, ballast.shear_stiffness, ballast.shear_damping, formation.stiffness, "
                "formation.damping, sleeper_spacing"));
  EXPECT_THAT(error_of("[zone]\nstart = 1\n"),
              HasSubstr("unknown section [zone]; zone sections are [zone.N], N an integer >= 1"));
  // The command line's refusals say so.
  EXPECT_EQ(
      error_of(zone, {argument("zone.1.pad.damping", "x")}),
      "command line: zone.1.pad.damping = x: not a real number; expected empty (not set) | a real number "
      ">= 0 (N s/m)");
}

TEST(IoSupportErrors, WhatTheModelRefusesIsMappedToTheLineOfItsKey) {
  // Overlapping zones that set the same key: the later one's key, where it was set.
  EXPECT_EQ(
      error_of("[zone.1]\nstart = 5\nend = 15\npad.stiffness = 1e8\n"
               "[zone.2]\nstart = 10\nend = 20\npad.stiffness = 2e8\n"),
      "case.ini:8: zone.2.pad.stiffness = 2e8: zones zone.1 (5 to 15 m) and zone.2 (10 to 20 m) overlap and "
      "both set pad.stiffness; make them adjacent or set the key in one of them");
  // Touching zones, and overlapping zones on different keys, are fine.
  EXPECT_NO_THROW(
      parse("[zone.1]\nstart = 5\nend = 15\npad.stiffness = 1e8\n"
            "[zone.2]\nstart = 15\nend = 20\npad.stiffness = 2e8\n"
            "[zone.3]\nstart = 10\nend = 20\nballast.mass = 300\n"));
  // A zone beyond the track (100 sleepers, 0.55 m: the track ends at 54.45 m).
  EXPECT_THAT(error_of("[zone.1]\nstart = 60\nend = 70\npad.stiffness = 1e8\n"),
              HasSubstr("case.ini:2: zone.1.start = 60: a zone needs start < end"));
  // A field that covers no sleeper, a field on a key whose uniform value is 0.
  EXPECT_THAT(error_of("[field.1]\nstart = 100\nend = 200\n"),
              HasSubstr("case.ini:2: field.1.start = 100: the field covers no sleeper"));
  EXPECT_THAT(error_of("[pad]\ndamping = 0\n[field.1]\nkey = pad.damping\n"),
              HasSubstr("case.ini:4: field.1.key = pad.damping: the field multiplies"));
}

TEST(IoSupportErrors, FieldValuesNameTheKeyAndValue) {
  EXPECT_EQ(
      error_of("[field.1]\nkey = ballast.stifness\n"),
      "case.ini:2: field.1.key = ballast.stifness: unknown word; expected one of pad.stiffness | pad.damping "
      "| sleeper.mass | ballast.mass | ballast.stiffness | ballast.damping | ballast.shear_stiffness | "
      "ballast.shear_damping | formation.stiffness | formation.damping");
  EXPECT_THAT(
      error_of("[field.1]\nkey = sleeper_spacing\n"),
      HasSubstr("case.ini:2: field.1.key = sleeper_spacing: the spacing varies in [zone.N] only; expected "
                "one of pad.stiffness | "));
  EXPECT_EQ(error_of("[field.1]\ndistribution = uniform\n"),
            "case.ini:2: field.1.distribution = uniform: unknown word; expected one of lognormal | normal");
  EXPECT_EQ(error_of("[field.1]\nmean = 0\n"),
            "case.ini:2: field.1.mean = 0: out of range; expected empty (not set) | a real number > 0");
  EXPECT_EQ(error_of("[field.1]\ncov = -0.1\n"),
            "case.ini:2: field.1.cov = -0.1: out of range; expected a real number >= 0");
  EXPECT_EQ(error_of("[field.1]\ncorrelation_length = 0\n"),
            "case.ini:2: field.1.correlation_length = 0: out of range; expected a real number > 0 (m)");
  EXPECT_EQ(error_of("[field.1]\nseed = -1\n"),
            "case.ini:2: field.1.seed = -1: out of range; expected an integer >= 0");
  EXPECT_EQ(error_of("[field.1]\nseed = 1.5\n"),
            "case.ini:2: field.1.seed = 1.5: not an integer; expected an integer >= 0");
  EXPECT_EQ(
      error_of("[field.1]\nstart = -2\n"),
      "case.ini:2: field.1.start = -2: out of range; expected empty (not set) | a real number >= 0 (m)");
  EXPECT_EQ(error_of("[field.1]\nstart = 20\nend = 10\n"),
            "case.ini:3: field.1.end = 10: expected > field.1.start = 20 (m)");
  EXPECT_THAT(
      error_of("[field.1]\ncolour = red\n"),
      HasSubstr("case.ini:2: field.1.colour = red: unknown key; [field.1] has key, distribution, mean"));
}

TEST(IoSupports, ATableAtXOrAtSleepersWithTheCsvHygieneOfProfiles) {
  std::istringstream by_x(
      "\xEF\xBB\xBFx, pad.stiffness ,ballast.stiffness  # header\r\n# a comment\n\n0, 1e8, 7e7\r\n"
      "  2.5 ,+2e8,8e7 # row\n10,3e8,0\n");
  const model::SupportTableParams x = parse_support_csv(by_x, "s.csv", 100);
  EXPECT_EQ(x.file, "s.csv");
  EXPECT_FALSE(x.by_sleeper);
  EXPECT_EQ(x.position, (std::vector<double>{0, 2.5, 10}));
  ASSERT_EQ(x.columns.size(), 2u);
  EXPECT_EQ(x.columns[0].first, SupportKey::PadStiffness);
  EXPECT_EQ(x.columns[0].second, (std::vector<double>{1e8, 2e8, 3e8}));
  EXPECT_EQ(x.columns[1].first, SupportKey::BallastStiffness);
  EXPECT_EQ(x.columns[1].second, (std::vector<double>{7e7, 8e7, 0}));
  std::istringstream by_sleeper("sleeper,formation.damping\n0,1\n99,2\n");
  const model::SupportTableParams s = parse_support_csv(by_sleeper, "s.csv", 100);
  EXPECT_TRUE(s.by_sleeper);
  EXPECT_EQ(s.position, (std::vector<double>{0, 99}));
  EXPECT_EQ(s.columns[0].first, SupportKey::FormationDamping);
}

TEST(IoSupportErrors, TableErrorsNameTheFileAndLine) {
  const auto csv_error = [](const std::string& text) {
    std::istringstream in(text);
    try {
      parse_support_csv(in, "s.csv", 100);
    } catch (const ConfigError& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
      return message;
    }
    ADD_FAILURE() << "accepted: " << text;
    return std::string();
  };
  EXPECT_EQ(
      csv_error("position,pad.stiffness\n0,1\n"),
      "s.csv:1: 'position,pad.stiffness': the first column is 'position'; expected a header line: x (m) or "
      "sleeper (index from 0), then support keys");
  EXPECT_EQ(
      csv_error("0,1\n"),
      "s.csv:1: '0,1': the first column is '0'; expected a header line: x (m) or sleeper (index from 0), "
      "then support keys");
  EXPECT_THAT(csv_error("x\n0\n"),
              HasSubstr("s.csv:1: 'x': no support key in the header; expected one or more of "
                        "pad.stiffness, pad.damping, "));
  EXPECT_THAT(
      csv_error("x,pad.stifness\n0,1\n"),
      HasSubstr("s.csv:1: 'x,pad.stifness': column 2 'pad.stifness' is no support key; expected "
                "pad.stiffness, pad.damping, sleeper.mass, ballast.mass, ballast.stiffness, ballast.damping, "
                "ballast.shear_stiffness, ballast.shear_damping, formation.stiffness, formation.damping"));
  EXPECT_THAT(
      csv_error("x,sleeper_spacing\n0,1\n"),
      HasSubstr("s.csv:1: 'x,sleeper_spacing': column 2 is sleeper_spacing; the spacing varies in [zone.N] "
                "only"));
  EXPECT_EQ(
      csv_error("x,pad.damping,pad.damping\n0,1,1\n"),
      "s.csv:1: 'x,pad.damping,pad.damping': column pad.damping is given twice; expected each key once");
  EXPECT_EQ(csv_error("x,pad.damping\n0,1\n1\n"),
            "s.csv:3: '1': 1 column; expected 2 (as the header), every value a real number");
  EXPECT_EQ(csv_error("x,pad.damping\n0,1\n1,2,3\n"),
            "s.csv:3: '1,2,3': 3 columns; expected 2 (as the header), every value a real number");
  EXPECT_EQ(csv_error("x,pad.damping\n0,1\n1,abc\n"),
            "s.csv:3: '1,abc': pad.damping = 'abc' is not a number; expected a real number >= 0");
  EXPECT_EQ(csv_error("x,pad.damping\n0,1\n1,\n"),
            "s.csv:3: '1,': pad.damping = '' is not a number; expected a real number >= 0");
  EXPECT_EQ(csv_error("x,pad.damping\n0,1\n1,-2\n"),
            "s.csv:3: '1,-2': pad.damping = -2; expected a finite real number >= 0 (N s/m)");
  EXPECT_EQ(csv_error("x,pad.damping\n0,1\n1,nan\n"),
            "s.csv:3: '1,nan': pad.damping = nan; expected a finite real number >= 0 (N s/m)");
  EXPECT_EQ(csv_error("x,pad.damping\ninf,1\n"), "s.csv:2: 'inf,1': x = 'inf' is not a finite number");
  EXPECT_EQ(
      csv_error("x,pad.damping\n0,1\n2,1\n1,1\n"),
      "s.csv:4: '1,1': x = 1 is not greater than x = 2 on line 3 (unsorted); x must increase strictly down "
      "the file");
  EXPECT_THAT(csv_error("x,pad.damping\n0,1\n0,1\n"), HasSubstr("(duplicate)"));
  EXPECT_EQ(csv_error("sleeper,pad.damping\n1.5,1\n"),
            "s.csv:2: '1.5,1': sleeper = 1.5; expected an integer index in [0, 99] (track.sleepers = 100)");
  EXPECT_EQ(csv_error("sleeper,pad.damping\n100,1\n"),
            "s.csv:2: '100,1': sleeper = 100; expected an integer index in [0, 99] (track.sleepers = 100)");
  EXPECT_EQ(csv_error("sleeper,pad.damping\n-1,1\n"),
            "s.csv:2: '-1,1': sleeper = -1; expected an integer index in [0, 99] (track.sleepers = 100)");
  EXPECT_THAT(csv_error("sleeper,pad.damping\n4,1\n3,1\n"),
              HasSubstr("s.csv:3: '3,1': sleeper = 3 is not greater than sleeper = 4 on line 2 (unsorted)"));
  EXPECT_EQ(csv_error("x,pad.damping\n# no rows\n"),
            "s.csv:2: end of file after the header; expected at least one row");
  EXPECT_EQ(csv_error("\n# nothing\n"),
            "s.csv: empty; expected a header line (x or sleeper, then support keys) and rows");
}

TEST(IoSupportErrors, TheSupportsFileIsTakenFromTheIniDirectoryAndItsErrorsNameBothLines) {
  testing::TempDir dir;
  const std::string ini = dir.file("case.ini");
  testing::write_file(dir.file("s.csv"), "x,ballast.stiffness\n0,7e7\n5,x\n");
  try {
    validate_input({ini, "[track]\n\nsupports_file = s.csv\n"});
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              ini + ":3: track.supports_file = s.csv: " + dir.file("s.csv") +
                  ":3: '5,x': ballast.stiffness = 'x' is not a number; expected a real "
                  "number >= 0");
  }
  // Sleeper indices against track.sleepers as set (here on the command line).
  testing::write_file(dir.file("s.csv"), "sleeper,ballast.stiffness\n0,7e7\n50,8e7\n");
  EXPECT_NO_THROW(validate_input({ini, "[track]\nsupports_file = s.csv\n"}));
  try {
    validate_input({ini, "[track]\nsupports_file = s.csv\n"}, {argument("track.sleepers", "40")});
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(std::string(e.what()),
                HasSubstr(":3: '50,8e7': sleeper = 50; expected an integer index in [0, 39] "
                          "(track.sleepers = 40)"));
  }
  std::filesystem::remove(dir.file("s.csv"));
  try {
    validate_input({ini, "[track]\nsupports_file = s.csv\n"});
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), ini + ":2: track.supports_file = s.csv: " + dir.file("s.csv") +
                                         ": cannot open the supports file: No such file or directory");
  }
}

TEST(IoSupports, TheDryRunPrintsEachZoneFieldAndTable) {
  testing::TempDir dir;
  testing::write_file(dir.file("s.csv"), "x,pad.damping,formation.stiffness\n0,1e4,1e8\n10,2e4,2e8\n");
  testing::write_file(dir.file("case.ini"),
                      "[track]\nsleepers = 1000\nsupports_file = s.csv\n"
                      "[zone.1]\nstart = 100\nend = 160\nramp = 10\npad.stiffness = 960e6\n"
                      "[zone.2]\nstart = 200\nend = 210\nballast.mass = 900\n"
                      "[field.1]\nkey = ballast.stiffness\ncov = 0.2\nseed = 7\nstart = 0\nend = 500\n"
                      "[field.2]\nkey = pad.damping\ndistribution = normal\nmean = 2e4\ncov = 0.1\n");
  const auto r = testing::run_dati({"run", "case.ini", "--dry-run"}, dir);
  ASSERT_EQ(r.status, 0) << r.err;
  // 0.55 m spacing: sleepers 182 (100.1 m) to 290 (159.5 m).
  EXPECT_THAT(r.out,
              HasSubstr("\nzone.1: 100 to 160 m, ramps 10 m / 10 m, sleepers 182 to 290: pad.stiffness = "
                        "9.6e+08 N/m\n"));
  // 200 / 0.55 -> sleeper 364 at 200.2 m, to 381 at 209.55 m.
  EXPECT_THAT(
      r.out,
      HasSubstr("\nzone.2: 200 to 210 m, ramps 0 m / 0 m, sleepers 364 to 381: ballast.mass = 900 kg\n"));
  EXPECT_THAT(r.out, HasSubstr("\nfield.1: ballast.stiffness lognormal, mean 7e+07 N/m, cov 0.2, correlation "
                               "length 3 m, seed 7, 0 to 500 m ("));
  EXPECT_THAT(r.out,
              HasSubstr("\nfield.2: pad.damping normal, mean 20000 N s/m, cov 0.1, correlation length 3 m, "
                        "seed 1, 0 to "));
  EXPECT_THAT(r.out, HasSubstr("\nsupports_file: " + dir.file("s.csv") +
                               ": 2 rows at x 0 to 10 m, columns pad.damping, formation.stiffness\n"));
  // Without any, no such line.
  const auto plain = testing::run_dati({"run", "--dry-run"}, dir);
  ASSERT_EQ(plain.status, 0) << plain.err;
  EXPECT_THAT(plain.out, ::testing::Not(HasSubstr("zone.")));
  EXPECT_THAT(plain.out, ::testing::Not(HasSubstr("supports_file")));
}

// A spacing that varies along the track is read and runs: the dry run names the zone's sleepers
// (the closer spacing puts more of them in the zone); a spacing <= 0 is refused at its line.
TEST(IoSupports, AVaryingSleeperSpacingRunsAndABadOneIsRefusedAtItsLine) {
  testing::TempDir dir;
  testing::write_file(dir.file("case.ini"), "[zone.1]\nstart = 5.5\nend = 15\nsleeper_spacing = 0.5\n");
  const auto r = testing::run_dati({"run", "case.ini", "--dry-run"}, dir);
  EXPECT_EQ(r.status, 0) << r.err;
  // Sleeper 10 at 5.5 m; then every 0.5 m to 15 m: sleepers 10 to 29.
  EXPECT_THAT(r.out,
              HasSubstr("zone.1: 5.5 to 15 m, ramps 0 m / 0 m, sleepers 10 to 29: sleeper_spacing = 0.5 m"));
  testing::write_file(dir.file("bad.ini"), "[zone.1]\nstart = 5\nend = 15\nsleeper_spacing = 0\n");
  const auto bad = testing::run_dati({"run", "bad.ini", "--dry-run"}, dir);
  EXPECT_EQ(bad.status, 2);
  EXPECT_THAT(bad.err, HasSubstr("bad.ini:4: zone.1.sleeper_spacing = 0"));
}

}  // namespace
// A run on a track whose spacing varies writes the positions and the spacing: h5py finds
// /track/sleeper_spacing = diff(x_sleeper) (the last sleeper's the bay before it), in m on the sleeper
// scale, and the rail nodes dividing each bay evenly.
TEST(IoSupports, ARunWithAVaryingSpacingWritesThePositionsAndTheSpacing) {
  if (std::system("/usr/bin/python3 -c 'import h5py, numpy' 2>/dev/null") != 0)
    GTEST_SKIP() << "no h5py for /usr/bin/python3";
  testing::TempDir dir;
  testing::write_file(
      dir.file("case.ini"),
      "[analysis]\ntype = static\n[zone.1]\nstart = 10\nend = 20\nramp = 2\nsleeper_spacing = "
      "0.4\n");
  const auto r = testing::run_dati({"run", "case.ini", "--output.file=s.h5", "--quiet"}, dir);
  ASSERT_EQ(r.status, 0) << r.err;
  testing::write_file(dir.file("check.py"), R"(import sys, h5py, numpy as np
with h5py.File(sys.argv[1], "r") as f:
    x = f["/track/x_sleeper"][()]
    rail = f["/track/x_rail"][()]
    s = f["/track/sleeper_spacing"]
    assert s.attrs["unit"] == "m" and s.attrs["key"] == "sleeper_spacing", dict(s.attrs)
    assert s.dims[0][0].name == "/track/x_sleeper"
    assert np.array_equal(x[:-1] + s[:-1], x[1:]) and s[-1] == s[-2]
    assert abs(s[:].min() - 0.4) < 1e-12 and abs(s[:].max() - 0.55) < 1e-12, (s[:].min(), s[:].max())
    assert ((s[:] > 0.4 + 1e-9) & (s[:] < 0.55 - 1e-9)).sum() >= 6, s[:]  # the ramps' bays
    assert np.allclose(rail[::2], x, rtol=0, atol=1e-12) and np.allclose(rail[1::2], 0.5 * (x[:-1] + x[1:]), rtol=0, atol=1e-12)
print("ok")
)");
  const std::string command = "/usr/bin/python3 " + testing::shell_quoted(dir.file("check.py")) + " " +
                              testing::shell_quoted(dir.file("s.h5")) + " > " +
                              testing::shell_quoted(dir.file("check.out")) + " 2>&1";
  EXPECT_EQ(std::system(command.c_str()), 0) << testing::read_file(dir.file("check.out"));
}

}  // namespace dati::io
