// The result file's layout: the groups, the per-step series and their scales, the snapshot datasets
// and mesh, the statistics and maxima attributes.
#include "io/result_writer.hpp"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "io/hdf5_file.hpp"
#include "io/result_writer_impl.hpp"
#include "io/xdmf.hpp"

namespace dati::io {

using writer_detail::kNone;
using writer_detail::Observable;

namespace {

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

}  // namespace

void Hdf5ResultWriter::Impl::create_snapshots() {
  const std::size_t rail_nodes = layout.rail_node_x.size();
  const std::size_t sleepers = layout.sleeper_x.size();
  snapshots_group = h5::create_group(file.get(), "snapshots");
  const hid_t g = snapshots_group.get();
  h5::set_attribute(
      g, "description",
      "the deflection (m, positive downward) of every rail node, sleeper (rail seat) and ballast "
      "mass every [output] snapshot_interval steps; rows are snapshots");
  snapshot_steps = h5::AppendableDataset(g, "step", h5::AppendableDataset::Type::Int64, 1, kSnapshotChunkRows,
                                         deflate_level);
  snapshot_times = h5::AppendableDataset(g, "time", h5::AppendableDataset::Type::Double, 1,
                                         kSnapshotChunkRows, deflate_level);
  h5::set_attribute(snapshot_times.id(), "unit", "s");
  snapshot_rail =
      h5::AppendableDataset(g, "rail", h5::AppendableDataset::Type::Double, rail_nodes, kSnapshotChunkRows,
                            deflate_level, h5::AppendableDataset::Shape::Table);
  snapshot_sleeper = h5::AppendableDataset(g, "sleeper", h5::AppendableDataset::Type::Double, sleepers,
                                           kSnapshotChunkRows, deflate_level);
  snapshot_ballast = h5::AppendableDataset(g, "ballast", h5::AppendableDataset::Type::Double, sleepers,
                                           kSnapshotChunkRows, deflate_level);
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
  h5::set_attribute(mesh.get(), "description",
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
  create_snapshot_view_groups(mesh.get(), layout.planned_snapshots);
}

void Hdf5ResultWriter::Impl::add_snapshot_views(std::int64_t row) {
  create_snapshot_row_views(file.get(), row, static_cast<std::int64_t>(layout.rail_node_x.size()),
                            static_cast<std::int64_t>(layout.sleeper_x.size()));
}

bool Hdf5ResultWriter::Impl::write_xdmf_file(const std::string& xdmf_path,
                                             const std::string& hdf5_name) const {
  if (snapshot_rows == 0) return false;
  XdmfSnapshots description;
  description.hdf5_file_name = hdf5_name;
  description.rail_nodes = static_cast<std::int64_t>(layout.rail_node_x.size());
  description.sleepers = static_cast<std::int64_t>(layout.sleeper_x.size());
  description.times = snapshot_time_values;
  for (const solver::SupportColumn& column : layout.supports)
    description.sleeper_attributes.emplace_back(column.key, "/track/" + support_dataset_name(column.key));
  io::write_xdmf(xdmf_path, description);
  return true;
}

std::size_t Hdf5ResultWriter::Impl::add_observable(const std::string& name, std::size_t width,
                                                   const std::string& unit, bool per_column) {
  Observable observable;
  observable.name = name;
  observable.width = width;
  observable.group = h5::create_group(observables_group.get(), name);
  if (observables.empty()) {
    // The first observable owns step and time; the others link to them (H5MD allows shared
    // step/time datasets as hard links).
    steps = h5::AppendableDataset(observable.group.get(), "step", h5::AppendableDataset::Type::Int64, 1,
                                  series_chunk_rows(), deflate_level);
    times = h5::AppendableDataset(observable.group.get(), "time", h5::AppendableDataset::Type::Double, 1,
                                  series_chunk_rows(), deflate_level);
    h5::set_attribute(times.id(), "unit", "s");
  } else {
    h5::hard_link(steps.id(), observable.group.get(), "step");
    h5::hard_link(times.id(), observable.group.get(), "time");
  }
  observable.value = h5::AppendableDataset(
      observable.group.get(), "value", h5::AppendableDataset::Type::Double, width, series_chunk_rows(),
      deflate_level,
      per_column ? h5::AppendableDataset::Shape::Table : h5::AppendableDataset::Shape::ByWidth);
  h5::set_attribute(observable.value.id(), "unit", unit);
  observable.buffer.assign(chunk_steps * width, 0.0);
  observables.push_back(std::move(observable));
  return observables.size() - 1;
}

void Hdf5ResultWriter::Impl::create_observables() {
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

void Hdf5ResultWriter::Impl::write_field(hid_t group, const solver::TrackField& field) {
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

std::string support_dataset_name(const std::string& key) {
  std::string name = key;
  std::replace(name.begin(), name.end(), '.', '_');
  return name;
}

void Hdf5ResultWriter::Impl::write_supports(hid_t track, hid_t x_sleeper) {
  if (layout.supports.empty()) return;  // a uniform track: the file as it always was
  std::vector<h5::Handle> columns;
  std::vector<hid_t> ids;
  for (const solver::SupportColumn& column : layout.supports) {
    if (column.values.size() != layout.sleeper_x.size()) {
      throw std::logic_error("RunLayout::supports: " + column.key + " has " +
                             std::to_string(column.values.size()) + " values for " +
                             std::to_string(layout.sleeper_x.size()) + " sleepers");
    }
    h5::Handle dataset =
        h5::write_vector(track, support_dataset_name(column.key), column.values, column.unit);
    h5::set_attribute(dataset.get(), "key", column.key);
    h5::set_attribute(
        dataset.get(), "description",
        column.key == "sleeper_spacing"
            ? std::string("the length of the bay after every sleeper (the last sleeper: the bay "
                          "before it); /track/x_sleeper holds the positions")
            : "the value of " + column.key + " at every sleeper, before any [defect.N] factor");
    ids.push_back(dataset.get());
    columns.push_back(std::move(dataset));
  }
  h5::attach_scale(x_sleeper, "x_sleeper", ids, 0);
}

void Hdf5ResultWriter::Impl::write_statistics(const solver::RunSummary& summary) {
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

void Hdf5ResultWriter::Impl::write_maxima(const solver::Maxima& maxima) {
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

h5::Handle Hdf5ResultWriter::Impl::exists_or_create(const std::string& name) {
  return h5::exists(file.get(), name) ? h5::open_group(file.get(), name) : h5::create_group(file.get(), name);
}

}  // namespace dati::io
