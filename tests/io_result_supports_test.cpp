// The per-sleeper support values in the result file (RunLayout::supports; docs/results-format.md):
// the /track/<key> datasets with their unit, key and sleeper scale, their absence on a uniform
// track, the XDMF sleeper attributes, read_track_supports and `dati info`, `dati compare` on two
// runs with the same and with different supports, damaged support datasets, and h5py's view.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <hdf5_hl.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "io/compare.hpp"
#include "io/errors.hpp"
#include "io/hdf5_file.hpp"
#include "io/report.hpp"
#include "io/result_check.hpp"
#include "io/result_writer.hpp"
#include "io/xdmf.hpp"
#include "io_testing.hpp"

namespace dati::io {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

constexpr int kRailNodes = 13;
constexpr int kSleepers = 7;

/// Per-sleeper values of two keys: a stiffer zone over sleepers 2 .. 4 (pad) and a ramp (ballast).
struct Columns {
  std::vector<double> pad{120e6, 120e6, 960e6, 960e6, 960e6, 120e6, 120e6};
  std::vector<double> ballast{70e6, 80e6, 90e6, 100e6, 110e6, 120e6, 130e6};
};

solver::RunLayout layout_with(const Columns* columns, model::AnalysisType analysis, std::int64_t steps) {
  solver::RunLayout layout;
  layout.analysis = analysis;
  layout.dofs = 40;
  for (int i = 0; i < kRailNodes; ++i) layout.rail_node_x.push_back(0.275 * i);
  for (int i = 0; i < kSleepers; ++i) layout.sleeper_x.push_back(0.55 * i);
  layout.wheels = 1;
  layout.probe_sleeper = 3;
  layout.probe_midspan_x = 0.55 * 3.5;
  layout.time_step = 1e-4;
  layout.steps = steps;
  layout.static_wheel_load = 1e5;
  if (columns != nullptr) {
    layout.supports.push_back({"pad.stiffness", "N/m", columns->pad});
    layout.supports.push_back({"ballast.stiffness", "N/m", columns->ballast});
  }
  return layout;
}

solver::TrackField field_of(double k) {
  solver::TrackField field;
  for (int i = 0; i < kRailNodes; ++i) field.rail.push_back(k + i / 100.0);
  for (int i = 0; i < kSleepers; ++i) field.sleeper.push_back(k + 0.5 + i / 100.0);
  for (int i = 0; i < kSleepers; ++i) field.ballast.push_back(k + 0.25 + i / 100.0);
  return field;
}

/// A synthetic dynamic run of 20 steps, a snapshot every 10, and its XDMF file; `columns` null: a
/// uniform track.
void write_dynamic(const std::string& path, const Columns* columns) {
  Hdf5ResultWriter writer(path, {"s.ini", "[track]\n", "# effective\n", "dati run s.ini"}, 8);
  writer.begin(layout_with(columns, model::AnalysisType::Dynamic, 20));
  for (std::int64_t step = 0; step <= 20; ++step) {
    const double s = static_cast<double>(step);
    const std::vector<double> position{1.0 + 0.01 * s}, force{1e5 + s}, none;
    solver::StepRecord record;
    record.step = step;
    record.time = 1e-4 * s;
    record.wheel_position = position;
    record.contact_force = force;
    writer.step(record);
    if (step % 10 == 0) writer.snapshot(step, record.time, field_of(s));
  }
  writer.envelopes({field_of(9), field_of(-9)});
  solver::RunSummary summary;
  summary.steps = 20;
  writer.end(summary);
  writer.close();
  writer.write_xdmf(xdmf_path_for(path), std::filesystem::path(path).filename().string());
}

void write_static(const std::string& path, const Columns* columns) {
  Hdf5ResultWriter writer(path, {"s.ini", "[analysis]\ntype = static\n", "# effective\n", "dati run"});
  writer.begin(layout_with(columns, model::AnalysisType::Static, 0));
  writer.static_field(field_of(1));
  writer.end(solver::RunSummary{});
  writer.close();
}

herr_t add_name(hid_t, const char* name, const H5L_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}

std::vector<std::string> members_of(hid_t file, const std::string& group) {
  h5::Handle g = h5::open_group(file, group);
  std::vector<std::string> names;
  hsize_t index = 0;
  H5Literate(g.get(), H5_INDEX_NAME, H5_ITER_INC, &index, add_name, &names);
  return names;
}

TEST(IoResultSupports, EachVariedKeyIsATrackDatasetWithUnitKeyAndTheSleeperScale) {
  TempDir dir;
  const Columns columns;
  for (const bool dynamic : {true, false}) {
    const std::string path = dir.file(dynamic ? "d.h5" : "s.h5");
    dynamic ? write_dynamic(path, &columns) : write_static(path, &columns);
    h5::Handle file = h5::open_file(path);
    const hid_t f = file.get();
    EXPECT_EQ(members_of(f, "/track"),
              (std::vector<std::string>{"ballast_stiffness", "pad_stiffness", "x_rail", "x_sleeper"}));
    EXPECT_EQ(h5::read_vector(f, "/track/pad_stiffness"), columns.pad);
    EXPECT_EQ(h5::read_vector(f, "/track/ballast_stiffness"), columns.ballast);
    h5::Handle x_sleeper = h5::open_dataset(f, "/track/x_sleeper");
    for (const char* name : {"/track/pad_stiffness", "/track/ballast_stiffness"}) {
      h5::Handle dataset = h5::open_dataset(f, name);
      EXPECT_EQ(h5::string_attribute(dataset.get(), "unit"), "N/m") << name;
      EXPECT_GT(H5DSis_attached(dataset.get(), x_sleeper.get(), 0), 0) << name;
      EXPECT_EQ(H5DSget_num_scales(dataset.get(), 0), 1) << name;
    }
    EXPECT_EQ(h5::string_attribute(h5::open_dataset(f, "/track/pad_stiffness").get(), "key"),
              "pad.stiffness");
    EXPECT_EQ(h5::string_attribute(h5::open_dataset(f, "/track/ballast_stiffness").get(), "key"),
              "ballast.stiffness");

    // The reader gives them back in name order, checked against the sleepers.
    const std::vector<TrackSupport> read = read_track_supports(f, path);
    ASSERT_EQ(read.size(), 2u);
    EXPECT_EQ(read[0].dataset, "/track/ballast_stiffness");
    EXPECT_EQ(read[0].key, "ballast.stiffness");
    EXPECT_EQ(read[1].key, "pad.stiffness");
    EXPECT_EQ(read[1].unit, "N/m");
    EXPECT_EQ(read[1].values, columns.pad);
  }
  EXPECT_EQ(support_dataset_name("ballast.shear_stiffness"), "ballast_shear_stiffness");
  EXPECT_EQ(support_dataset_name("sleeper_spacing"), "sleeper_spacing");
}

TEST(IoResultSupports, AUniformTrackWritesNoSupportDatasetsAndTheSameFile) {
  TempDir dir;
  write_dynamic(dir.file("u.h5"), nullptr);
  h5::Handle file = h5::open_file(dir.file("u.h5"));
  EXPECT_EQ(members_of(file.get(), "/track"), (std::vector<std::string>{"x_rail", "x_sleeper"}));
  EXPECT_TRUE(read_track_supports(file.get(), dir.file("u.h5")).empty());
  // A real run of the default (uniform) case too.
  ASSERT_EQ(testing::run_dati({"run", "--analysis.type=static", "--output.file=r.h5", "--quiet"}, dir).status,
            0);
  h5::Handle real = h5::open_file(dir.file("r.h5"));
  EXPECT_EQ(members_of(real.get(), "/track"), (std::vector<std::string>{"x_rail", "x_sleeper"}));
  EXPECT_THAT(testing::run_dati({"info", "r.h5"}, dir).out, ::testing::Not(HasSubstr("support")));
  // The size estimate counts the columns.
  const Columns columns;
  EXPECT_EQ(estimate_result_bytes(layout_with(&columns, model::AnalysisType::Static, 0), 0, 0) -
                estimate_result_bytes(layout_with(nullptr, model::AnalysisType::Static, 0), 0, 0),
            2u * 8u * kSleepers);
}

TEST(IoResultSupports, AColumnOfTheWrongLengthIsALogicError) {
  TempDir dir;
  const std::vector<double> short_column(kSleepers - 1, 1e8);
  solver::RunLayout layout = layout_with(nullptr, model::AnalysisType::Static, 0);
  layout.supports.push_back({"pad.stiffness", "N/m", short_column});
  Hdf5ResultWriter writer(dir.file("w.h5"), {"s.ini", "", "", ""});
  EXPECT_THROW(writer.begin(layout), std::logic_error);
  writer.fail("refused layout");
}

TEST(IoResultSupports, XdmfSleeperGridCarriesEachKeyAsANodeAttribute) {
  TempDir dir;
  const Columns columns;
  write_dynamic(dir.file("d.h5"), &columns);
  const std::string xml = testing::read_file(dir.file("d.xmf"));
  // Three snapshots (steps 0, 10, 20), each sleeper grid with deflection and the two keys.
  std::size_t count = 0;
  for (std::size_t at = xml.find("<Attribute Name=\"pad.stiffness\""); at != std::string::npos;
       at = xml.find("<Attribute Name=\"pad.stiffness\"", at + 1))
    ++count;
  EXPECT_EQ(count, 3u);
  EXPECT_THAT(xml,
              HasSubstr("<Attribute Name=\"ballast.stiffness\" AttributeType=\"Scalar\" Center=\"Node\">\n"
                        "          <DataItem Dimensions=\"7\" NumberType=\"Float\" Precision=\"8\" "
                        "Format=\"HDF\">d.h5:/track/ballast_stiffness</DataItem>"));
  // Inside the sleeper grid, not the rail's or the ballast's.
  const std::size_t sleepers = xml.find("<Grid Name=\"sleepers\"");
  const std::size_t ballast = xml.find("<Grid Name=\"ballast\"");
  const std::size_t attribute = xml.find("Name=\"pad.stiffness\"");
  EXPECT_LT(sleepers, attribute);
  EXPECT_LT(attribute, ballast);
  // Without supports: no such attribute.
  write_dynamic(dir.file("u.h5"), nullptr);
  EXPECT_THAT(testing::read_file(dir.file("u.xmf")), ::testing::Not(HasSubstr("stiffness")));
  EXPECT_EQ(xdmf_text({"u.h5", kRailNodes, kSleepers, {0.0}, {}}).find("/track/"), std::string::npos);
}

TEST(IoResultSupports, ParaViewReadsTheSupportAttributesOfTheSleepers) {
  // ParaView's three XDMF readers see, on the sleeper grid of every time step, the point arrays
  // deflection, ballast.stiffness and pad.stiffness, the latter two equal to their /track
  // datasets; the rail and ballast grids have deflection only. (tests/xdmf_paraview_test.py checks
  // the same on dati runs with varied supports.)
  if (std::system("/usr/bin/python3 -c 'import h5py; from paraview import simple' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "no ParaView Python modules (Debian: python3-paraview)";
  TempDir dir;
  const Columns columns;
  write_dynamic(dir.file("d.h5"), &columns);
  testing::write_file(dir.file("check.py"), R"(import os, sys
os.environ.pop("DISPLAY", None)
import h5py, numpy as np
from paraview import simple
path = sys.argv[1]
with h5py.File(path.replace(".xmf", ".h5"), "r") as f:
    expected = {d.attrs["key"]: d[...] for d in f["track"].values() if "key" in d.attrs}
assert sorted(expected) == ["ballast.stiffness", "pad.stiffness"], expected
for name in ("XDMFReader", "Xdmf3ReaderS", "Xdmf3ReaderT"):
    reader = simple.XDMFReader(FileNames=[path]) if name == "XDMFReader" else getattr(simple, name)(FileName=path)
    reader.UpdatePipelineInformation()
    times = reader.TimestepValues
    assert len(times) == 3, (name, times)
    for t in times:
        reader.UpdatePipeline(t)
        data = reader.GetClientSideObject().GetOutputDataObject(0)
        iterator = data.NewIterator()
        iterator.InitTraversal()
        grids = 0
        while not iterator.IsDoneWithTraversal():
            grid = iterator.GetCurrentDataObject()
            iterator.GoToNextItem()
            if grid is None or grid.GetNumberOfPoints() == 0:
                continue
            grids += 1
            z = grid.GetPoint(0)[2]
            arrays = grid.GetPointData()
            names = sorted(arrays.GetArrayName(i) for i in range(arrays.GetNumberOfArrays()))
            if abs(z + 0.2) < 1e-12:  # the sleepers
                assert names == ["ballast.stiffness", "deflection", "pad.stiffness"], (name, names)
                for key, values in expected.items():
                    array = arrays.GetArray(key)
                    got = np.array([array.GetValue(i) for i in range(array.GetNumberOfTuples())])
                    assert np.array_equal(got, values), (name, key, got)
            else:
                assert names == ["deflection"], (name, z, names)
        assert grids == 3, (name, grids)
    simple.Delete(reader)
print("ok")
)");
  const std::string command = "/usr/bin/python3 " + testing::shell_quoted(dir.file("check.py")) + " " +
                              testing::shell_quoted(dir.file("d.xmf")) + " > " +
                              testing::shell_quoted(dir.file("check.out")) + " 2>&1";
  EXPECT_EQ(std::system(command.c_str()), 0) << testing::read_file(dir.file("check.out"));
  EXPECT_THAT(testing::read_file(dir.file("check.out")), HasSubstr("ok\n"));
}

TEST(IoResultSupports, InfoListsEachKeyWithItsRange) {
  TempDir dir;
  const Columns columns;
  write_static(dir.file("s.h5"), &columns);
  const std::string info = info_text(dir.file("s.h5"));
  EXPECT_THAT(info, HasSubstr("\nsupport ballast.stiffness:  7e+07 .. 1.3e+08 N/m (/track/ballast_stiffness, "
                              "per sleeper)\nsupport pad.stiffness:      1.2e+08 .. 9.6e+08 N/m "
                              "(/track/pad_stiffness, per sleeper)\ntrain:"));
  EXPECT_NO_THROW((void)report_text(dir.file("s.h5")));
}

TEST(IoResultSupports, CompareSameSupportsAgreeDifferentOnesAreNamed) {
  TempDir dir;
  const Columns columns;
  write_dynamic(dir.file("a.h5"), &columns);
  write_dynamic(dir.file("b.h5"), &columns);
  const CompareResult same = compare_files(dir.file("a.h5"), dir.file("b.h5"), {});
  EXPECT_TRUE(same.same()) << format_compare_report("a.h5", "b.h5", {}, same);

  Columns stiffer;
  stiffer.pad[3] = 1.5e9;
  write_dynamic(dir.file("c.h5"), &stiffer);
  const CompareResult changed = compare_files(dir.file("a.h5"), dir.file("c.h5"), {});
  ASSERT_EQ(changed.differences.size(), 1u) << format_compare_report("a.h5", "c.h5", {}, changed);
  EXPECT_EQ(changed.differences[0].object, "/track/pad_stiffness");
  EXPECT_THAT(changed.differences[0].what, HasSubstr("1 of 7 values differ; worst at [3]"));
  EXPECT_THAT(changed.differences[0].what,
              HasSubstr("(support values of pad.stiffness: the runs' tracks differ)"));

  write_dynamic(dir.file("u.h5"), nullptr);
  const CompareResult uniform = compare_files(dir.file("a.h5"), dir.file("u.h5"), {});
  const std::string report = format_compare_report("a.h5", "u.h5", {}, uniform);
  EXPECT_FALSE(uniform.same());
  EXPECT_THAT(report, HasSubstr("/track/pad_stiffness: only in " + dir.file("a.h5") +
                                " (support values of pad.stiffness: the runs' tracks differ)"));
  EXPECT_THAT(report, HasSubstr("/track/ballast_stiffness: only in " + dir.file("a.h5") +
                                " (support values of ballast.stiffness"));
  EXPECT_EQ(uniform.differences.size(), 2u) << report;
  // And through the command line: exit 1, the difference named.
  const testing::CommandResult command = testing::run_dati({"compare", "u.h5", "c.h5"}, dir);
  EXPECT_EQ(command.status, 1) << command.err;
  EXPECT_THAT(command.out, HasSubstr("/track/pad_stiffness: only in c.h5"));
}

TEST(IoResultSupports, DamagedSupportDatasetsAreOneLineNamingThem) {
  TempDir dir;
  const Columns columns;
  auto damaged = [&](const std::string& name, auto&& damage) {
    const std::string path = dir.file(name);
    write_static(path, &columns);
    {
      h5::Handle file = h5::open_file(path, true);
      h5::Handle track = h5::open_group(file.get(), "/track");
      damage(track.get());
    }
    return path;
  };
  const std::string short_column = damaged("short.h5", [](hid_t track) {
    h5::Handle dataset = h5::write_vector(track, "pad_damping", std::vector<double>(3, 1.0), "N s/m");
    h5::set_attribute(dataset.get(), "key", "pad.damping");
  });
  const std::string wrong_key = damaged("key.h5", [](hid_t track) {
    h5::set_attribute(h5::open_dataset(track, "pad_stiffness").get(), "key", "ballast.mass");
  });
  const std::string text = damaged("text.h5", [](hid_t track) {
    h5::Handle dataset = h5::write_string_vector(track, "sleeper_mass", {"a", "b", "c", "d", "e", "f", "g"});
    h5::set_attribute(dataset.get(), "key", "sleeper.mass");
    h5::set_attribute(dataset.get(), "unit", "kg");
  });
  const std::string no_unit = damaged("unit.h5", [](hid_t track) {
    h5::Handle dataset = h5::write_vector(track, "sleeper_mass", std::vector<double>(kSleepers, 1.0), "");
    h5::set_attribute(dataset.get(), "key", "sleeper.mass");
  });
  auto info_error = [](const std::string& path) {
    try {
      (void)info_text(path);
    } catch (const IoError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(
      info_error(short_column),
      HasSubstr("damaged result file: /track/pad_damping: 3 values, /track/x_sleeper has 7 sleepers"));
  EXPECT_THAT(info_error(wrong_key), HasSubstr("/track/pad_stiffness: key \"ballast.mass\" is not the key"));
  EXPECT_THAT(info_error(text), HasSubstr("/track/sleeper_mass: "));
  EXPECT_THAT(info_error(no_unit), HasSubstr("/track/sleeper_mass: no unit attribute"));
  const testing::CommandResult command = testing::run_dati({"info", "short.h5"}, dir);
  EXPECT_EQ(command.status, 4);
  EXPECT_THAT(command.err, HasSubstr("/track/pad_damping: 3 values"));
}

TEST(IoResultSupports, AnUnfinishedFileIsCheckedForItsSupportsToo) {
  // Written with the layout, before the first step: a file whose run did not end has them, and
  // check_result_file reads them (a run killed mid-way: status running).
  TempDir dir;
  const Columns columns;
  for (const bool damaged : {false, true}) {
    const std::string path = dir.file(damaged ? "damaged.h5" : "running.h5");
    write_static(path, &columns);
    {
      h5::Handle file = h5::open_file(path, true);
      h5::set_attribute(h5::open_group(file.get(), "/run").get(), "status", "running");
      if (damaged) {
        h5::Handle track = h5::open_group(file.get(), "/track");
        h5::Handle dataset =
            h5::write_vector(track.get(), "pad_damping", std::vector<double>(2, 1.0), "N s/m");
        h5::set_attribute(dataset.get(), "key", "pad.damping");
      }
    }
    h5::Handle file = open_result_file(path);
    if (damaged) {
      EXPECT_THROW((void)check_result_file(file.get(), path), IoError);
    } else {
      EXPECT_FALSE(check_result_file(file.get(), path).ended);
      EXPECT_THAT(info_text(path), HasSubstr("support pad.stiffness:"));
    }
  }
}

TEST(IoResultSupports, H5pyReadsTheColumnsOnTheSleeperScale) {
  if (std::system("/usr/bin/python3 -c 'import h5py' 2>/dev/null") != 0)
    GTEST_SKIP() << "no h5py for /usr/bin/python3";
  TempDir dir;
  const Columns columns;
  write_dynamic(dir.file("d.h5"), &columns);
  testing::write_file(dir.file("check.py"), R"(import sys, h5py
with h5py.File(sys.argv[1], "r") as f:
    track = f["track"]
    keys = {name: d.attrs["key"] for name, d in track.items() if "key" in d.attrs}
    assert keys == {"pad_stiffness": "pad.stiffness", "ballast_stiffness": "ballast.stiffness"}, keys
    pad = track["pad_stiffness"]
    assert pad.attrs["unit"] == "N/m", pad.attrs["unit"]
    assert pad.shape == track["x_sleeper"].shape == (7,), pad.shape
    assert pad.dims[0][0].name == "/track/x_sleeper", pad.dims[0][0].name
    assert list(pad[:]) == [120e6, 120e6, 960e6, 960e6, 960e6, 120e6, 120e6], pad[:]
    assert pad.chunks is not None and pad.fletcher32 and pad.compression == "gzip"
print("ok")
)");
  const std::string command = "/usr/bin/python3 " + testing::shell_quoted(dir.file("check.py")) + " " +
                              testing::shell_quoted(dir.file("d.h5")) + " > " +
                              testing::shell_quoted(dir.file("check.out")) + " 2>&1";
  EXPECT_EQ(std::system(command.c_str()), 0) << testing::read_file(dir.file("check.out"));
}

TEST(IoResultSupports, TheDocumentedH5pyExampleRunsAsWritten) {
  if (std::system("/usr/bin/python3 -c 'import h5py' 2>/dev/null") != 0)
    GTEST_SKIP() << "no h5py for /usr/bin/python3";
  TempDir dir;
  const Columns columns;
  write_static(dir.file("dati.h5"), &columns);
  const std::string markdown = testing::read_file(DATI_SOURCE_DIR "/docs/results-format.md");
  const std::size_t section = markdown.find("## Per-sleeper support values");
  ASSERT_NE(section, std::string::npos);
  const std::size_t begin = markdown.find("```python\n", section);
  const std::size_t end = markdown.find("\n```", begin + 10);
  ASSERT_NE(end, std::string::npos);
  testing::write_file(dir.file("example.py"), markdown.substr(begin + 10, end - begin - 9));
  const std::string command = "cd " + testing::shell_quoted(dir.path().string()) +
                              " && /usr/bin/python3 example.py > example.out 2>&1";
  const int status = std::system(command.c_str());
  const std::string output = testing::read_file(dir.file("example.out"));
  EXPECT_EQ(status, 0) << output;
  EXPECT_EQ(output,
            "ballast.stiffness (ballast_stiffness): 7e+07 .. 1.3e+08 N/m, largest at x = 3.30 m\n"
            "pad.stiffness (pad_stiffness): 1.2e+08 .. 9.6e+08 N/m, largest at x = 1.10 m\n");
}

TEST(IoResultSupports, ARunWithAZoneWritesItsColumnAndItsReadersShowIt) {
  // End to end: [zone.1] with a stiffer pad over 20 .. 35 m (ramps of 2 m) gives /track/pad_stiffness
  // and nothing else under /track beyond the coordinates; info, the XDMF file and compare see it.
  TempDir dir;
  const std::vector<std::string> zone = {"--zone.1.start=20", "--zone.1.end=35", "--zone.1.ramp=2",
                                         "--zone.1.pad.stiffness=960e6"};
  std::vector<std::string> arguments = {"run", "--time.duration=0.01", "--output.snapshot_interval=50",
                                        "--output.file=z.h5", "--quiet"};
  arguments.insert(arguments.end(), zone.begin(), zone.end());
  const testing::CommandResult run = testing::run_dati(arguments, dir);
  ASSERT_EQ(run.status, 0) << run.err;
  h5::Handle file = h5::open_file(dir.file("z.h5"));
  const hid_t f = file.get();
  EXPECT_EQ(members_of(f, "/track"), (std::vector<std::string>{"pad_stiffness", "x_rail", "x_sleeper"}));
  h5::Handle column = h5::open_dataset(f, "/track/pad_stiffness");
  EXPECT_EQ(h5::string_attribute(column.get(), "key"), "pad.stiffness");
  EXPECT_EQ(h5::string_attribute(column.get(), "unit"), "N/m");
  const std::vector<double> x = h5::read_vector(f, "/track/x_sleeper");
  const std::vector<double> pad = h5::read_vector(f, "/track/pad_stiffness");
  ASSERT_EQ(pad.size(), x.size());
  const double outside = pad.front();
  EXPECT_GT(outside, 0.0);
  EXPECT_LT(outside, 960e6);
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (x[i] >= 22.0 && x[i] <= 33.0) {
      EXPECT_DOUBLE_EQ(pad[i], 960e6) << "sleeper " << i << " at x = " << x[i];
    } else if (x[i] <= 20.0 || x[i] >= 35.0) {
      EXPECT_EQ(pad[i], outside) << "sleeper " << i << " at x = " << x[i];
    } else {  // on a ramp: between the two
      EXPECT_GE(pad[i], outside) << i;
      EXPECT_LE(pad[i], 960e6) << i;
    }
  }
  EXPECT_THAT(testing::run_dati({"info", "z.h5"}, dir).out,
              HasSubstr(" .. 9.6e+08 N/m (/track/pad_stiffness, per sleeper)"));
  EXPECT_THAT(testing::read_file(dir.file("z.xmf")), HasSubstr("<Attribute Name=\"pad.stiffness\""));
  // The same run again: the same file; the uniform run: its tracks differ, and compare says so.
  arguments[3] = "--output.file=y.h5";
  ASSERT_EQ(testing::run_dati(arguments, dir).status, 0);
  EXPECT_EQ(testing::run_dati({"compare", "z.h5", "y.h5"}, dir).status, 0);
  ASSERT_EQ(testing::run_dati({"run", "--time.duration=0.01", "--output.file=u.h5", "--quiet"}, dir).status,
            0);
  const testing::CommandResult compare = testing::run_dati({"compare", "z.h5", "u.h5"}, dir);
  EXPECT_EQ(compare.status, 1);
  EXPECT_THAT(compare.out, HasSubstr("/track/pad_stiffness: only in z.h5 (support values of pad.stiffness"));
}

}  // namespace
}  // namespace dati::io
