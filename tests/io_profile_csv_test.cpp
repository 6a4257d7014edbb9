// The measured-profile CSV reader (io/profile_csv.hpp): accepted syntax (optional header, comments,
// blanks, CRLF, signs and exponents) and every error, each naming source:line, the line's text and
// what was expected.
#include "io/profile_csv.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace dati::io {
namespace {

ProfileTable parse(const std::string& text) {
  std::istringstream in(text);
  return parse_profile_csv(in, "track.csv");
}

void expect_error(const std::string& text, const std::vector<std::string>& pieces) {
  try {
    parse(text);
    ADD_FAILURE() << "expected ConfigError for:\n" << text;
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    for (const std::string& piece : pieces) EXPECT_NE(what.find(piece), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
  }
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
  expect_error("0,0\n1," + std::string(100000, '9') + "z\n",
               {"track.csv:2: '1," + std::string(58, '9') + "... (100003 bytes)': r = '" +
                std::string(60, '9') + "... (100001 bytes)' is not a number"});
  expect_error(std::string("0,0\n1,\x00\x01\xff\n", 10),
               {"track.csv:2: '1,\\x00\\x01\\xff': r = '\\x00\\x01\\xff'"});
}

TEST(ProfileCsv, HeaderIsOptional) {
  const ProfileTable t = parse("1,2\n3,4\n");
  EXPECT_EQ(t.x, (std::vector<double>{1.0, 3.0}));
  EXPECT_EQ(t.r, (std::vector<double>{2.0, 4.0}));
}

TEST(ProfileCsv, ErrorsNameLineTextAndExpectation) {
  // A non-numeric field (one numeric, one not: not a header).
  expect_error("x,r\n0,0\n1.25,abc\n",
               {"track.csv:3: '1.25,abc': r = 'abc' is not a number", "expected x,r"});
  expect_error("O.5,1e-3\n1,0\n", {"track.csv:1: 'O.5,1e-3': x = 'O.5' is not a number"});
  // A second header-like line is no longer a header.
  expect_error("x,r\nx,r\n", {"track.csv:2: 'x,r': x = 'x' is not a number"});
  // Column count.
  expect_error("0,0\n1,0,5\n", {"track.csv:2: '1,0,5': 3 columns", "x,r"});
  expect_error("0,0\n1 0\n", {"track.csv:2: '1 0': 1 column"});
  // Unsorted and duplicate x, naming both lines.
  expect_error("0,0\n2,0\n1,0\n",
               {"track.csv:3: '1,0': x = 1 is not greater than x = 2 on line 2", "unsorted"});
  expect_error("0,0\n# c\n2,0\n2,1e-4\n", {"track.csv:4: '2,1e-4'", "x = 2", "on line 3", "duplicate"});
  // Non-finite values.
  expect_error("0,0\n1,inf\n", {"track.csv:2: '1,inf': r = inf is not finite"});
  expect_error("0,0\nnan,0\n", {"track.csv:2: 'nan,0': x = nan is not finite"});
  expect_error("0,0\n1,+-2\n", {"r = '+-2' is not a number"});
  // Too few rows, with the line reached.
  expect_error("x,r\n0.5,1e-4\n", {"track.csv:2: end of file after 1 data row", "at least 2"});
  expect_error("# nothing\n", {"track.csv:1: end of file after 0 data rows"});
  expect_error("", {"track.csv: empty", "at least 2"});
}

TEST(ProfileCsv, ReadsAFileAndNamesAMissingOne) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() / "dati_io_profile_csv_test.csv";
  {
    std::ofstream out(path);
    out << "x,r\n0,0\n0.1,2e-5\n0.2,0\n";
  }
  const ProfileTable t = read_profile_csv(path.string());
  EXPECT_EQ(t.x.size(), 3u);
  EXPECT_EQ(t.r[1], 2e-5);
  std::filesystem::remove(path);
  try {
    read_profile_csv(path.string());
    ADD_FAILURE() << "expected ConfigError";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
    EXPECT_NE(what.find("cannot open"), std::string::npos) << what;
    EXPECT_NE(what.find("No such file"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace dati::io
