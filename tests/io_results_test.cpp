// The result archive (docs/results-format.md): snapshots, dimension scales on every dimension,
// the filters of every chunked dataset, provenance, the XDMF file beside the HDF5 file (well-formed,
// every reference present with the shape it announces), the progress meter, and the h5py example of
// docs/results-format.md run as written on real result files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <hdf5_hl.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/hdf5_file.hpp"
#include "io/progress.hpp"
#include "io/result_writer.hpp"
#include "io/xdmf.hpp"
#include "io_testing.hpp"

namespace dati::io {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using testing::TempDir;

constexpr int kWheels = 2;
constexpr int kVehicleDofs = 10;
constexpr int kRailNodes = 9;
constexpr int kSleepers = 5;

solver::RunLayout layout_of(std::int64_t steps) {
  solver::RunLayout layout;
  layout.analysis = model::AnalysisType::Dynamic;
  layout.dofs = 28;
  for (int i = 0; i < kRailNodes; ++i) layout.rail_node_x.push_back(0.275 * i);
  for (int i = 0; i < kSleepers; ++i) layout.sleeper_x.push_back(0.55 * i);
  layout.wheels = kWheels;
  layout.vehicle_dofs = kVehicleDofs;
  for (int k = 0; k < kVehicleDofs; ++k) layout.vehicle_dof_names.push_back("dof " + std::to_string(k));
  layout.probe_sleeper = 2;
  layout.probe_midspan_x = 1.375;
  layout.time_step = 1e-4;
  layout.steps = steps;
  layout.static_wheel_load = 97854.75;
  return layout;
}

/// A step record whose values are known functions of the step.
struct Step {
  std::vector<double> position, force, under, vehicle;
  solver::StepRecord record;
  explicit Step(std::int64_t step)
      : position(kWheels), force(kWheels), under(kWheels), vehicle(kVehicleDofs) {
    const double s = static_cast<double>(step);
    for (int w = 0; w < kWheels; ++w) {
      position[w] = 1.0 + 0.01 * s - 2.5 * w;
      force[w] = 1e5 + s;
      under[w] = 1e-3 + 1e-9 * s;
    }
    for (int k = 0; k < kVehicleDofs; ++k) vehicle[k] = 1e-6 * s * k;
    record.step = step;
    record.time = 1e-4 * s;
    record.wheel_position = position;
    record.contact_force = force;
    record.rail_deflection_at_wheel = under;
    record.vehicle_displacement = vehicle;
    record.vehicle_velocity = vehicle;
    record.vehicle_acceleration = vehicle;
  }
};

/// The deflected track of snapshot `k`: value = k + index / 100 (m, exact in binary to 1e-16).
solver::TrackField field_of(int k) {
  solver::TrackField field;
  for (int i = 0; i < kRailNodes; ++i) field.rail.push_back(k + i / 100.0);
  for (int i = 0; i < kSleepers; ++i) field.sleeper.push_back(k + 0.5 + i / 100.0);
  for (int i = 0; i < kSleepers; ++i) field.ballast.push_back(k + 0.25 + i / 100.0);
  return field;
}

/// Writes a synthetic dynamic run of `steps` steps with a snapshot every `interval` steps.
void write_run(const std::string& path, std::int64_t steps, std::int64_t interval, std::int64_t chunk_steps,
               int deflate_level = 0) {
  Hdf5ResultWriter writer(path, {"synthetic.ini", "[time]\nstep = 1e-4\n", "# effective\n", "dati run x"},
                          chunk_steps, 1, deflate_level);
  writer.begin(layout_of(steps));
  for (std::int64_t step = 0; step <= steps; ++step) {
    writer.step(Step(step).record);
    if (step % interval == 0)
      writer.snapshot(step, 1e-4 * static_cast<double>(step), field_of(static_cast<int>(step / interval)));
  }
  solver::Envelopes envelopes{field_of(9), field_of(-9)};
  writer.envelopes(envelopes);
  solver::RunSummary summary;
  summary.steps = steps;
  summary.solver.name = "frontal";
  writer.end(summary);
  writer.close();
  writer.write_xdmf(xdmf_path_for(path), std::filesystem::path(path).filename().string());
}

/// Paths of every dataset in the file (hard links reported once per name).
herr_t add_dataset(hid_t group, const char* name, const H5L_info_t*, void* data) {
  H5O_info_t info{};
  if (H5Oget_info_by_name2(group, name, &info, H5O_INFO_BASIC, H5P_DEFAULT) < 0) return -1;
  std::string path = "/";
  path += name;
  if (info.type == H5O_TYPE_DATASET) static_cast<std::vector<std::string>*>(data)->push_back(path);
  return 0;
}

std::vector<std::string> datasets_of(hid_t file) {
  std::vector<std::string> paths;
  H5Lvisit(file, H5_INDEX_NAME, H5_ITER_INC, add_dataset, &paths);
  return paths;
}

std::vector<hsize_t> shape_of(hid_t dataset) {
  h5::Handle space(H5Dget_space(dataset), "space");
  std::vector<hsize_t> dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space.get())));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}

TEST(IoResults, SnapshotsAreAppendedRowsWithScalesAndMesh) {
  TempDir dir;
  const std::string path = dir.file("run.h5");
  constexpr std::int64_t kSteps = 300, kInterval = 100;  // snapshots at steps 0, 100, 200, 300
  write_run(path, kSteps, kInterval, 64);
  h5::Handle file = h5::open_file(path);
  const hid_t f = file.get();
  std::vector<hsize_t> shape;
  const std::vector<double> rail = h5::read_doubles(f, "/snapshots/rail", &shape);
  ASSERT_EQ(shape, (std::vector<hsize_t>{4, kRailNodes}));
  for (int k = 0; k < 4; ++k)
    for (int i = 0; i < kRailNodes; ++i)
      EXPECT_EQ(rail[k * kRailNodes + i], field_of(k).rail[i]) << k << " " << i;
  EXPECT_EQ(h5::read_doubles(f, "/snapshots/ballast", &shape)[2 * kSleepers + 1], field_of(2).ballast[1]);
  EXPECT_EQ(shape, (std::vector<hsize_t>{4, kSleepers}));
  EXPECT_EQ(h5::read_int64s(f, "/snapshots/step"), (std::vector<std::int64_t>{0, 100, 200, 300}));
  EXPECT_EQ(h5::read_doubles(f, "/snapshots/time"), (std::vector<double>{0.0, 1e-2, 2e-2, 1e-4 * 300}));
  h5::Handle run = h5::open_group(f, "/run");
  EXPECT_EQ(h5::int_attribute(run.get(), "snapshots_written"), 4);
  EXPECT_EQ(h5::int_attribute(run.get(), "flush_interval_steps"), 64);
  // The snapshot rows: time on dimension 0, the track coordinates on dimension 1.
  h5::Handle time = h5::open_dataset(f, "/snapshots/time");
  h5::Handle x_rail = h5::open_dataset(f, "/track/x_rail");
  h5::Handle x_sleeper = h5::open_dataset(f, "/track/x_sleeper");
  h5::Handle snapshot_rail = h5::open_dataset(f, "/snapshots/rail");
  h5::Handle snapshot_sleeper = h5::open_dataset(f, "/snapshots/sleeper");
  EXPECT_GT(H5DSis_attached(snapshot_rail.get(), time.get(), 0), 0);
  EXPECT_GT(H5DSis_attached(snapshot_rail.get(), x_rail.get(), 1), 0);
  EXPECT_GT(H5DSis_attached(snapshot_sleeper.get(), x_sleeper.get(), 1), 0);
  // The display mesh of the XDMF file.
  EXPECT_EQ(h5::read_int64s(f, "/snapshots/mesh/rail_segments").size(), 2u * (kRailNodes - 1));
  const std::vector<double> points = h5::read_doubles(f, "/snapshots/mesh/sleeper_points", &shape);
  EXPECT_EQ(shape, (std::vector<hsize_t>{kSleepers, 3}));
  EXPECT_EQ(points[3 * 4], 0.55 * 4);
  EXPECT_EQ(points[3 * 4 + 2], -kSleeperDrawDepth);
}

// Every chunked dataset has the fletcher32 checksum; shuffle + deflate too, except the appendable
// series (/observables, /snapshots) of an uncompressed file (output.compression = 0).
void expect_scales_and_filters(int deflate_level) {
  SCOPED_TRACE("deflate level " + std::to_string(deflate_level));
  TempDir dir;
  const std::string path = dir.file("run.h5");
  write_run(path, 150, 50, 64, deflate_level);
  h5::Handle file = h5::open_file(path);
  const hid_t f = file.get();
  int arrays = 0, chunked = 0, chunked_series = 0;
  for (const std::string& name : datasets_of(f)) {
    // Mesh data (XDMF) and the scales themselves are exempt from needing a scale.
    h5::Handle dataset = h5::open_dataset(f, name);
    if (name.rfind("/snapshots/mesh/", 0) == 0 || H5DSis_scale(dataset.get()) > 0) continue;
    h5::Handle plist(H5Dget_create_plist(dataset.get()), "plist");
    if (H5Pget_layout(plist.get()) == H5D_CHUNKED) {
      ++chunked;
      bool shuffle = false, deflate = false, fletcher32 = false;
      for (int k = 0; k < H5Pget_nfilters(plist.get()); ++k) {
        unsigned flags = 0, config = 0;
        std::size_t elements = 0;
        const H5Z_filter_t filter = H5Pget_filter2(plist.get(), static_cast<unsigned>(k), &flags, &elements,
                                                   nullptr, 0, nullptr, &config);
        shuffle |= filter == H5Z_FILTER_SHUFFLE;
        deflate |= filter == H5Z_FILTER_DEFLATE;
        fletcher32 |= filter == H5Z_FILTER_FLETCHER32;
      }
      const bool series = name.rfind("/observables/", 0) == 0 || name.rfind("/snapshots/", 0) == 0;
      const bool compressed = deflate_level > 0 || !series;
      EXPECT_TRUE(fletcher32) << name;
      EXPECT_EQ(shuffle, compressed) << name;
      EXPECT_EQ(deflate, compressed) << name;
      if (series) ++chunked_series;
    }
    const std::vector<hsize_t> dims = shape_of(dataset.get());
    if (dims.empty()) continue;  // scalar texts
    ++arrays;
    for (unsigned d = 0; d < dims.size(); ++d)
      EXPECT_GT(H5DSget_num_scales(dataset.get(), d), 0) << name << " dimension " << d;
  }
  EXPECT_GT(arrays, 20);  // 15 observables, 4 snapshot arrays, 6 envelopes
  EXPECT_GT(chunked, 20);
  EXPECT_GT(chunked_series, 15);
}

TEST(IoResults, EveryDimensionOfEveryArrayHasAScaleAndEveryChunkedDatasetTheFilters) {
  expect_scales_and_filters(0);  // the default: series not compressed
  expect_scales_and_filters(1);
  expect_scales_and_filters(9);
}

TEST(IoResults, CompressionKeepsTheValuesAndShrinksTheSeries) {
  TempDir dir;
  write_run(dir.file("plain.h5"), 3000, 1000, 1024, 0);
  write_run(dir.file("deflated.h5"), 3000, 1000, 1024, 1);
  h5::Handle plain = h5::open_file(dir.file("plain.h5"));
  h5::Handle deflated = h5::open_file(dir.file("deflated.h5"));
  for (const std::string& name : datasets_of(plain.get())) {
    if (name.rfind("/observables/", 0) != 0 || name.find("/value") == std::string::npos) continue;
    EXPECT_EQ(h5::read_doubles(plain.get(), name), h5::read_doubles(deflated.get(), name)) << name;
  }
  const auto storage = [](hid_t f, const char* name) {
    h5::Handle dataset = h5::open_dataset(f, name);
    return H5Dget_storage_size(dataset.get());
  };
  EXPECT_LT(storage(deflated.get(), "/observables/wheel_position/step"),
            storage(plain.get(), "/observables/wheel_position/step"));
}

TEST(IoResults, ProvenanceHasVersionsTimesAndTexts) {
  TempDir dir;
  const std::string path = dir.file("run.h5");
  write_run(path, 10, 5, 64);
  h5::Handle file = h5::open_file(path);
  h5::Handle provenance = h5::open_group(file.get(), "/provenance");
  for (const char* name : {"dati_version", "git_commit", "hdf5_version", "eigen_version", "boost_version",
                           "suitesparse_version", "cholmod_version", "start_time", "end_time"}) {
    ASSERT_TRUE(h5::has_attribute(provenance.get(), name)) << name;
    EXPECT_THAT(h5::string_attribute(provenance.get(), name), ::testing::MatchesRegex("[-0-9a-zA-Z.:T]+"))
        << name;
  }
  EXPECT_EQ(h5::string_attribute(provenance.get(), "suitesparse_version").substr(0, 2), "5.");
  EXPECT_EQ(h5::read_text(file.get(), "/provenance/command_line"), "dati run x");
  EXPECT_EQ(h5::read_text(file.get(), "/input/text"), "[time]\nstep = 1e-4\n");
}

/// The elements <tag ...>inner</tag> (or <tag .../>) of an XML text, in order, nested ones
/// included: the attributes' text of each (between the tag's name and '>') and its inner text. A
/// plain search: std::regex trips GCC 12's -Wmaybe-uninitialized in the sanitizer preset's build.
struct XmlElement {
  std::string attributes, inner;
};
std::vector<XmlElement> xml_elements(const std::string& xml, const std::string& tag) {
  std::vector<XmlElement> found;
  const std::string open = "<" + tag + " ", close = "</" + tag + ">";
  for (std::size_t at = xml.find(open); at != std::string::npos; at = xml.find(open, at + 1)) {
    const std::size_t end = xml.find('>', at);
    if (end == std::string::npos) break;
    const bool empty = xml[end - 1] == '/';
    XmlElement element;
    element.attributes = xml.substr(at + open.size(), end - (empty ? 1 : 0) - at - open.size());
    if (!empty) {
      const std::size_t closing = xml.find(close, end);
      if (closing == std::string::npos) break;
      element.inner = xml.substr(end + 1, closing - end - 1);
    }
    found.push_back(element);
  }
  return found;
}

/// The value of attribute `name` in an XmlElement's attributes ("" when absent).
std::string xml_attribute(const std::string& attributes, const std::string& name) {
  const std::string key = name + "=\"";
  std::size_t at = attributes.find(key);
  while (at != std::string::npos && at > 0 && attributes[at - 1] != ' ') at = attributes.find(key, at + 1);
  if (at == std::string::npos) return "";
  const std::size_t start = at + key.size();
  return attributes.substr(start, attributes.find('"', start) - start);
}

/// Every "<file>:<dataset>" reference of an XDMF text with the Dimensions its DataItem announces.
struct Reference {
  std::string file, dataset;
  std::vector<hsize_t> dims;
};
std::vector<Reference> references_of(const std::string& xml) {
  std::vector<Reference> references;
  for (const XmlElement& item : xml_elements(xml, "DataItem")) {
    const std::size_t colon = item.inner.find(':');
    if (xml_attribute(item.attributes, "Format") != "HDF" || item.inner.find('<') != std::string::npos ||
        colon == std::string::npos)
      continue;
    Reference reference{item.inner.substr(0, colon), item.inner.substr(colon + 1), {}};
    std::istringstream dims(xml_attribute(item.attributes, "Dimensions"));
    for (hsize_t d = 0; dims >> d;) reference.dims.push_back(d);
    references.push_back(reference);
  }
  return references;
}

TEST(IoResults, XdmfIsWellFormedAndEveryReferenceExistsWithItsShape) {
  TempDir dir;
  const std::string path = dir.file("run.h5");
  write_run(path, 300, 100, 64);
  ASSERT_EQ(xdmf_path_for(path), dir.file("run.xmf"));
  const std::string xml = testing::read_file(dir.file("run.xmf"));
  ASSERT_FALSE(xml.empty()) << "no XDMF file beside " << path;
  EXPECT_THAT(xml, HasSubstr("CollectionType=\"Temporal\""));
  EXPECT_THAT(xml, HasSubstr("TopologyType=\"Polyline\""));
  EXPECT_THAT(xml, HasSubstr("TopologyType=\"Polyvertex\""));
  // One time per snapshot, in order.
  std::vector<double> times;
  for (const XmlElement& time : xml_elements(xml, "Time"))
    times.push_back(std::stod(xml_attribute(time.attributes, "Value")));
  EXPECT_EQ(times, (std::vector<double>{0.0, 1e-2, 2e-2, 1e-4 * 300}));
  // References: 4 snapshots x 3 grids x (connectivity, geometry, values).
  const std::vector<Reference> references = references_of(xml);
  ASSERT_EQ(references.size(), 4u * 3u * 3u);
  h5::Handle file = h5::open_file(path);
  for (const Reference& reference : references) {
    EXPECT_EQ(reference.file, "run.h5");  // beside the .xmf file
    ASSERT_TRUE(h5::exists(file.get(), reference.dataset)) << reference.dataset;
    h5::Handle dataset = h5::open_dataset(file.get(), reference.dataset);
    EXPECT_EQ(shape_of(dataset.get()), reference.dims) << reference.dataset;
  }
  // Well-formed XML: parsed by Python's standard library (expat) when there is a Python.
  if (std::system("/usr/bin/python3 -c 'import xml.etree.ElementTree' 2>/dev/null") != 0)
    GTEST_SKIP() << "no /usr/bin/python3 to parse the XML";
  const std::string command =
      "/usr/bin/python3 -c 'import sys, xml.etree.ElementTree as E; "
      "r = E.parse(sys.argv[1]).getroot(); "
      "sys.exit(0 if r.tag == \"Xdmf\" and len(r.findall(\"./Domain/Grid/Grid\")) == 4 else 3)' " +
      testing::shell_quoted(dir.file("run.xmf"));
  EXPECT_EQ(std::system(command.c_str()), 0) << xml.substr(0, 2000);
}

TEST(IoResults, ARealRunWritesItsSnapshotsAndTheXdmfFile) {
  TempDir dir;
  // 0.05 s = 500 steps of 0.1 ms, a snapshot every 100 steps: steps 0, 100, ..., 500.
  const testing::CommandResult run = testing::run_dati(
      {"run", "--time.duration=0.05", "--output.snapshot_interval=100", "--output.file=r.h5", "--quiet"},
      dir);
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"r.h5", "r.xmf"}));
  h5::Handle file = h5::open_file(dir.file("r.h5"));
  EXPECT_EQ(h5::read_int64s(file.get(), "/snapshots/step"),
            (std::vector<std::int64_t>{0, 100, 200, 300, 400, 500}));
  std::vector<hsize_t> shape;
  const std::vector<double> rail = h5::read_doubles(file.get(), "/snapshots/rail", &shape);
  EXPECT_EQ(shape, (std::vector<hsize_t>{6, 199}));
  // Row 0 is the static start: the same deflection as the envelope cannot exceed, and not all zero.
  const std::vector<double> envelope = h5::read_doubles(file.get(), "/envelopes/max/rail");
  double largest = 0.0;
  for (std::size_t i = 0; i < 199; ++i) {
    EXPECT_LE(rail[i], envelope[i]) << i;
    largest = std::max(largest, rail[i]);
  }
  EXPECT_GT(largest, 1e-4);  // the wheels press the rail down by ~1 mm (z positive downward)
  const std::vector<Reference> references = references_of(testing::read_file(dir.file("r.xmf")));
  EXPECT_EQ(references.size(), 6u * 3u * 3u);
  for (const Reference& reference : references) EXPECT_TRUE(h5::exists(file.get(), reference.dataset));
}

TEST(IoResults, RecordIntervalThinsTheSeriesButNotTheMaximaEnvelopesOrSummary) {
  TempDir dir;
  // The default case for 0.05 s: 500 steps of 0.1 ms, the whole train on the track.
  auto run = [&dir](const std::string& name, const std::vector<std::string>& more) {
    std::vector<std::string> arguments = {"run", "--time.duration=0.05", "--output.file=" + name + ".h5",
                                          "--quiet", "--output.summary=" + name + ".json"};
    arguments.insert(arguments.end(), more.begin(), more.end());
    const testing::CommandResult result = testing::run_dati(arguments, dir);
    EXPECT_EQ(result.status, 0) << result.err;
  };
  run("full", {});
  run("one", {"--output.record_interval=1"});
  run("thin", {"--output.record_interval=7"});

  // Interval 1 is the file without the key, bit for bit (dati compare, rtol = atol = 0).
  const testing::CommandResult same = testing::run_dati({"compare", "full.h5", "one.h5"}, dir);
  EXPECT_EQ(same.status, 0) << same.out;

  // Interval 7: steps 0, 7, ..., 497 and the last, 500; every kept row is the full run's row of
  // that step exactly (the analysis is the same, the writer only leaves rows out).
  std::vector<std::int64_t> kept;
  for (std::int64_t step = 0; step <= 500; step += 7) kept.push_back(step);
  kept.push_back(500);
  h5::Handle full = h5::open_file(dir.file("full.h5"));
  h5::Handle thin = h5::open_file(dir.file("thin.h5"));
  EXPECT_EQ(h5::read_int64s(thin.get(), "/observables/wheel_position/step"), kept);
  EXPECT_EQ(h5::int_attribute(h5::open_group(thin.get(), "/run").get(), "steps_written"),
            static_cast<std::int64_t>(kept.size()));
  std::size_t series = 0;
  for (const std::string& path : datasets_of(full.get())) {
    if (path.rfind("/observables/", 0) != 0 || path.find("/step") != std::string::npos) continue;
    std::vector<hsize_t> full_shape, thin_shape;
    const std::vector<double> all = h5::read_doubles(full.get(), path, &full_shape);
    const std::vector<double> some = h5::read_doubles(thin.get(), path, &thin_shape);
    ASSERT_EQ(full_shape[0], 501u) << path;
    ASSERT_EQ(thin_shape[0], kept.size()) << path;
    const std::size_t width = all.size() / 501;
    for (std::size_t row = 0; row < kept.size(); ++row) {
      for (std::size_t column = 0; column < width; ++column) {
        ASSERT_EQ(some[row * width + column], all[static_cast<std::size_t>(kept[row]) * width + column])
            << path << " row " << row << " (step " << kept[row] << ")";
      }
    }
    ++series;
  }
  EXPECT_GE(series, 20u);  // time and every value: 4 probes x 3, forces, wheels, vehicle

  // Maxima, envelopes and the summary cover every step: identical.
  for (const char* path : {"/envelopes/max/rail", "/envelopes/min/rail", "/envelopes/max/ballast"})
    EXPECT_EQ(h5::read_doubles(thin.get(), path), h5::read_doubles(full.get(), path)) << path;
  EXPECT_EQ(testing::run_dati({"report", "thin.h5"}, dir).out,
            testing::run_dati({"report", "full.h5"}, dir).out);
  const auto full_summary = nlohmann::json::parse(testing::read_file(dir.file("full.json")));
  const auto thin_summary = nlohmann::json::parse(testing::read_file(dir.file("thin.json")));
  EXPECT_EQ(thin_summary["max"], full_summary["max"]);
  EXPECT_EQ(thin_summary["steps"], full_summary["steps"]);
  EXPECT_EQ(thin_summary["status"], "completed");
  // And the file is smaller (the time series are most of it).
  EXPECT_LT(std::filesystem::file_size(dir.file("thin.h5")), std::filesystem::file_size(dir.file("full.h5")));
  const testing::CommandResult info = testing::run_dati({"info", "thin.h5"}, dir);
  EXPECT_THAT(info.out, HasSubstr("steps:         73 written of 500 planned (+ the initial state), recorded "
                                  "every 7 steps (and the last), flushed every 1024 rows\n"));
}

TEST(IoResults, NoSnapshotsNoXdmf) {
  TempDir dir;
  {
    Hdf5ResultWriter writer(dir.file("run.h5"), {"a", "b", "c", "d"});
    writer.begin(layout_of(3));
    for (int step = 0; step <= 3; ++step) writer.step(Step(step).record);
    writer.end(solver::RunSummary{});
    EXPECT_FALSE(writer.write_xdmf(dir.file("run.xmf"), "run.h5"));
  }
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"run.h5"});
}

TEST(IoResults, SnapshotOfTheWrongSizeIsALogicError) {
  TempDir dir;
  Hdf5ResultWriter writer(dir.file("run.h5"), {"a", "b", "c", "d"});
  writer.begin(layout_of(3));
  solver::TrackField field = field_of(0);
  field.rail.pop_back();
  EXPECT_THROW(writer.snapshot(0, 0.0, field), std::logic_error);
}

TEST(IoResults, XdmfPathIsBesideTheFile) {
  EXPECT_EQ(xdmf_path_for("out/dati.h5"), "out/dati.xmf");
  EXPECT_EQ(xdmf_path_for("result"), "result.xmf");
  EXPECT_EQ(xdmf_path_for("odd.xmf"), "odd.xmf.xmf");
}

TEST(IoResults, XdmfRowViewsAreTheSnapshotRowsAndSurviveARename) {
  // Four snapshots (steps 0, 100, 200, 300), and one (step 0 only).
  for (const auto& [steps, interval, rows] : {std::tuple{300, 100, 4}, std::tuple{5, 1000, 1}}) {
    TempDir dir;
    write_run(dir.file("run.h5"), steps, interval, 64);
    std::filesystem::rename(dir.file("run.h5"), dir.file("moved.h5"));
    h5::Handle file = h5::open_file(dir.file("moved.h5"));
    for (const char* field : kSnapshotFields) {
      std::vector<hsize_t> shape;
      const std::vector<double> all =
          h5::read_doubles(file.get(), std::string("/snapshots/") + field, &shape);
      ASSERT_EQ(shape.size(), 2u);
      ASSERT_EQ(shape[0], static_cast<hsize_t>(rows)) << field;
      const std::size_t width = shape[1];
      for (int row = 0; row < rows; ++row) {
        const std::string name = snapshot_row_view(field, row);
        ASSERT_TRUE(h5::exists(file.get(), name)) << name;
        h5::Handle view = h5::open_dataset(file.get(), name);
        h5::Handle plist(H5Dget_create_plist(view.get()), "plist");
        EXPECT_EQ(H5Pget_layout(plist.get()), H5D_VIRTUAL) << name;  // a mapping, not a copy
        EXPECT_EQ(shape_of(view.get()), (std::vector<hsize_t>{width})) << name;
        const std::vector<double> values = h5::read_doubles(file.get(), name);
        EXPECT_EQ(values, std::vector<double>(all.begin() + static_cast<std::ptrdiff_t>(row * width),
                                              all.begin() + static_cast<std::ptrdiff_t>((row + 1) * width)))
            << name;
      }
      EXPECT_FALSE(h5::exists(file.get(), snapshot_row_view(field, rows)));
    }
  }
}

TEST(IoResults, XdmfTextNamesTheGivenFileInPlainTypedHdfItemsOnly) {
  // One snapshot on the smallest mesh; the HDF5 name is the one given, escaped, whatever the
  // path the text is written to.
  XdmfSnapshots snapshots;
  snapshots.hdf5_file_name = "final & co--1.h5";
  snapshots.rail_nodes = 3;
  snapshots.sleepers = 1;
  snapshots.times = {0.0};
  TempDir dir;
  write_xdmf(dir.file("run.h5.part.xmf"), snapshots);
  const std::string xml = testing::read_file(dir.file("run.h5.part.xmf"));
  EXPECT_EQ(xml, xdmf_text(snapshots));
  EXPECT_THAT(xml, Not(HasSubstr("part")));
  // Well-formed whatever the name: no "--" inside the comment.
  const std::size_t comment = xml.find("<!--"), comment_end = xml.find("-->");
  ASSERT_NE(comment, std::string::npos);
  ASSERT_NE(comment_end, std::string::npos);
  EXPECT_EQ(xml.substr(comment + 4, comment_end - comment - 4).find("--"), std::string::npos);
  // ParaView 5.11's Xdmf3 readers skip an attribute given as a HyperSlab or Function item.
  EXPECT_THAT(xml, Not(HasSubstr("HyperSlab")));
  EXPECT_THAT(xml, Not(HasSubstr("Function")));
  EXPECT_THAT(xml, Not(HasSubstr("ItemType")));
  int items = 0;
  for (const XmlElement& item : xml_elements(xml, "DataItem")) {
    ++items;
    const std::string& attributes = item.attributes;
    EXPECT_THAT(attributes,
                ::testing::MatchesRegex("Dimensions=\"[0-9 ]+\" NumberType=\"(Int|Float)\" Precision=\"8\" "
                                        "Format=\"HDF\""));
    EXPECT_EQ(item.inner.rfind("final &amp; co--1.h5:/snapshots/", 0), 0u) << item.inner;
  }
  EXPECT_EQ(items, 3 * 3);
  EXPECT_THAT(xml, HasSubstr(">final &amp; co--1.h5:/snapshots/mesh/rail/0<"));
  EXPECT_THAT(xml, HasSubstr(">final &amp; co--1.h5:/snapshots/mesh/sleeper/0<"));
  EXPECT_THAT(xml, HasSubstr(">final &amp; co--1.h5:/snapshots/mesh/ballast/0<"));
  EXPECT_THAT(xml, HasSubstr("<DataItem Dimensions=\"1 1\" NumberType=\"Int\""));  // one sleeper
  EXPECT_THAT(xml, HasSubstr("<DataItem Dimensions=\"1\" NumberType=\"Float\""));
  EXPECT_EQ(xml_elements(xml, "Time").size(), 1u);
}

TEST(IoProgress, PlainLinesEveryTenPercentWithRateAndEta) {
  std::ostringstream err;
  ProgressMeter meter(err, ProgressMeter::Style::Lines);
  // 1000 steps at 100 steps per second (the first update is the time origin of the rate).
  for (int step = 1; step <= 1000; ++step) meter.update_at(step, 1000, 0.01 * step);
  meter.finish();
  const std::string text = err.str();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 10) << text;
  EXPECT_THAT(text, HasSubstr("dati: 10 % (100 of 1000 steps, 100 steps/s, ETA 0:09)\n"));
  EXPECT_THAT(text, HasSubstr("dati: 50 % (500 of 1000 steps, 100 steps/s, ETA 0:05)\n"));
  EXPECT_THAT(text, HasSubstr("dati: 100 % (1000 of 1000 steps, 100 steps/s, ETA 0:00)\n"));
  EXPECT_EQ(text.find('\r'), std::string::npos);
}

TEST(IoProgress, BarRedrawsInPlaceAtMostEveryTenthOfASecond) {
  std::ostringstream err;
  ProgressMeter meter(err, ProgressMeter::Style::Bar);
  // 2 s of updates every millisecond: about 20 redraws (one per 0.1 s) plus the final one.
  for (int step = 1; step <= 2000; ++step) meter.update_at(step, 2000, 0.001 * step);
  meter.finish();
  const std::string text = err.str();
  const auto redraws = std::count(text.begin(), text.end(), '\r');
  EXPECT_GE(redraws, 19);
  EXPECT_LE(redraws, 22);
  EXPECT_THAT(text, HasSubstr("100.0 %  2000/2000 steps  1000 steps/s  ETA 0:00"));
  EXPECT_EQ(text.back(), '\n');  // finish() ends the line
}

TEST(IoProgress, QuietPrintsNothing) {
  std::ostringstream err;
  ProgressMeter meter(err, ProgressMeter::style_for(true, true));
  for (int step = 1; step <= 100; ++step) meter.update(step, 100);
  meter.finish();
  EXPECT_EQ(err.str(), "");
  EXPECT_EQ(ProgressMeter::style_for(false, false), ProgressMeter::Style::Lines);
  EXPECT_EQ(ProgressMeter::style_for(true, false), ProgressMeter::Style::Bar);
  EXPECT_EQ(format_duration(3725.2), "1:02:06");
}

/// The ```python block after `heading` in a Markdown file.
std::string python_block_after(const std::string& markdown, const std::string& heading) {
  const std::size_t section = markdown.find(heading);
  if (section == std::string::npos) return "";
  const std::size_t begin = markdown.find("```python\n", section);
  const std::size_t end = markdown.find("\n```", begin + 10);
  if (begin == std::string::npos || end == std::string::npos) return "";
  return markdown.substr(begin + 10, end - begin - 10 + 1);
}

bool have_h5py() {
  return std::system("/usr/bin/python3 -c 'import h5py' 2>/dev/null") == 0;
}

TEST(IoResults, TheDocumentedH5pyExampleRunsAsWritten) {
  if (!have_h5py())
    GTEST_SKIP() << "no h5py for /usr/bin/python3 (Debian: python3-h5py, tools/setup.sh deps)";
  TempDir dir;
  // The runs the example is written for (docs/results-format.md, "Reading it with h5py").
  ASSERT_EQ(testing::run_dati({"run", "--solver.type=band", "--output.file=dati.h5",
                               "--output.snapshot_interval=500", "--quiet"},
                              dir)
                .status,
            0);
  ASSERT_EQ(
      testing::run_dati({"run", "--analysis.type=static", "--output.file=static.h5", "--quiet"}, dir).status,
      0);
  const std::string example = python_block_after(
      testing::read_file(DATI_SOURCE_DIR "/docs/results-format.md"), "## Reading it with h5py");
  ASSERT_FALSE(example.empty()) << "no python block in docs/results-format.md";
  testing::write_file(dir.file("example.py"), example);
  const std::string command = "cd " + testing::shell_quoted(dir.path().string()) +
                              " && /usr/bin/python3 example.py > example.out 2>&1";
  const int status = std::system(command.c_str());
  const std::string output = testing::read_file(dir.file("example.out"));
  EXPECT_EQ(status, 0) << output;
  EXPECT_THAT(output, HasSubstr("status: completed"));
  EXPECT_THAT(output, HasSubstr("static run: 199 rail nodes"));
}

TEST(IoResults, H5pySeesNamedDimensionsFiltersAndSnapshots) {
  if (!have_h5py()) GTEST_SKIP() << "no h5py for /usr/bin/python3";
  TempDir dir;
  write_run(dir.file("run.h5"), 300, 100, 64, 1);
  // h5py reads the layout: every dimension of every array but the mesh and the scales has a named
  // scale; every chunked dataset of a compressed file (output.compression = 1) has shuffle, gzip and
  // fletcher32; the snapshots read as 4 rows.
  testing::write_file(dir.file("check.py"), R"(import sys, h5py
bad = []
def visit(name, obj):
    if not isinstance(obj, h5py.Dataset) or obj.shape == () or name.startswith("snapshots/mesh"):
        return
    if obj.attrs.get("CLASS") == b"DIMENSION_SCALE":
        return
    for d in range(len(obj.shape)):
        if len(obj.dims[d]) == 0:
            bad.append("%s dim %d has no scale" % (name, d))
    if obj.chunks is not None and not (obj.shuffle and obj.compression == "gzip" and obj.fletcher32):
        bad.append("%s lacks a filter" % name)
with h5py.File(sys.argv[1], "r") as f:
    f.visititems(visit)
    assert f["snapshots/rail"].shape == (4, 9), f["snapshots/rail"].shape
    assert f["snapshots/rail"].dims[0][0].name == "/snapshots/time"
    assert f["snapshots/rail"].dims[1][0].name == "/track/x_rail"
    assert f["observables/contact_force/value"].dims[1][0].name == "/train/wheel"
    assert f["run"].attrs["status"] == "completed"
print("\n".join(bad))
sys.exit(1 if bad else 0)
)");
  const std::string command = "/usr/bin/python3 " + testing::shell_quoted(dir.file("check.py")) + " " +
                              testing::shell_quoted(dir.file("run.h5")) + " > " +
                              testing::shell_quoted(dir.file("check.out")) + " 2>&1";
  EXPECT_EQ(std::system(command.c_str()), 0) << testing::read_file(dir.file("check.out"));
}

}  // namespace
}  // namespace dati::io
