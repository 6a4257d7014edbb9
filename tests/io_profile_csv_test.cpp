// The measured-profile CSV reader (io/profile_csv.hpp): accepted syntax (optional header, comments,
// blanks, CRLF, signs and exponents) and every error, each naming source:line, the line's text and
// what was expected.
#include "io/profile_csv.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "testing_support.hpp"

namespace dati::io {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::ThrowsMessage;

ProfileTable parse(const std::string& text) {
  std::istringstream in(text);
  return parse_profile_csv(in, "track.csv");
}

TEST(ProfileCsv, ReadsPointsWithHeaderCommentsAndBlanks) {
  const ProfileTable t = parse(
      "# measured at km 12.3, r in m (> 0 a dip)\n"
      "x , r\n"
      "\n"
      "0.0, 0\n"
      "  0.5 ,1.5e-4   # after the weld\n"
      "1,-2E-4\r\n"
      "+1.5,+0.0\n");
  EXPECT_EQ(t.x, (std::vector<double>{0.0, 0.5, 1.0, 1.5}));
  EXPECT_EQ(t.r, (std::vector<double>{0.0, 1.5e-4, -2e-4, 0.0}));
}

TEST(ProfileCsv, AByteOrderMarkIsSkipped) {
  const ProfileTable t = parse(
      "\xEF\xBB\xBF"
      "1,2\n3,4\n");
  EXPECT_EQ(t.x, (std::vector<double>{1.0, 3.0}));
  EXPECT_EQ(parse("\xEF\xBB\xBFx,r\r\n1,2\r\n3,4\r\n").r, (std::vector<double>{2.0, 4.0}));
}

TEST(ProfileCsv, LongAndBinaryTextIsCutAndEscapedInMessages) {
  EXPECT_THAT([&] { parse("0,0\n1," + std::string(100000, '9') + "z\n"); },
              ThrowsMessage<ConfigError>(
                  AllOf(HasSubstr("track.csv:2: '1," + std::string(58, '9') + "... (100003 bytes)': r = '" +
                                  std::string(60, '9') + "... (100001 bytes)' is not a number"),
                        Not(HasSubstr("\n")))));
  EXPECT_THAT(
      [&] { parse(std::string("0,0\n1,\x00\x01\xff\n", 10)); },
      ThrowsMessage<ConfigError>(
          AllOf(HasSubstr("track.csv:2: '1,\\x00\\x01\\xff': r = '\\x00\\x01\\xff'"), Not(HasSubstr("\n")))));
}

TEST(ProfileCsv, HeaderIsOptional) {
  const ProfileTable t = parse("1,2\n3,4\n");
  EXPECT_EQ(t.x, (std::vector<double>{1.0, 3.0}));
  EXPECT_EQ(t.r, (std::vector<double>{2.0, 4.0}));
}

TEST(ProfileCsv, ErrorsNameLineTextAndExpectation) {
  // A non-numeric field (one numeric, one not: not a header).
  EXPECT_THAT(
      [&] { parse("x,r\n0,0\n1.25,abc\n"); },
      ThrowsMessage<ConfigError>(AllOf(HasSubstr("track.csv:3: '1.25,abc': r = 'abc' is not a number"),
                                       HasSubstr("expected x,r"), Not(HasSubstr("\n")))));
  EXPECT_THAT([&] { parse("O.5,1e-3\n1,0\n"); },
              ThrowsMessage<ConfigError>(AllOf(
                  HasSubstr("track.csv:1: 'O.5,1e-3': x = 'O.5' is not a number"), Not(HasSubstr("\n")))));
  // A second header-like line is no longer a header.
  EXPECT_THAT([&] { parse("x,r\nx,r\n"); },
              ThrowsMessage<ConfigError>(
                  AllOf(HasSubstr("track.csv:2: 'x,r': x = 'x' is not a number"), Not(HasSubstr("\n")))));
  // Column count.
  EXPECT_THAT([&] { parse("0,0\n1,0,5\n"); },
              ThrowsMessage<ConfigError>(AllOf(HasSubstr("track.csv:2: '1,0,5': 3 columns"), HasSubstr("x,r"),
                                               Not(HasSubstr("\n")))));
  EXPECT_THAT(
      [&] { parse("0,0\n1 0\n"); },
      ThrowsMessage<ConfigError>(AllOf(HasSubstr("track.csv:2: '1 0': 1 column"), Not(HasSubstr("\n")))));
  // Unsorted and duplicate x, naming both lines.
  EXPECT_THAT([&] { parse("0,0\n2,0\n1,0\n"); },
              ThrowsMessage<ConfigError>(
                  AllOf(HasSubstr("track.csv:3: '1,0': x = 1 is not greater than x = 2 on line 2"),
                        HasSubstr("unsorted"), Not(HasSubstr("\n")))));
  EXPECT_THAT([&] { parse("0,0\n# c\n2,0\n2,1e-4\n"); },
              ThrowsMessage<ConfigError>(AllOf(HasSubstr("track.csv:4: '2,1e-4'"), HasSubstr("x = 2"),
                                               HasSubstr("on line 3"), HasSubstr("duplicate"),
                                               Not(HasSubstr("\n")))));
  // Non-finite values.
  EXPECT_THAT([&] { parse("0,0\n1,inf\n"); },
              ThrowsMessage<ConfigError>(
                  AllOf(HasSubstr("track.csv:2: '1,inf': r = inf is not finite"), Not(HasSubstr("\n")))));
  EXPECT_THAT([&] { parse("0,0\nnan,0\n"); },
              ThrowsMessage<ConfigError>(
                  AllOf(HasSubstr("track.csv:2: 'nan,0': x = nan is not finite"), Not(HasSubstr("\n")))));
  EXPECT_THAT(
      [&] { parse("0,0\n1,+-2\n"); },
      ThrowsMessage<ConfigError>(AllOf(HasSubstr("r = '+-2' is not a number"), Not(HasSubstr("\n")))));
  // Too few rows, with the line reached.
  EXPECT_THAT([&] { parse("x,r\n0.5,1e-4\n"); },
              ThrowsMessage<ConfigError>(AllOf(HasSubstr("track.csv:2: end of file after 1 data row"),
                                               HasSubstr("at least 2"), Not(HasSubstr("\n")))));
  EXPECT_THAT([&] { parse("# nothing\n"); },
              ThrowsMessage<ConfigError>(
                  AllOf(HasSubstr("track.csv:1: end of file after 0 data rows"), Not(HasSubstr("\n")))));
  EXPECT_THAT([&] { parse(""); },
              ThrowsMessage<ConfigError>(
                  AllOf(HasSubstr("track.csv: empty"), HasSubstr("at least 2"), Not(HasSubstr("\n")))));
}

TEST(ProfileCsv, ReadsAFileAndNamesAMissingOne) {
  const test_support::TempDir dir("dati-io-profile-csv-test");
  const std::filesystem::path path = dir.path() / "profile.csv";
  test_support::write_file(path.string(), "x,r\n0,0\n0.1,2e-5\n0.2,0\n");
  const ProfileTable t = read_profile_csv(path.string());
  EXPECT_EQ(t.x.size(), 3u);
  EXPECT_EQ(t.r[1], 2e-5);
  std::filesystem::remove(path);
  EXPECT_THAT([&] { read_profile_csv(path.string()); },
              ThrowsMessage<ConfigError>(
                  AllOf(HasSubstr(path.string()), HasSubstr("cannot open"), HasSubstr("No such file"))));
}

}  // namespace
}  // namespace dati::io
