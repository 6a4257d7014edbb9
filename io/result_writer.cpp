#include "io/result_writer.hpp"

#include <SuiteSparse_config.h>
#include <cholmod.h>
#include <boost/version.hpp>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <stdexcept>
#include <utility>
#include <vector>

#include "io/hdf5_file.hpp"
#include "io/version.hpp"
#include "io/xdmf.hpp"

namespace dati::io {
namespace {

constexpr std::size_t kNone = static_cast<std::size_t>(-1);

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm parts{};
  gmtime_r(&now, &parts);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &parts);
  return text;
}

std::string eigen_version() {
  return std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
         std::to_string(EIGEN_MINOR_VERSION);
}

std::string boost_version() {
  return std::to_string(BOOST_VERSION / 100000) + "." + std::to_string(BOOST_VERSION / 100 % 1000) + "." +
         std::to_string(BOOST_VERSION % 100);
}

std::string suitesparse_version() {
  int version[3] = {0, 0, 0};
  SuiteSparse_version(version);
  return std::to_string(version[0]) + "." + std::to_string(version[1]) + "." + std::to_string(version[2]);
}

std::string cholmod_library_version() {
  int version[3] = {0, 0, 0};
  cholmod_version(version);
  return std::to_string(version[0]) + "." + std::to_string(version[1]) + "." + std::to_string(version[2]);
}

/// Rows of a snapshot chunk: one. Snapshots are appended a row at a time and reach the disk at the
/// next flush; a chunk of several rows would be rewritten (recompressed, moved) at every flush, and
/// HDF5 may reuse the space it frees before the chunk index that still points there is on disk, so
/// a kill in that window would leave earlier snapshots unreadable. A chunk written once is never
/// moved. (Overhead: one chunk index entry, ~40 bytes, per row and dataset.)
constexpr std::size_t kSnapshotChunkRows = 1;

/// An index dimension scale 0 .. count-1 (int64) named `name` in `parent`.
h5::Handle index_scale(hid_t parent, const std::string& name, std::int64_t count, const std::string& what) {
  const hsize_t size = static_cast<hsize_t>(std::max<std::int64_t>(count, 0));
  h5::Handle space(H5Screate_simple(1, &size, nullptr), "create a dataspace for " + name);
  h5::Handle dataset(
      H5Dcreate2(parent, name.c_str(), H5T_NATIVE_INT64, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      "create dataset " + name);
  std::vector<std::int64_t> index(size);
  for (std::size_t i = 0; i < index.size(); ++i) index[i] = static_cast<std::int64_t>(i);
  if (size > 0) {
    h5::check(H5Dwrite(dataset.get(), H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, index.data()),
              "write dataset " + name);
  }
  h5::set_attribute(dataset.get(), "description", what);
  h5::attach_scale(dataset.get(), name, {}, 0);
  return dataset;
}

/// A small 2-D dataset written at once, contiguous (mesh data for XDMF).
void write_matrix(hid_t parent, const std::string& name, hid_t type, std::size_t rows, std::size_t columns,
                  const void* data) {
  const hsize_t dims[2] = {rows, columns};
  h5::Handle space(H5Screate_simple(2, dims, nullptr), "create a dataspace for " + name);
  h5::Handle dataset(
      H5Dcreate2(parent, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      "create dataset " + name);
  if (rows * columns > 0) {
    h5::check(H5Dwrite(dataset.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write dataset " + name);
  }
}

/// One per-step quantity: /observables/<name>/value, rows of `width` values.
struct Observable {
  std::string name;
  std::size_t width = 1;
  h5::Handle group;
  h5::AppendableDataset value;
  std::vector<double> buffer;  ///< chunk_steps x width, row-major
};

}  // namespace

const char* status_word(solver::RunStatus status) {
  switch (status) {
    case solver::RunStatus::Completed:
      return "completed";
    case solver::RunStatus::Interrupted:
      return "interrupted";
    case solver::RunStatus::Failed:
      return "failed";
  }
  return "failed";
}

struct Hdf5ResultWriter::Impl {
  std::string path;
  std::size_t chunk_steps = 1024;
  std::int64_t record_interval = 1;  ///< steps k with k % record_interval == 0 are kept (and the last)
  h5::Handle file;
  h5::Handle run;
  h5::Handle provenance;
  solver::RunLayout layout;
  bool begun = false;
  bool ended = false;

  // Per-step series.
  h5::Handle observables_group;
  h5::AppendableDataset steps;
  h5::AppendableDataset times;
  std::vector<std::int64_t> step_buffer;
  std::vector<double> time_buffer;
  std::vector<Observable> observables;
  std::size_t buffered = 0;  ///< rows in the buffers
  std::int64_t written = 0;  ///< rows in the file
  /// The buffers' row `buffered` holds the latest step, which was not kept (step % record_interval
  /// != 0): it is kept when no step follows (end, fail), since the last step is always recorded.
  bool latest_pending = false;
  // Where each StepRecord field goes (kNone when not recorded).
  std::size_t wheel_position = kNone, contact_force = kNone;
  std::size_t rail_deflection_at_wheel = kNone;  ///< created at the first step, if the analysis gives it
  bool first_step = true;
  std::size_t vehicle_displacement = kNone, vehicle_velocity = kNone, vehicle_acceleration = kNone;
  std::array<std::array<std::size_t, 3>, solver::kProbeCount> probe{};
  std::size_t pad_force = kNone, ballast_force = kNone;
  h5::Handle wheel_scale, vehicle_dof_scale;  ///< /train/wheel, /train/vehicle_dof

  // Snapshots (created at the first one).
  h5::Handle snapshots_group;
  h5::AppendableDataset snapshot_steps, snapshot_times, snapshot_rail, snapshot_sleeper, snapshot_ballast;
  std::vector<double> snapshot_time_values;  ///< s, every snapshot row so far (for the XDMF file)
  std::int64_t snapshot_rows = 0;

  void create_snapshots() {
    const std::size_t rail_nodes = layout.rail_node_x.size();
    const std::size_t sleepers = layout.sleeper_x.size();
    snapshots_group = h5::create_group(file.get(), "snapshots");
    const hid_t g = snapshots_group.get();
    h5::set_attribute(
        g, "description",
        "the deflection (m, positive downward) of every rail node, sleeper (rail seat) and ballast "
        "mass every [output] snapshot_interval steps; rows are snapshots");
    snapshot_steps =
        h5::AppendableDataset(g, "step", h5::AppendableDataset::Type::Int64, 1, kSnapshotChunkRows);
    snapshot_times =
        h5::AppendableDataset(g, "time", h5::AppendableDataset::Type::Double, 1, kSnapshotChunkRows);
    h5::set_attribute(snapshot_times.id(), "unit", "s");
    snapshot_rail = h5::AppendableDataset(g, "rail", h5::AppendableDataset::Type::Double, rail_nodes,
                                          kSnapshotChunkRows, h5::AppendableDataset::Shape::Table);
    snapshot_sleeper = h5::AppendableDataset(g, "sleeper", h5::AppendableDataset::Type::Double, sleepers,
                                             kSnapshotChunkRows);
    snapshot_ballast = h5::AppendableDataset(g, "ballast", h5::AppendableDataset::Type::Double, sleepers,
                                             kSnapshotChunkRows);
    for (const hid_t id : {snapshot_rail.id(), snapshot_sleeper.id(), snapshot_ballast.id()})
      h5::set_attribute(id, "unit", "m");
    const hid_t by_time[] = {snapshot_steps.id(), snapshot_rail.id(), snapshot_sleeper.id(),
                             snapshot_ballast.id()};
    h5::attach_scale(snapshot_times.id(), "time", by_time, 0);
    h5::Handle x_rail = h5::open_dataset(file.get(), "/track/x_rail");
    h5::Handle x_sleeper = h5::open_dataset(file.get(), "/track/x_sleeper");
    const hid_t on_rail[] = {snapshot_rail.id()};
    const hid_t on_sleepers[] = {snapshot_sleeper.id(), snapshot_ballast.id()};
    h5::attach_scale(x_rail.get(), "x_rail", on_rail, 1);
    h5::attach_scale(x_sleeper.get(), "x_sleeper", on_sleepers, 1);

    // The mesh the XDMF file draws (io/xdmf.hpp): points (x, 0, z) and their connectivity.
    h5::Handle mesh = h5::create_group(g, "mesh");
    h5::set_attribute(
        mesh.get(), "description",
        "display mesh for the XDMF file: rail polyline at z = 0, sleepers and ballast as points "
        "below it (m)");
    std::vector<double> points(3 * std::max(rail_nodes, sleepers), 0.0);
    for (std::size_t i = 0; i < rail_nodes; ++i) points[3 * i] = layout.rail_node_x[i];
    write_matrix(mesh.get(), "rail_points", H5T_NATIVE_DOUBLE, rail_nodes, 3, points.data());
    for (const auto& [name, depth] :
         {std::pair{"sleeper_points", kSleeperDrawDepth}, std::pair{"ballast_points", kBallastDrawDepth}}) {
      for (std::size_t i = 0; i < sleepers; ++i) {
        points[3 * i] = layout.sleeper_x[i];
        points[3 * i + 1] = 0.0;
        points[3 * i + 2] = -depth;
      }
      write_matrix(mesh.get(), name, H5T_NATIVE_DOUBLE, sleepers, 3, points.data());
    }
    std::vector<std::int64_t> connectivity(2 * std::max<std::size_t>(rail_nodes, 1));
    for (std::size_t i = 0; i + 1 < rail_nodes; ++i) {
      connectivity[2 * i] = static_cast<std::int64_t>(i);
      connectivity[2 * i + 1] = static_cast<std::int64_t>(i + 1);
    }
    write_matrix(mesh.get(), "rail_segments", H5T_NATIVE_INT64, rail_nodes > 0 ? rail_nodes - 1 : 0, 2,
                 connectivity.data());
    for (std::size_t i = 0; i < sleepers; ++i) connectivity[i] = static_cast<std::int64_t>(i);
    connectivity.resize(std::max<std::size_t>(sleepers, 1));
    write_matrix(mesh.get(), "point_vertices", H5T_NATIVE_INT64, sleepers, 1, connectivity.data());
    create_snapshot_view_groups(mesh.get());
  }

  /// The XDMF file's views of snapshot row `row` (io/xdmf.hpp), created with the row so that they
  /// reach the disk with its regular flushes, before the run's status.
  void add_snapshot_views(std::int64_t row) {
    create_snapshot_row_views(file.get(), row, static_cast<std::int64_t>(layout.rail_node_x.size()),
                              static_cast<std::int64_t>(layout.sleeper_x.size()));
  }

  /// The XDMF file of the snapshots so far at `xdmf_path`, referencing the HDF5 file by
  /// `hdf5_name` (nothing when there are none).
  bool write_xdmf_file(const std::string& xdmf_path, const std::string& hdf5_name) const {
    if (snapshot_rows == 0) return false;
    XdmfSnapshots description;
    description.hdf5_file_name = hdf5_name;
    description.rail_nodes = static_cast<std::int64_t>(layout.rail_node_x.size());
    description.sleepers = static_cast<std::int64_t>(layout.sleeper_x.size());
    description.times = snapshot_time_values;
    io::write_xdmf(xdmf_path, description);
    return true;
  }

  /// A per-step series of `width` columns; `per_column` (per wheel, per vehicle DOF): a table even
  /// with one column, since its second dimension carries a scale.
  std::size_t add_observable(const std::string& name, std::size_t width, const std::string& unit,
                             bool per_column = false) {
    Observable observable;
    observable.name = name;
    observable.width = width;
    observable.group = h5::create_group(observables_group.get(), name);
    if (observables.empty()) {
      // The first observable owns step and time; the others link to them (H5MD allows shared
      // step/time datasets as hard links).
      steps = h5::AppendableDataset(observable.group.get(), "step", h5::AppendableDataset::Type::Int64, 1,
                                    chunk_steps);
      times = h5::AppendableDataset(observable.group.get(), "time", h5::AppendableDataset::Type::Double, 1,
                                    chunk_steps);
      h5::set_attribute(times.id(), "unit", "s");
    } else {
      h5::hard_link(steps.id(), observable.group.get(), "step");
      h5::hard_link(times.id(), observable.group.get(), "time");
    }
    observable.value = h5::AppendableDataset(
        observable.group.get(), "value", h5::AppendableDataset::Type::Double, width, chunk_steps,
        per_column ? h5::AppendableDataset::Shape::Table : h5::AppendableDataset::Shape::ByWidth);
    h5::set_attribute(observable.value.id(), "unit", unit);
    observable.buffer.assign(chunk_steps * width, 0.0);
    observables.push_back(std::move(observable));
    return observables.size() - 1;
  }

  void create_observables() {
    observables_group = h5::create_group(file.get(), "observables");
    const auto wheels = static_cast<std::size_t>(layout.wheels);
    wheel_position = add_observable("wheel_position", wheels, "m", true);
    contact_force = add_observable("contact_force", wheels, "N", true);
    if (layout.vehicle_dofs > 0) {
      const auto dofs = static_cast<std::size_t>(layout.vehicle_dofs);
      vehicle_displacement = add_observable("vehicle_displacement", dofs, "m | rad", true);
      vehicle_velocity = add_observable("vehicle_velocity", dofs, "m/s | rad/s", true);
      vehicle_acceleration = add_observable("vehicle_acceleration", dofs, "m/s^2 | rad/s^2", true);
      for (const std::size_t index : {vehicle_displacement, vehicle_velocity, vehicle_acceleration}) {
        h5::set_attribute(observables[index].group.get(), "dof_names", layout.vehicle_dof_names);
      }
    }
    // The second dimension of the per-wheel and per-DOF series: index scales in /train.
    h5::Handle train = h5::create_group(file.get(), "train");
    wheel_scale = index_scale(train.get(), "wheel", layout.wheels, "wheel index, leading wheel first");
    if (layout.vehicle_dofs > 0) {
      vehicle_dof_scale = index_scale(train.get(), "vehicle_dof", layout.vehicle_dofs,
                                      "vehicle DOF index; attribute names names each");
      h5::set_attribute(vehicle_dof_scale.get(), "names", layout.vehicle_dof_names);
      std::vector<hid_t> per_dof;
      for (const std::size_t index : {vehicle_displacement, vehicle_velocity, vehicle_acceleration})
        per_dof.push_back(observables[index].value.id());
      h5::attach_scale(vehicle_dof_scale.get(), "vehicle_dof", per_dof, 1);
    }
    const hid_t per_wheel[] = {observables[wheel_position].value.id(), observables[contact_force].value.id()};
    h5::attach_scale(wheel_scale.get(), "wheel", per_wheel, 1);
    const char* quantity[3] = {"displacement", "velocity", "acceleration"};
    const char* unit[3] = {"m", "m/s", "m/s^2"};
    for (int p = 0; p < solver::kProbeCount; ++p) {
      for (int q = 0; q < 3; ++q) {
        probe[static_cast<std::size_t>(p)][static_cast<std::size_t>(q)] =
            add_observable(std::string(solver::kProbeNames[p]) + "_" + quantity[q], 1, unit[q]);
      }
    }
    pad_force = add_observable("pad_force", 1, "N");
    ballast_force = add_observable("ballast_force", 1, "N");
    h5::set_attribute(observables[pad_force].group.get(), "description",
                      "rail-sleeper (pad) force at the probe sleeper, positive in compression");
    h5::set_attribute(observables[ballast_force].group.get(), "description",
                      "sleeper-ballast force at the probe sleeper, positive in compression");
    // time is the dimension scale of every value's first dimension.
    std::vector<hid_t> values;
    for (const auto& observable : observables) values.push_back(observable.value.id());
    values.push_back(steps.id());
    h5::attach_scale(times.id(), "time", values, 0);
    step_buffer.assign(chunk_steps, 0);
    time_buffer.assign(chunk_steps, 0.0);
  }

  void copy_row(std::size_t index, std::span<const double> values) {
    if (index == kNone) return;
    Observable& observable = observables[index];
    if (values.size() != observable.width) {
      throw std::logic_error("Hdf5ResultWriter: " + observable.name + " has " +
                             std::to_string(values.size()) + " values in a step, the layout announced " +
                             std::to_string(observable.width));
    }
    std::copy(values.begin(), values.end(),
              observable.buffer.begin() + static_cast<std::ptrdiff_t>(buffered * observable.width));
  }

  void copy_value(std::size_t index, double value) { observables[index].buffer[buffered] = value; }

  /// Keeps the pending latest step (the last of the run) as a row.
  void keep_latest() {
    if (!latest_pending) return;
    latest_pending = false;
    ++buffered;  // < chunk_steps before: every full buffer is flushed at once
  }

  void flush_rows() {
    if (buffered == 0) return;
    steps.append(step_buffer.data(), buffered);
    times.append(time_buffer.data(), buffered);
    for (auto& observable : observables) observable.value.append(observable.buffer.data(), buffered);
    written += static_cast<std::int64_t>(buffered);
    buffered = 0;
    // Two flushes: first the rows (chunks, chunk index, extents), then the counts that vouch for
    // them. A kill during the first leaves the old counts, whose rows are untouched (whole chunks
    // are only ever added); only a kill during the second, one small object header, or a chunk
    // index node split in the first can leave counts that the data does not back, which
    // check_result_file (io/result_check.hpp) detects.
    h5::flush(file.get());
    h5::set_attribute(run.get(), "steps_written", written);
    h5::set_attribute(run.get(), "snapshots_written", snapshot_rows);
    h5::flush(file.get());
  }

  void write_field(hid_t group, const solver::TrackField& field) {
    h5::Handle x_rail = h5::open_dataset(file.get(), "/track/x_rail");
    h5::Handle x_sleeper = h5::open_dataset(file.get(), "/track/x_sleeper");
    h5::Handle rail = h5::write_vector(group, "rail", field.rail, "m");
    h5::Handle sleeper = h5::write_vector(group, "sleeper", field.sleeper, "m");
    h5::Handle ballast = h5::write_vector(group, "ballast", field.ballast, "m");
    const hid_t on_rail[] = {rail.get()};
    const hid_t on_sleepers[] = {sleeper.get(), ballast.get()};
    h5::attach_scale(x_rail.get(), "x_rail", on_rail, 0);
    h5::attach_scale(x_sleeper.get(), "x_sleeper", on_sleepers, 0);
  }

  void write_statistics(const solver::RunSummary& summary) {
    const auto& s = summary.solver;
    const hid_t r = run.get();
    h5::set_attribute(r, "solver", s.name);
    h5::set_attribute(r, "solver_dofs", static_cast<std::int64_t>(s.dofs));
    h5::set_attribute(r, "max_front", static_cast<std::int64_t>(s.max_front));
    h5::set_attribute(r, "predicted_factor_bytes", static_cast<std::int64_t>(s.predicted_factor_bytes));
    h5::set_attribute(r, "factor_bytes", static_cast<std::int64_t>(s.factor_bytes));
    h5::set_attribute(r, "scratch_bytes_written", static_cast<std::int64_t>(s.scratch_bytes_written));
    h5::set_attribute(r, "scratch_bytes_read", static_cast<std::int64_t>(s.scratch_bytes_read));
    h5::set_attribute(r, "analyze_seconds", s.analyze_seconds);
    h5::set_attribute(r, "factorize_seconds", s.factorize_seconds);
    h5::set_attribute(r, "solve_seconds", s.solve_seconds);
    h5::set_attribute(r, "solves", static_cast<std::int64_t>(s.solves));
    h5::set_attribute(r, "steps", static_cast<std::int64_t>(summary.steps));
    h5::set_attribute(r, "wall_seconds", summary.wall_seconds);
    if (summary.window.windowed) {  // the active-window step (docs/dynamics.md section 10)
      h5::set_attribute(r, "window_mean_dofs", summary.window.mean_dofs);
      h5::set_attribute(r, "window_largest_dofs", summary.window.largest_dofs);
      h5::set_attribute(r, "window_largest_dropped", summary.window.largest_dropped);
    }
  }

  void write_maxima(const solver::Maxima& maxima) {
    h5::Handle group = exists_or_create("maxima");
    const hid_t g = group.get();
    for (int p = 0; p < solver::kProbeCount; ++p) {
      const std::string name = solver::kProbeNames[p];
      h5::set_attribute(g, name + "_displacement_m", maxima.probe[p].displacement);
      h5::set_attribute(g, name + "_velocity_m_s", maxima.probe[p].velocity);
      h5::set_attribute(g, name + "_acceleration_m_s2", maxima.probe[p].acceleration);
    }
    h5::set_attribute(g, "wheel_rail_force_max_N", maxima.wheel_rail_force_max);
    h5::set_attribute(g, "wheel_rail_force_min_N", maxima.wheel_rail_force_min);
    h5::set_attribute(g, "rail_sleeper_force_N", maxima.rail_sleeper_force);
    h5::set_attribute(g, "sleeper_ballast_force_N", maxima.sleeper_ballast_force);
    h5::set_attribute(g, "static_wheel_load_N", layout.static_wheel_load);
  }

  h5::Handle exists_or_create(const std::string& name) {
    return h5::exists(file.get(), name) ? h5::open_group(file.get(), name)
                                        : h5::create_group(file.get(), name);
  }
};

Hdf5ResultWriter::Hdf5ResultWriter(const std::string& path, const ResultProvenance& provenance,
                                   std::int64_t chunk_steps, std::int64_t record_interval)
    : impl_(std::make_unique<Impl>()) {
  if (chunk_steps < 1) throw std::invalid_argument("Hdf5ResultWriter: chunk_steps must be >= 1");
  if (record_interval < 1) {
    throw std::invalid_argument("Hdf5ResultWriter: record_interval = " + std::to_string(record_interval) +
                                ": must be >= 1");
  }
  Impl& m = *impl_;
  m.path = path;
  m.chunk_steps = static_cast<std::size_t>(chunk_steps);
  m.record_interval = record_interval;
  m.file = h5::create_file(path);
  const hid_t root = m.file.get();

  h5::Handle h5md = h5::create_group(root, "h5md");
  const std::int64_t version[2] = {1, 1};
  h5::set_attribute(h5md.get(), "version", std::span<const std::int64_t>(version, 2));
  h5::Handle creator = h5::create_group(h5md.get(), "creator");
  h5::set_attribute(creator.get(), "name", "dati");
  h5::set_attribute(creator.get(), "version", kVersion);
  h5::Handle author = h5::create_group(h5md.get(), "author");
  const char* user = std::getenv("USER");
  h5::set_attribute(author.get(), "name", user && *user ? user : "unknown");

  m.provenance = h5::create_group(root, "provenance");
  const hid_t p = m.provenance.get();
  h5::set_attribute(p, "dati_version", kVersion);
  h5::set_attribute(p, "git_commit", kGitCommit);
  h5::set_attribute(p, "hdf5_version", h5::library_version());
  h5::set_attribute(p, "eigen_version", eigen_version());
  h5::set_attribute(p, "boost_version", boost_version());
  h5::set_attribute(p, "suitesparse_version", suitesparse_version());
  h5::set_attribute(p, "cholmod_version", cholmod_library_version());
  h5::set_attribute(p, "start_time", utc_now());
  h5::write_text(p, "command_line", provenance.command_line);

  h5::Handle input = h5::create_group(root, "input");
  h5::set_attribute(input.get(), "name", provenance.input_name);
  h5::write_text(input.get(), "text", provenance.input_text);
  h5::write_text(input.get(), "effective_config", provenance.effective_config);

  m.run = h5::create_group(root, "run");
  h5::set_attribute(m.run.get(), "status", "running");
  h5::set_attribute(m.run.get(), "steps_written", std::int64_t{0});
  h5::set_attribute(m.run.get(), "snapshots_written", std::int64_t{0});
  h5::set_attribute(m.run.get(), "flush_interval_steps", chunk_steps);
  h5::set_attribute(m.run.get(), "record_interval", record_interval);
  h5::flush(root);
}

Hdf5ResultWriter::~Hdf5ResultWriter() {
  if (impl_ && impl_->file.valid() && !impl_->ended) fail("the run ended before its results were complete");
}

void Hdf5ResultWriter::begin(const solver::RunLayout& layout) {
  Impl& m = *impl_;
  if (m.begun) throw std::logic_error("Hdf5ResultWriter::begin called twice");
  m.begun = true;
  m.layout = layout;
  const hid_t r = m.run.get();
  const bool dynamic = layout.analysis == model::AnalysisType::Dynamic;
  h5::set_attribute(r, "analysis", dynamic ? "dynamic" : "static");
  h5::set_attribute(r, "dofs", static_cast<std::int64_t>(layout.dofs));
  h5::set_attribute(r, "wheels", static_cast<std::int64_t>(layout.wheels));
  h5::set_attribute(r, "vehicle_dofs", static_cast<std::int64_t>(layout.vehicle_dofs));
  h5::set_attribute(r, "time_step", layout.time_step);
  h5::set_attribute(r, "steps_planned", static_cast<std::int64_t>(layout.steps));
  h5::set_attribute(r, "static_wheel_load", layout.static_wheel_load);

  h5::Handle track = h5::create_group(m.file.get(), "track");
  h5::write_vector(track.get(), "x_rail", layout.rail_node_x, "m");
  h5::write_vector(track.get(), "x_sleeper", layout.sleeper_x, "m");
  h5::set_attribute(track.get(), "probe_sleeper", static_cast<std::int64_t>(layout.probe_sleeper));
  h5::set_attribute(track.get(), "probe_midspan_x", layout.probe_midspan_x);
  if (dynamic) m.create_observables();
  h5::flush(m.file.get());
}

void Hdf5ResultWriter::static_field(const solver::TrackField& field) {
  Impl& m = *impl_;
  h5::Handle group = h5::create_group(m.file.get(), "static");
  m.write_field(group.get(), field);
}

void Hdf5ResultWriter::step(const solver::StepRecord& record) {
  Impl& m = *impl_;
  if (m.observables.empty()) throw std::logic_error("Hdf5ResultWriter::step before begin of a dynamic run");
  if (m.first_step) {
    // An optional series: recorded when the analysis gives it (known from the first step, before
    // anything is written).
    m.first_step = false;
    if (!record.rail_deflection_at_wheel.empty()) {
      m.rail_deflection_at_wheel =
          m.add_observable("rail_deflection_at_wheel", m.observables[m.wheel_position].width, "m", true);
      const hid_t value[] = {m.observables[m.rail_deflection_at_wheel].value.id()};
      h5::attach_scale(m.times.id(), "time", value, 0);
      h5::attach_scale(m.wheel_scale.get(), "wheel", value, 1);
      h5::set_attribute(
          m.observables[m.rail_deflection_at_wheel].group.get(), "description",
          "rail deflection at each wheel's contact point, with the loaded element's interior compliance");
    }
  }
  // This step overwrites row `buffered`: a pending step there is gone (even if a copy below throws,
  // so that fail() never keeps a row of two steps).
  m.latest_pending = false;
  m.copy_row(m.wheel_position, record.wheel_position);
  m.copy_row(m.contact_force, record.contact_force);
  m.copy_row(m.rail_deflection_at_wheel, record.rail_deflection_at_wheel);
  m.copy_row(m.vehicle_displacement, record.vehicle_displacement);
  m.copy_row(m.vehicle_velocity, record.vehicle_velocity);
  m.copy_row(m.vehicle_acceleration, record.vehicle_acceleration);
  for (std::size_t p = 0; p < solver::kProbeCount; ++p) {
    m.copy_value(m.probe[p][0], record.probe[p].displacement);
    m.copy_value(m.probe[p][1], record.probe[p].velocity);
    m.copy_value(m.probe[p][2], record.probe[p].acceleration);
  }
  m.copy_value(m.pad_force, record.pad_force);
  m.copy_value(m.ballast_force, record.ballast_force);
  m.step_buffer[m.buffered] = record.step;
  m.time_buffer[m.buffered] = record.time;
  // Every step is copied into row `buffered`; only the kept ones advance it, so a step not kept
  // stays there until the next step overwrites it, or the run ends and keep_latest() keeps it.
  m.latest_pending = record.step % m.record_interval != 0;
  if (!m.latest_pending && ++m.buffered == m.chunk_steps) m.flush_rows();
}

void Hdf5ResultWriter::snapshot(std::int64_t step, double time, const solver::TrackField& field) {
  Impl& m = *impl_;
  if (!m.begun) throw std::logic_error("Hdf5ResultWriter::snapshot before begin");
  if (field.rail.size() != m.layout.rail_node_x.size() || field.sleeper.size() != m.layout.sleeper_x.size() ||
      field.ballast.size() != m.layout.sleeper_x.size()) {
    throw std::logic_error(
        "Hdf5ResultWriter::snapshot: a field of " + std::to_string(field.rail.size()) + "/" +
        std::to_string(field.sleeper.size()) + "/" + std::to_string(field.ballast.size()) +
        " values (rail/sleeper/ballast), the layout has " + std::to_string(m.layout.rail_node_x.size()) +
        " rail nodes and " + std::to_string(m.layout.sleeper_x.size()) + " sleepers");
  }
  if (!m.snapshots_group.valid()) m.create_snapshots();
  m.snapshot_steps.append(&step, 1);
  m.snapshot_times.append(&time, 1);
  m.snapshot_rail.append(field.rail.data(), 1);
  m.snapshot_sleeper.append(field.sleeper.data(), 1);
  m.snapshot_ballast.append(field.ballast.data(), 1);
  m.snapshot_time_values.push_back(time);
  m.add_snapshot_views(m.snapshot_rows);
  ++m.snapshot_rows;
}

void Hdf5ResultWriter::envelopes(const solver::Envelopes& envelopes) {
  Impl& m = *impl_;
  h5::Handle group = h5::create_group(m.file.get(), "envelopes");
  h5::Handle max = h5::create_group(group.get(), "max");
  h5::Handle min = h5::create_group(group.get(), "min");
  m.write_field(max.get(), envelopes.max);
  m.write_field(min.get(), envelopes.min);
}

void Hdf5ResultWriter::end(const solver::RunSummary& summary) {
  Impl& m = *impl_;
  m.keep_latest();
  m.flush_rows();
  m.write_statistics(summary);
  m.write_maxima(summary.maxima);
  h5::set_attribute(m.provenance.get(), "end_time", utc_now());
  h5::set_attribute(m.run.get(), "snapshots_written", m.snapshot_rows);
  h5::flush(m.file.get());
  // The status last, alone in its flush: a kill before it leaves "running", never a "completed"
  // file whose other metadata is not on disk.
  h5::set_attribute(m.run.get(), "status", status_word(summary.status));
  h5::flush(m.file.get());
  m.ended = true;
}

void Hdf5ResultWriter::fail(const std::string& reason) noexcept {
  Impl& m = *impl_;
  if (!m.file.valid()) return;
  m.ended = true;
  try {
    m.keep_latest();
    m.flush_rows();
  } catch (...) {
    // The data may be what failed; the status below is still worth trying.
  }
  try {
    h5::set_attribute(m.run.get(), "status", "failed");
    h5::set_attribute(m.run.get(), "failure", reason);
    h5::set_attribute(m.provenance.get(), "end_time", utc_now());
    h5::flush(m.file.get());
  } catch (...) {
    // Nothing more can be done for this file; the caller reports the original failure.
  }
}

void Hdf5ResultWriter::close() {
  Impl& m = *impl_;
  if (!m.file.valid()) return;
  if (!m.ended) fail("closed before the run ended");
  m.observables.clear();
  m.steps = {};
  m.times = {};
  m.wheel_scale = {};
  m.vehicle_dof_scale = {};
  m.snapshot_steps = {};
  m.snapshot_times = {};
  m.snapshot_rail = {};
  m.snapshot_sleeper = {};
  m.snapshot_ballast = {};
  m.snapshots_group = {};
  m.observables_group = {};
  m.run = {};
  m.provenance = {};
  m.file.close();
}

const std::string& Hdf5ResultWriter::path() const {
  return impl_->path;
}

std::int64_t Hdf5ResultWriter::steps_written() const {
  return impl_->written;
}

std::int64_t Hdf5ResultWriter::snapshots_written() const {
  return impl_->snapshot_rows;
}

bool Hdf5ResultWriter::write_xdmf(const std::string& xdmf_path, const std::string& hdf5_name) const {
  return impl_->write_xdmf_file(xdmf_path, hdf5_name);
}

std::int64_t recorded_rows(std::int64_t steps, std::int64_t record_interval) {
  if (steps < 0) return 0;
  const std::int64_t interval = std::max<std::int64_t>(record_interval, 1);
  return steps / interval + 1 + (steps % interval != 0 ? 1 : 0);
}

std::uint64_t estimate_result_bytes(const solver::RunLayout& layout, std::int64_t snapshots,
                                    std::uint64_t text_bytes, std::int64_t record_interval) {
  const auto rail = static_cast<std::uint64_t>(layout.rail_node_x.size());
  const auto sleepers = static_cast<std::uint64_t>(layout.sleeper_x.size());
  const std::uint64_t field = rail + 2 * sleepers;  // one TrackField
  std::uint64_t values = rail + sleepers;           // /track coordinates
  if (layout.analysis == model::AnalysisType::Static) {
    values += field;
  } else {
    const auto wheels = static_cast<std::uint64_t>(layout.wheels);
    const auto vehicle_dofs = static_cast<std::uint64_t>(layout.vehicle_dofs);
    // step, time, wheel_position, contact_force, rail_deflection_at_wheel, 3 vehicle series, 12
    // probe series, pad and ballast force; the initial state is a row too.
    const std::uint64_t per_step = 2 + 3 * wheels + 3 * vehicle_dofs + 3 * solver::kProbeCount + 2;
    const auto rows =
        static_cast<std::uint64_t>(recorded_rows(std::max<std::int64_t>(layout.steps, 0), record_interval));
    values += rows * per_step + 2 * field + wheels + vehicle_dofs;
    if (snapshots > 0) {
      values += static_cast<std::uint64_t>(snapshots) * (2 + field);
      values += 3 * rail + 2 * 3 * sleepers;           // mesh points
      std::uint64_t ints = 2 * (rail - 1) + sleepers;  // mesh connectivity
      values += ints;
    }
  }
  return 8 * values + text_bytes + kMetadataAllowanceBytes;
}

}  // namespace dati::io
