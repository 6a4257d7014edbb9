// The HDF5 result file (io/result_writer.hpp, layout in docs/results-format.md), written from a
// synthetic run and read back with the HDF5 C API (and the thin wrapper of io/hdf5_file.hpp).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <hdf5_hl.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "io/compare.hpp"
#include "io/errors.hpp"
#include "io/hdf5_file.hpp"
#include "io/result_writer.hpp"
#include "io_testing.hpp"

namespace dati::io {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

constexpr int kWheels = 4;
constexpr int kVehicleDofs = 10;

solver::RunLayout dynamic_layout(std::int64_t steps) {
  solver::RunLayout layout;
  layout.analysis = model::AnalysisType::Dynamic;
  layout.dofs = 50;
  for (int i = 0; i < 9; ++i) layout.rail_node_x.push_back(0.275 * i);
  for (int i = 0; i < 5; ++i) layout.sleeper_x.push_back(0.55 * i);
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

/// A synthetic step whose every value is a known function of (step, index).
struct SyntheticStep {
  std::vector<double> position, force, under_wheel, displacement, velocity, acceleration;
  solver::StepRecord record;
  explicit SyntheticStep(std::int64_t step)
      : position(kWheels),
        force(kWheels),
        under_wheel(kWheels),
        displacement(kVehicleDofs),
        velocity(kVehicleDofs),
        acceleration(kVehicleDofs) {
    const double s = static_cast<double>(step);
    for (int w = 0; w < kWheels; ++w) {
      position[w] = 20.0 + 0.0044 * s - 2.5 * w;
      force[w] = 1e5 + s + w;
      under_wheel[w] = 1e-3 + 1e-9 * s + 1e-4 * w;
    }
    for (int k = 0; k < kVehicleDofs; ++k) {
      displacement[k] = 1e-6 * s + k;
      velocity[k] = 2e-6 * s + k;
      acceleration[k] = 3e-6 * s + k;
    }
    record.step = step;
    record.time = 1e-4 * s;
    record.wheel_position = position;
    record.contact_force = force;
    record.rail_deflection_at_wheel = under_wheel;
    record.vehicle_displacement = displacement;
    record.vehicle_velocity = velocity;
    record.vehicle_acceleration = acceleration;
    for (int p = 0; p < solver::kProbeCount; ++p)
      record.probe[p] = {1e-3 * p + 1e-7 * s, 0.1 * p + s, 10.0 * p - s};
    record.pad_force = 5e4 + s;
    record.ballast_force = 4e4 - s;
  }
};

ResultProvenance provenance() {
  return {"test.ini", "[track]\nsleepers = 5\n", "# effective\n", "dati run test.ini"};
}

std::int64_t steps_written_on_disk(const std::string& path) {
  h5::Handle file = h5::open_file(path);
  h5::Handle run = h5::open_group(file.get(), "/run");
  return h5::int_attribute(run.get(), "steps_written");
}

haddr_t address_of(hid_t file, const std::string& path) {
  H5O_info_t info{};
  H5Oget_info_by_name2(file, path.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT);
  return info.addr;
}

TEST(IoHdf5, DynamicRunLayoutValuesAndStatus) {
  TempDir dir;
  const std::string path = dir.file("run.h5");
  constexpr std::int64_t kSteps = 2500;  // two whole chunks of 1024 steps and a partial one
  {
    Hdf5ResultWriter writer(path, provenance());
    EXPECT_EQ(h5::string_attribute(h5::open_group(h5::open_file(path).get(), "/run").get(), "status"),
              "running");
    writer.begin(dynamic_layout(kSteps));
    for (std::int64_t step = 0; step < kSteps; ++step) {
      writer.step(SyntheticStep(step).record);
      if (step == 1023) {
        // Whole chunks are written and flushed as the run goes; steps_written follows each flush.
        EXPECT_EQ(writer.steps_written(), 1024);
        EXPECT_EQ(steps_written_on_disk(path), 1024);
      }
    }
    EXPECT_EQ(writer.steps_written(), 2048);  // the last 452 steps wait in the buffer until end()
    solver::Envelopes envelopes;
    envelopes.max = {std::vector<double>(9, 2e-3), std::vector<double>(5, 1e-3),
                     std::vector<double>(5, 5e-4)};
    envelopes.min = {std::vector<double>(9, -1e-4), std::vector<double>(5, 0.0), std::vector<double>(5, 0.0)};
    writer.envelopes(envelopes);
    solver::RunSummary summary;
    summary.steps = kSteps;
    summary.solver.name = "band";
    summary.solver.max_front = 7;
    summary.maxima.probe[0].acceleration = 80.0;
    summary.maxima.wheel_rail_force_max = 1.1e5;
    writer.end(summary);
    writer.close();
  }

  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const hid_t run = H5Gopen2(file, "/run", H5P_DEFAULT);
  EXPECT_EQ(h5::string_attribute(run, "status"), "completed");
  EXPECT_EQ(h5::int_attribute(run, "steps_written"), kSteps);
  EXPECT_EQ(h5::int_attribute(run, "steps"), kSteps);
  EXPECT_EQ(h5::string_attribute(run, "solver"), "band");
  EXPECT_EQ(h5::int_attribute(run, "max_front"), 7);
  EXPECT_EQ(h5::string_attribute(run, "analysis"), "dynamic");
  H5Gclose(run);

  // H5MD metadata.
  const hid_t h5md = H5Gopen2(file, "/h5md", H5P_DEFAULT);
  std::int64_t version[2] = {0, 0};
  const hid_t version_attribute = H5Aopen(h5md, "version", H5P_DEFAULT);
  H5Aread(version_attribute, H5T_NATIVE_INT64, version);
  H5Aclose(version_attribute);
  EXPECT_EQ(version[0], 1);
  EXPECT_EQ(version[1], 1);
  H5Gclose(h5md);
  EXPECT_EQ(h5::string_attribute(h5::open_group(file, "/h5md/creator").get(), "name"), "dati");

  // Every observable: step, time, value with the steps as rows, and a unit.
  struct Expected {
    const char* name;
    hsize_t width;
    const char* unit;
  };
  const std::vector<Expected> observables = {{"wheel_position", kWheels, "m"},
                                             {"contact_force", kWheels, "N"},
                                             {"rail_deflection_at_wheel", kWheels, "m"},
                                             {"vehicle_displacement", kVehicleDofs, "m | rad"},
                                             {"vehicle_velocity", kVehicleDofs, "m/s | rad/s"},
                                             {"vehicle_acceleration", kVehicleDofs, "m/s^2 | rad/s^2"},
                                             {"rail_midspan_displacement", 1, "m"},
                                             {"rail_midspan_velocity", 1, "m/s"},
                                             {"rail_midspan_acceleration", 1, "m/s^2"},
                                             {"rail_support_displacement", 1, "m"},
                                             {"sleeper_velocity", 1, "m/s"},
                                             {"ballast_acceleration", 1, "m/s^2"},
                                             {"pad_force", 1, "N"},
                                             {"ballast_force", 1, "N"}};
  const haddr_t time_address = address_of(file, "/observables/wheel_position/time");
  for (const auto& expected : observables) {
    const std::string group = std::string("/observables/") + expected.name;
    std::vector<hsize_t> shape;
    const std::vector<double> values = h5::read_doubles(file, group + "/value", &shape);
    ASSERT_EQ(shape.front(), static_cast<hsize_t>(kSteps)) << group;
    EXPECT_EQ(shape.size(), expected.width == 1 ? 1u : 2u) << group;
    if (expected.width > 1) {
      EXPECT_EQ(shape[1], expected.width) << group;
    }
    EXPECT_EQ(h5::string_attribute(h5::open_dataset(file, group + "/value").get(), "unit"), expected.unit)
        << group;
    // step and time are one shared dataset (hard links), and time is the dimension scale.
    EXPECT_EQ(address_of(file, group + "/time"), time_address) << group;
    EXPECT_EQ(address_of(file, group + "/step"), address_of(file, "/observables/wheel_position/step"))
        << group;
    h5::Handle value = h5::open_dataset(file, group + "/value");
    h5::Handle time = h5::open_dataset(file, group + "/time");
    EXPECT_GT(H5DSis_attached(value.get(), time.get(), 0), 0) << group;
  }
  // Values are what was written, row by row (exact: stored as doubles, no lossy filter).
  std::vector<hsize_t> shape;
  const std::vector<double> positions = h5::read_doubles(file, "/observables/wheel_position/value", &shape);
  const std::vector<double> forces = h5::read_doubles(file, "/observables/contact_force/value");
  const std::vector<double> sleeper_velocity = h5::read_doubles(file, "/observables/sleeper_velocity/value");
  const std::vector<double> pad = h5::read_doubles(file, "/observables/pad_force/value");
  const std::vector<double> time = h5::read_doubles(file, "/observables/pad_force/time");
  const std::vector<std::int64_t> steps = h5::read_int64s(file, "/observables/pad_force/step");
  for (std::int64_t step : {std::int64_t{0}, std::int64_t{1023}, std::int64_t{1024}, std::int64_t{2047},
                            std::int64_t{2048}, kSteps - 1}) {
    const SyntheticStep expected(step);
    const auto row = static_cast<std::size_t>(step);
    for (int w = 0; w < kWheels; ++w) {
      EXPECT_EQ(positions[row * kWheels + w], expected.position[w]) << step;
      EXPECT_EQ(forces[row * kWheels + w], expected.force[w]) << step;
    }
    EXPECT_EQ(sleeper_velocity[row], expected.record.probe[2].velocity) << step;
    EXPECT_EQ(pad[row], expected.record.pad_force) << step;
    EXPECT_EQ(time[row], expected.record.time) << step;
    EXPECT_EQ(steps[row], step);
  }
  EXPECT_TRUE(h5::has_attribute(h5::open_group(file, "/observables/vehicle_velocity").get(), "dof_names"));

  // Track coordinates, envelopes, maxima, input and provenance.
  EXPECT_EQ(h5::read_doubles(file, "/track/x_rail").size(), 9u);
  EXPECT_EQ(h5::read_doubles(file, "/track/x_sleeper").size(), 5u);
  EXPECT_EQ(h5::read_doubles(file, "/envelopes/max/rail"), std::vector<double>(9, 2e-3));
  EXPECT_EQ(h5::read_doubles(file, "/envelopes/min/rail"), std::vector<double>(9, -1e-4));
  EXPECT_EQ(h5::read_doubles(file, "/envelopes/max/ballast"), std::vector<double>(5, 5e-4));
  h5::Handle maxima = h5::open_group(file, "/maxima");
  EXPECT_EQ(h5::double_attribute(maxima.get(), "rail_midspan_acceleration_m_s2"), 80.0);
  EXPECT_EQ(h5::double_attribute(maxima.get(), "wheel_rail_force_max_N"), 1.1e5);
  EXPECT_EQ(h5::double_attribute(maxima.get(), "static_wheel_load_N"), 97854.75);
  EXPECT_EQ(h5::read_text(file, "/input/text"), provenance().input_text);
  EXPECT_EQ(h5::read_text(file, "/input/effective_config"), provenance().effective_config);
  EXPECT_EQ(h5::read_text(file, "/provenance/command_line"), provenance().command_line);
  h5::Handle origin = h5::open_group(file, "/provenance");
  EXPECT_EQ(h5::string_attribute(origin.get(), "hdf5_version"), h5::library_version());
  EXPECT_FALSE(h5::string_attribute(origin.get(), "git_commit").empty());
  EXPECT_FALSE(h5::string_attribute(origin.get(), "end_time").empty());
  maxima = {};
  origin = {};
  H5Fclose(file);
}

TEST(IoHdf5, AnUnfinishedRunIsMarkedFailedWithWhatItHad) {
  TempDir dir;
  const std::string path = dir.file("broken.h5");
  {
    Hdf5ResultWriter writer(path, provenance(), 16);
    writer.begin(dynamic_layout(1000));
    for (std::int64_t step = 0; step < 40; ++step) writer.step(SyntheticStep(step).record);
    writer.fail("numerical failure: step 40");
  }
  h5::Handle file = h5::open_file(path);
  h5::Handle run = h5::open_group(file.get(), "/run");
  EXPECT_EQ(h5::string_attribute(run.get(), "status"), "failed");
  EXPECT_EQ(h5::string_attribute(run.get(), "failure"), "numerical failure: step 40");
  EXPECT_EQ(h5::int_attribute(run.get(), "steps_written"), 40);  // the buffered steps were flushed
  EXPECT_EQ(h5::read_doubles(file.get(), "/observables/pad_force/value").size(), 40u);

  // Destroyed without end() (an exception unwinding the caller): also "failed".
  const std::string path2 = dir.file("unwound.h5");
  {
    Hdf5ResultWriter writer(path2, provenance());
    writer.begin(dynamic_layout(10));
    writer.step(SyntheticStep(0).record);
  }
  h5::Handle file2 = h5::open_file(path2);
  EXPECT_EQ(h5::string_attribute(h5::open_group(file2.get(), "/run").get(), "status"), "failed");
}

TEST(IoHdf5, InterruptedStatus) {
  TempDir dir;
  const std::string path = dir.file("stopped.h5");
  {
    Hdf5ResultWriter writer(path, provenance());
    writer.begin(dynamic_layout(10));
    writer.step(SyntheticStep(0).record);
    solver::RunSummary summary;
    summary.status = solver::RunStatus::Interrupted;
    summary.steps = 1;
    writer.end(summary);
  }
  h5::Handle file = h5::open_file(path);
  EXPECT_EQ(h5::string_attribute(h5::open_group(file.get(), "/run").get(), "status"), "interrupted");
}

/// Writes steps 0 .. last of the synthetic run with `interval`, `chunk` rows per flush; ends it
/// (Completed), or fails it when `fail` is set.
void write_thinned(const std::string& path, std::int64_t last, std::int64_t interval, std::int64_t chunk,
                   bool fail = false) {
  Hdf5ResultWriter writer(path, provenance(), chunk, interval);
  writer.begin(dynamic_layout(last));
  for (std::int64_t step = 0; step <= last; ++step) writer.step(SyntheticStep(step).record);
  if (fail) {
    writer.fail("numerical failure after step " + std::to_string(last));
  } else {
    solver::RunSummary summary;
    summary.steps = last;
    writer.end(summary);
  }
  writer.close();
}

/// Every row of the file against the synthetic step it claims to be (exact: the writer copies).
void expect_rows_are_steps(const std::string& path, const std::vector<std::int64_t>& steps) {
  h5::Handle file = h5::open_file(path);
  const hid_t f = file.get();
  EXPECT_EQ(h5::int_attribute(h5::open_group(f, "/run").get(), "steps_written"),
            static_cast<std::int64_t>(steps.size()));
  EXPECT_EQ(h5::read_int64s(f, "/observables/wheel_position/step"), steps);
  const std::vector<double> time = h5::read_doubles(f, "/observables/pad_force/time");
  const std::vector<double> force = h5::read_doubles(f, "/observables/contact_force/value");
  const std::vector<double> displacement = h5::read_doubles(f, "/observables/vehicle_displacement/value");
  const std::vector<double> pad = h5::read_doubles(f, "/observables/pad_force/value");
  const std::vector<double> acceleration = h5::read_doubles(f, "/observables/ballast_acceleration/value");
  ASSERT_EQ(time.size(), steps.size());
  ASSERT_EQ(force.size(), steps.size() * kWheels);
  ASSERT_EQ(displacement.size(), steps.size() * kVehicleDofs);
  for (std::size_t row = 0; row < steps.size(); ++row) {
    const SyntheticStep expected(steps[row]);
    EXPECT_EQ(time[row], expected.record.time) << row;
    EXPECT_EQ(pad[row], expected.record.pad_force) << row;
    EXPECT_EQ(acceleration[row], expected.record.probe[3].acceleration) << row;
    for (int w = 0; w < kWheels; ++w) EXPECT_EQ(force[row * kWheels + w], expected.force[w]) << row;
    for (int k = 0; k < kVehicleDofs; ++k)
      EXPECT_EQ(displacement[row * kVehicleDofs + k], expected.displacement[k]) << row;
  }
}

TEST(IoHdf5, RecordIntervalKeepsEveryNthStepStepZeroAndTheLast) {
  TempDir dir;
  // 4 rows per flush, so that kept rows cross flush boundaries. Steps 0 .. 22 every 7: the last
  // step (22) is kept although 22 % 7 != 0; steps 0 .. 21: 21 is kept once.
  write_thinned(dir.file("a.h5"), 22, 7, 4);
  expect_rows_are_steps(dir.file("a.h5"), {0, 7, 14, 21, 22});
  write_thinned(dir.file("b.h5"), 21, 7, 4);
  expect_rows_are_steps(dir.file("b.h5"), {0, 7, 14, 21});
  // A failed (or interrupted) run keeps its last step too; a run of step 0 alone has one row.
  write_thinned(dir.file("c.h5"), 34, 10, 2, true);
  expect_rows_are_steps(dir.file("c.h5"), {0, 10, 20, 30, 34});
  write_thinned(dir.file("d.h5"), 0, 5, 3);
  expect_rows_are_steps(dir.file("d.h5"), {0});
  // A step refused half-copied (a width that does not match the layout) is not kept by fail(),
  // nor is the step it overwrote: the rows are 0 and 7, never a row mixing steps 9 and 10.
  {
    Hdf5ResultWriter writer(dir.file("e.h5"), provenance(), 4, 7);
    writer.begin(dynamic_layout(20));
    for (std::int64_t step = 0; step <= 9; ++step) writer.step(SyntheticStep(step).record);
    SyntheticStep bad(10);
    bad.record.vehicle_velocity = std::span<const double>(bad.velocity.data(), kVehicleDofs - 1);
    EXPECT_THROW(writer.step(bad.record), std::logic_error);
    writer.fail("refused step 10");
  }
  expect_rows_are_steps(dir.file("e.h5"), {0, 7});
  h5::Handle file = h5::open_file(dir.file("a.h5"));
  EXPECT_EQ(h5::int_attribute(h5::open_group(file.get(), "/run").get(), "record_interval"), 7);
}

TEST(IoHdf5, RecordIntervalOneIsTodaysFileBitForBit) {
  TempDir dir;
  constexpr std::int64_t kLast = 2100;  // two whole chunks of 1024 rows and a partial one
  {
    Hdf5ResultWriter writer(dir.file("default.h5"), provenance());  // the writer without the interval
    writer.begin(dynamic_layout(kLast));
    for (std::int64_t step = 0; step <= kLast; ++step) writer.step(SyntheticStep(step).record);
    solver::RunSummary summary;
    summary.steps = kLast;
    writer.end(summary);
  }
  write_thinned(dir.file("one.h5"), kLast, 1, kChunkSteps);
  // Every dataset and attribute (rtol = atol = 0; only /provenance's times and such are skipped).
  const CompareResult result = compare_files(dir.file("default.h5"), dir.file("one.h5"), CompareOptions{});
  EXPECT_TRUE(result.same()) << format_compare_report("default.h5", "one.h5", CompareOptions{}, result);
  EXPECT_GT(result.datasets_compared, 20u);
  std::vector<std::int64_t> every(kLast + 1);
  for (std::int64_t k = 0; k <= kLast; ++k) every[static_cast<std::size_t>(k)] = k;
  expect_rows_are_steps(dir.file("one.h5"), every);
}

TEST(IoHdf5, RecordedRowsAndABadIntervalAreRefused) {
  // steps / interval + 1 rows, + 1 when the last step is not a multiple.
  EXPECT_EQ(recorded_rows(500, 1), 501);
  EXPECT_EQ(recorded_rows(500, 7), 73);  // 0, 7, ..., 497 (72 rows) and 500
  EXPECT_EQ(recorded_rows(21, 7), 4);
  EXPECT_EQ(recorded_rows(0, 7), 1);
  EXPECT_LT(estimate_result_bytes(dynamic_layout(100000), 0, 0, 100),
            estimate_result_bytes(dynamic_layout(100000), 0, 0, 1) / 50);
  TempDir dir;
  for (const std::int64_t interval : {0, -3}) {
    try {
      Hdf5ResultWriter writer(dir.file("bad.h5"), provenance(), kChunkSteps, interval);
      ADD_FAILURE() << "accepted record_interval " << interval;
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(std::string(e.what()), HasSubstr("record_interval = " + std::to_string(interval)));
    }
  }
}

TEST(IoHdf5, StepWidthsMustMatchTheLayout) {
  TempDir dir;
  Hdf5ResultWriter writer(dir.file("w.h5"), provenance());
  solver::RunLayout layout = dynamic_layout(10);
  layout.wheels = 3;  // the synthetic step has 4
  writer.begin(layout);
  EXPECT_THROW(writer.step(SyntheticStep(0).record), std::logic_error);
}

TEST(IoHdf5, UnwritableFileIsAnIoErrorNamingThePath) {
  TempDir dir;
  const std::string path = dir.file("no/such/dir/r.h5");
  try {
    Hdf5ResultWriter writer(path, provenance());
    FAIL() << "created " << path;
  } catch (const IoError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("cannot create file " + path));
    EXPECT_THAT(std::string(e.what()), HasSubstr("No such file or directory"));
  }
}

TEST(IoHdf5, AttributesAreOverwrittenInPlace) {
  TempDir dir;
  h5::Handle file = h5::create_file(dir.file("a.h5"));
  h5::set_attribute(file.get(), "status", "running");
  h5::set_attribute(file.get(), "status", "a much longer status word");
  EXPECT_EQ(h5::string_attribute(file.get(), "status"), "a much longer status word");
  h5::set_attribute(file.get(), "count", std::int64_t{1});
  h5::set_attribute(file.get(), "count", std::int64_t{2});
  EXPECT_EQ(h5::int_attribute(file.get(), "count"), 2);
  h5::set_attribute(file.get(), "count", 2.5);  // another type replaces the attribute
  EXPECT_EQ(h5::double_attribute(file.get(), "count"), 2.5);
}

namespace chunks {

/// The stored bytes of the chunk at `row` of a dataset (the filters' output: data, then checksum).
std::vector<unsigned char> raw_chunk(hid_t dataset, hsize_t row) {
  const std::array<hsize_t, 2> offset{row, 0};
  hsize_t size = 0;
  EXPECT_GE(H5Dget_chunk_storage_size(dataset, offset.data(), &size), 0);
  std::vector<unsigned char> bytes(static_cast<std::size_t>(size));
  std::uint32_t filters = 0;
  EXPECT_GE(H5Dread_chunk(dataset, H5P_DEFAULT, offset.data(), &filters, bytes.data()), 0);
  EXPECT_EQ(filters, 0u);
  return bytes;
}

/// A chunked fletcher32 dataset of `chunk` elements a chunk written by HDF5's own filter.
h5::Handle written_by_hdf5(hid_t file, const std::string& name, hid_t type, const void* data, hsize_t count,
                           hsize_t chunk) {
  h5::Handle space(H5Screate_simple(1, &count, nullptr), "space");
  h5::Handle plist(H5Pcreate(H5P_DATASET_CREATE), "plist");
  H5Pset_chunk(plist.get(), 1, &chunk);
  H5Pset_fletcher32(plist.get());
  h5::Handle dataset(H5Dcreate2(file, name.c_str(), type, space.get(), H5P_DEFAULT, plist.get(), H5P_DEFAULT),
                     "dataset");
  EXPECT_GE(H5Dwrite(dataset.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), 0);
  return dataset;
}

}  // namespace chunks

TEST(IoHdf5, Fletcher32IsTheChecksumHdf5Stores) {
  // Byte counts around the 360-word blocks, odd ones included; bytes random, all 0xff (the largest
  // sums: the 32-bit sums wrap), and zero.
  TempDir dir;
  h5::Handle file = h5::create_file((dir.path() / "fletcher.h5").string());
  std::uint64_t state = 88172645463325252ULL;
  const auto next_byte = [&]() {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return static_cast<unsigned char>(state >> 56);
  };
  int checked = 0;
  for (const hsize_t length : {1, 2, 3, 719, 720, 721, 722, 1441, 8192, 65537}) {
    for (int pattern = 0; pattern < 3; ++pattern) {
      std::vector<unsigned char> bytes(length);
      for (auto& b : bytes) b = pattern == 0 ? next_byte() : pattern == 1 ? 0xff : 0x00;
      std::string name = std::to_string(length);
      name += '_';
      name += std::to_string(pattern);
      h5::Handle dataset =
          chunks::written_by_hdf5(file.get(), name, H5T_NATIVE_UINT8, bytes.data(), length, length);
      const std::vector<unsigned char> stored = chunks::raw_chunk(dataset.get(), 0);
      ASSERT_EQ(stored.size(), length + 4);
      const std::uint32_t expected = static_cast<std::uint32_t>(stored[length]) |
                                     static_cast<std::uint32_t>(stored[length + 1]) << 8 |
                                     static_cast<std::uint32_t>(stored[length + 2]) << 16 |
                                     static_cast<std::uint32_t>(stored[length + 3]) << 24;
      EXPECT_EQ(h5::fletcher32(bytes.data(), bytes.size()), expected) << name;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 30);
}

TEST(IoHdf5, ChunksWrittenDirectlyAreTheChunksHdf5Writes) {
  // Appends that start inside a chunk already stored (HDF5's path: read back, written again),
  // cover whole chunks and end inside one (stored directly, padded) read back as written, and
  // every chunk's stored bytes, checksum and padding included, are those of the same rows written
  // by HDF5's filter.
  TempDir dir;
  h5::Handle file = h5::create_file((dir.path() / "direct.h5").string());
  constexpr std::size_t kChunk = 16, kWidth = 3;
  h5::AppendableDataset direct(file.get(), "direct", h5::AppendableDataset::Type::Double, kWidth, kChunk, 0);
  std::vector<double> all;
  std::size_t row = 0;
  for (const std::size_t rows : {5, 11, 40, 16, 3, 29}) {
    std::vector<double> batch(rows * kWidth);
    for (std::size_t k = 0; k < batch.size(); ++k)
      batch[k] = 1e-3 * static_cast<double>(row * kWidth + k) - 0.7;
    direct.append(batch.data(), rows);
    all.insert(all.end(), batch.begin(), batch.end());
    row += rows;
  }
  ASSERT_EQ(direct.rows(), 104u);
  std::vector<hsize_t> shape;
  EXPECT_EQ(h5::read_doubles(file.get(), "direct", &shape), all);
  EXPECT_EQ(shape, (std::vector<hsize_t>{104, kWidth}));

  const hsize_t count = all.size(), chunk = kChunk * kWidth;
  h5::Handle reference =
      chunks::written_by_hdf5(file.get(), "reference", H5T_NATIVE_DOUBLE, all.data(), count, chunk);
  for (hsize_t first = 0; first < 104; first += kChunk) {
    const std::vector<unsigned char> ours = chunks::raw_chunk(direct.id(), first);
    const std::vector<unsigned char> theirs = chunks::raw_chunk(reference.get(), first * kWidth);
    EXPECT_EQ(ours, theirs) << "chunk at row " << first;
  }
}

}  // namespace
}  // namespace dati::io
