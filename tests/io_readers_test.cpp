// The result readers (`dati info`, `dati report`, `dati compare`) on damaged and foreign files:
// never a crash; exit 4 (I/O failure) for a damaged HDF5 file, exit 2 for a file that is no dati
// result at all (not HDF5, or HDF5 without /h5md/creator name "dati"); always one line naming the
// file (docs/results-format.md, "Reading damaged or foreign files"). The real dati executable runs
// as a child, so that a crash fails the test (status -1) instead of ending it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "io/cli.hpp"
#include "io/hdf5_file.hpp"
#include "io_testing.hpp"

namespace dati::io {
namespace {

using testing::CommandResult;
using ::testing::HasSubstr;
using testing::line_count;
using testing::run_dati;
using testing::TempDir;

/// A small finished dynamic run (50 recorded steps), written by dati in `dir` as `name`.
void write_result(const TempDir& dir, const std::string& name, bool static_analysis = false) {
  std::vector<std::string> arguments{"run", "--track.sleepers=50", "--quiet", "--output.file=" + name};
  if (static_analysis) {
    arguments.push_back("--analysis.type=static");
  } else {
    arguments.push_back("--time.duration=0.005");
  }
  const CommandResult run = run_dati(arguments, dir);
  ASSERT_EQ(run.status, 0) << run.err;
}

/// info, report and compare (against itself) each exit with `status` and one line on stderr naming
/// the file and containing `expected`.
void expect_refused(const TempDir& dir, const std::string& name, int status, const std::string& expected) {
  const std::vector<std::vector<std::string>> commands{
      {"info", name}, {"report", name}, {"compare", name, name}};
  for (const auto& command : commands) {
    const CommandResult result = run_dati(command, dir);
    EXPECT_EQ(result.status, status) << command.front() << " " << name << ": " << result.err;
    EXPECT_EQ(line_count(result.err), 1u) << command.front() << ": " << result.err;
    EXPECT_THAT(result.err, HasSubstr(name)) << command.front();
    EXPECT_THAT(result.err, HasSubstr(expected)) << command.front();
    EXPECT_EQ(result.out, "") << command.front();
  }
}

/// Replaces /run@status by an array of 64 strings "completed" (fixed length 16, or variable).
void status_as_string_array(const std::string& path, bool variable) {
  h5::Handle file = h5::open_file(path, true);
  h5::Handle run = h5::open_group(file.get(), "/run");
  h5::check(H5Adelete(run.get(), "status"), "delete status");
  h5::Handle type(H5Tcopy(H5T_C_S1), "copy a type");
  h5::check(H5Tset_size(type.get(), variable ? H5T_VARIABLE : 16), "size a type");
  const hsize_t count = 64;
  h5::Handle space(H5Screate_simple(1, &count, nullptr), "create a dataspace");
  h5::Handle status(H5Acreate2(run.get(), "status", type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                    "create");
  if (variable) {
    std::vector<const char*> values(count, "completed");
    h5::check(H5Awrite(status.get(), type.get(), values.data()), "write status");
  } else {
    std::vector<char> values(count * 16, '\0');
    for (hsize_t i = 0; i < count; ++i)
      std::copy_n("completed", 9, values.begin() + static_cast<long>(i * 16));
    h5::check(H5Awrite(status.get(), type.get(), values.data()), "write status");
  }
}

/// Flips (xor 0xff) the 16 bytes at `offset`.
void flip_16_bytes(const std::string& path, std::size_t offset) {
  std::string bytes = testing::read_file(path);
  ASSERT_LE(offset + 16, bytes.size());
  for (std::size_t i = 0; i < 16; ++i) bytes[offset + i] = static_cast<char>(bytes[offset + i] ^ 0xff);
  testing::write_file(path, bytes);
}

/// Replaces dataset `name` by one of type `type` and dimensions `dims` (chunked when `chunked`,
/// never written: it reads as fill values).
void replace_dataset(const std::string& path, const std::string& name, hid_t type,
                     const std::vector<hsize_t>& dims, bool chunked = false) {
  h5::Handle file = h5::open_file(path, true);
  h5::check(H5Ldelete(file.get(), name.c_str(), H5P_DEFAULT), "delete " + name);
  h5::Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                   "create a dataspace");
  h5::Handle plist(H5Pcreate(H5P_DATASET_CREATE), "create a property list");
  if (chunked) {
    const std::vector<hsize_t> chunk(dims.size(), 1024);
    h5::check(H5Pset_chunk(plist.get(), static_cast<int>(chunk.size()), chunk.data()), "chunk");
  }
  h5::Handle dataset(
      H5Dcreate2(file.get(), name.c_str(), type, space.get(), H5P_DEFAULT, plist.get(), H5P_DEFAULT),
      "create " + name);
  const std::uint64_t count = h5::element_count(dims);
  if (!chunked && count > 0) {
    const std::vector<std::int64_t> values(count, 1);  // as int64 or converted to double
    h5::check(H5Dwrite(dataset.get(), H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
              "write");
  }
}

TEST(IoReaders, StatusAsAnArrayOfFixedLengthStringsIsOneLineExit4) {
  TempDir dir;
  write_result(dir, "r.h5");
  status_as_string_array(dir.file("r.h5"), false);
  expect_refused(dir, "r.h5", kExitIoFailure, "attribute status in r.h5 holds 64 values, expected one");
}

TEST(IoReaders, StatusAsAnArrayOfVariableLengthStringsIsOneLineExit4) {
  TempDir dir;
  write_result(dir, "r.h5");
  status_as_string_array(dir.file("r.h5"), true);
  expect_refused(dir, "r.h5", kExitIoFailure, "attribute status in r.h5 holds 64 values, expected one");
}

TEST(IoReaders, SixteenFlippedBytesInTheGlobalHeapAreOneLineExit4) {
  // The variable-length strings live in the first global heap collection (signature "GCOL"); its
  // object headers carry no checksum. 24 bytes in: the size of the first string ("dati", the
  // creator's name); 120 bytes in: the size of the fifth (the git commit). Either, flipped, made
  // HDF5 1.10.8 copy beyond its buffers (compare, info: SIGSEGV).
  for (const std::size_t into_heap : {std::size_t{24}, std::size_t{120}}) {
    TempDir dir;
    write_result(dir, "r.h5");
    const std::size_t heap = testing::read_file(dir.file("r.h5")).find("GCOL");
    ASSERT_NE(heap, std::string::npos);
    flip_16_bytes(dir.file("r.h5"), heap + into_heap);
    expect_refused(dir, "r.h5", kExitIoFailure, "damaged global heap");
  }
}

TEST(IoReaders, SixteenFlippedBytesInAnObjectHeaderFailTheirChecksum) {
  TempDir dir;
  write_result(dir, "r.h5");
  const std::string bytes = testing::read_file(dir.file("r.h5"));
  // The second version-2 object header: the root group's first member.
  const std::size_t header = bytes.find("OHDR", bytes.find("OHDR") + 4);
  ASSERT_NE(header, std::string::npos);
  flip_16_bytes(dir.file("r.h5"), header + 8);
  expect_refused(dir, "r.h5", kExitIoFailure, "r.h5");
}

TEST(IoReaders, AnEmptyFileIsNotADatiResultExit2) {
  TempDir dir;
  testing::write_file(dir.file("empty.h5"), "");
  expect_refused(dir, "empty.h5", kExitInputError,
                 "not a dati result file: not an HDF5 file (no HDF5 signature: empty)");
}

TEST(IoReaders, ATextFileIsNotADatiResultExit2) {
  TempDir dir;
  testing::write_file(dir.file("notes.h5"), "[track]\nsleepers = 50\n");
  expect_refused(dir, "notes.h5", kExitInputError, "not a dati result file: not an HDF5 file");
}

TEST(IoReaders, ATruncatedResultFileIsOneLineExit4) {
  for (const std::uintmax_t keep : {std::uintmax_t{3000}, std::uintmax_t{40000}}) {
    TempDir dir;
    write_result(dir, "r.h5");
    std::filesystem::resize_file(dir.file("r.h5"), keep);
    expect_refused(dir, "r.h5", kExitIoFailure, "r.h5");
  }
}

TEST(IoReaders, AnotherProgramsHdf5FileIsNotADatiResultExit2) {
  TempDir dir;
  {
    h5::Handle file = h5::create_file(dir.file("other.h5"));
    h5::write_vector(file.get(), "x", std::vector<double>{1.0, 2.0}, "m");
  }
  expect_refused(dir, "other.h5", kExitInputError,
                 "not a dati result file: an HDF5 file without /h5md/creator");
  {
    h5::Handle file = h5::create_file(dir.file("h5md.h5"));
    h5::Handle h5md = h5::create_group(file.get(), "h5md");
    h5::Handle creator = h5::create_group(h5md.get(), "creator");
    h5::set_attribute(creator.get(), "name", "another simulator");
  }
  expect_refused(dir, "h5md.h5", kExitInputError, "written by \"another simulator\" (/h5md/creator name)");
}

TEST(IoReaders, AnIntegerWhereAFloatIsExpectedIsOneLineExit4) {
  TempDir dir;
  write_result(dir, "r.h5");
  {
    h5::Handle file = h5::open_file(dir.file("r.h5"), true);
    h5::Handle run = h5::open_group(file.get(), "/run");
    h5::check(H5Adelete(run.get(), "time_step"), "delete time_step");
    h5::set_attribute(run.get(), "time_step", std::int64_t{1});
  }
  const CommandResult info = run_dati({"info", "r.h5"}, dir);
  EXPECT_EQ(info.status, kExitIoFailure) << info.err;
  EXPECT_EQ(line_count(info.err), 1u) << info.err;
  EXPECT_THAT(info.err, HasSubstr("attribute time_step in r.h5 is an integer, expected a float"));
  const CommandResult report = run_dati({"report", "r.h5"}, dir);
  EXPECT_EQ(report.status, kExitIoFailure) << report.err;
  EXPECT_EQ(line_count(report.err), 1u) << report.err;
}

TEST(IoReaders, ATwoDimensionalFieldWhereOneDimensionIsExpectedIsOneLineExit4) {
  TempDir dir;
  write_result(dir, "s.h5", true);
  replace_dataset(dir.file("s.h5"), "/static/rail", H5T_NATIVE_DOUBLE, {99, 2});
  const CommandResult report = run_dati({"report", "s.h5"}, dir);
  EXPECT_EQ(report.status, kExitIoFailure) << report.err;
  EXPECT_EQ(line_count(report.err), 1u) << report.err;
  EXPECT_THAT(report.err, HasSubstr("dataset /static/rail in s.h5 has rank 2, expected 1"));
}

TEST(IoReaders, AnEmptyFieldIsOneLineExit4) {
  TempDir dir;
  write_result(dir, "s.h5", true);
  replace_dataset(dir.file("s.h5"), "/static/rail", H5T_NATIVE_DOUBLE, {0});
  const CommandResult report = run_dati({"report", "s.h5"}, dir);
  EXPECT_EQ(report.status, kExitIoFailure) << report.err;
  EXPECT_EQ(line_count(report.err), 1u) << report.err;
  EXPECT_THAT(report.err, HasSubstr("/static/rail has 0 values, /track/x_rail 99"));
}

TEST(IoReaders, HugeDimensionsAreOneLineExit4) {
  // 2^40 rows never written: HDF5 would read them as fill values (8 TiB); the stored size refutes it.
  TempDir dir;
  write_result(dir, "s.h5", true);
  replace_dataset(dir.file("s.h5"), "/static/rail", H5T_NATIVE_DOUBLE, {hsize_t{1} << 40}, true);
  const CommandResult report = run_dati({"report", "s.h5"}, dir);
  EXPECT_EQ(report.status, kExitIoFailure) << report.err;
  EXPECT_EQ(line_count(report.err), 1u) << report.err;
  EXPECT_THAT(report.err, HasSubstr("damaged dimensions?"));
  const CommandResult compare = run_dati({"compare", "s.h5", "s.h5"}, dir);
  EXPECT_EQ(compare.status, kExitIoFailure) << compare.err;
  EXPECT_EQ(line_count(compare.err), 1u) << compare.err;
}

TEST(IoReaders, ResultFilesCarryMetadataChecksums) {
  // Version-2 object headers ("OHDR", checksummed) rather than version 1 (no signature, no checksum).
  TempDir dir;
  write_result(dir, "r.h5");
  EXPECT_NE(testing::read_file(dir.file("r.h5")).find("OHDR"), std::string::npos);
}

TEST(IoReaders, AReaderThatDiesInsideTheLibraryIsOneLineExit4) {
  // The readers run in a child process; whatever kills it (here a SIGSEGV sent while it waits to open
  // a FIFO, as a crash inside libhdf5 would) is one line naming the file and exit 4, never a crash.
  // (In a sanitizer build the sanitizer would catch the signal and exit itself: handle_segv=0 lets
  // the signal kill the child as it does in the product.)
  TempDir dir;
  const std::string fifo = dir.file("r.h5");
  ASSERT_EQ(mkfifo(fifo.c_str(), 0644), 0);
  const std::string command =
      "cd " + testing::shell_quoted(dir.path().string()) + " && (ASAN_OPTIONS=handle_segv=0 " +
      testing::shell_quoted(DATI_EXE) +
      " info r.h5 > out.txt 2> err.txt & p=$!; "
      "for i in $(seq 200); do c=$(pgrep -P $p); [ -n \"$c\" ] && break; sleep 0.05; done; "
      "sleep 0.2; kill -SEGV $(pgrep -P $p); wait $p; echo $? > status.txt)";
  ASSERT_EQ(std::system(command.c_str()), 0);
  EXPECT_EQ(testing::read_file(dir.file("status.txt")), "4\n");
  const std::string err = testing::read_file(dir.file("err.txt"));
  EXPECT_EQ(line_count(err), 1u) << err;
  EXPECT_THAT(
      err,
      HasSubstr("dati: I/O failure: r.h5: damaged: the HDF5 library failed reading it (Segmentation fault)"));
}

}  // namespace
}  // namespace dati::io
