#pragma once
// Internal to the result writer (io/result_writer*.cpp): the state of one Hdf5ResultWriter and
// the operations its translation units share. Not part of the public API (io/result_writer.hpp).

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "io/hdf5_file.hpp"
#include "io/result_writer.hpp"

namespace dati::io {

namespace writer_detail {

constexpr std::size_t kNone = static_cast<std::size_t>(-1);

/// One per-step quantity: /observables/<name>/value, rows of `width` values.
struct Observable {
  std::string name;
  std::size_t width = 1;
  h5::Handle group;
  h5::AppendableDataset value;
  std::vector<double> buffer;  ///< chunk_steps x width, row-major
};

}  // namespace writer_detail

struct Hdf5ResultWriter::Impl {
  using Observable = writer_detail::Observable;
  static constexpr std::size_t kNone = writer_detail::kNone;

  std::string path;
  std::size_t chunk_steps = 1024;
  std::int64_t record_interval = 1;  ///< steps k with k % record_interval == 0 are kept (and the last)
  int deflate_level = 0;             ///< of the appendable series; 0: not compressed
  /// Rows of a time series' HDF5 chunk (io::series_chunk_rows).
  std::size_t series_chunk_rows() const {
    return static_cast<std::size_t>(io::series_chunk_rows(recorded_rows(layout.steps, record_interval),
                                                          static_cast<std::int64_t>(chunk_steps)));
  }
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

  void create_snapshots();
  /// The XDMF file's views of snapshot row `row` (io/xdmf.hpp), created with the row so that they
  /// reach the disk with its regular flushes, before the run's status.
  void add_snapshot_views(std::int64_t row);
  /// The XDMF file of the snapshots so far at `xdmf_path`, referencing the HDF5 file by
  /// `hdf5_name` (nothing when there are none).
  bool write_xdmf_file(const std::string& xdmf_path, const std::string& hdf5_name) const;
  /// A per-step series of `width` columns; `per_column` (per wheel, per vehicle DOF): a table even
  /// with one column, since its second dimension carries a scale.
  std::size_t add_observable(const std::string& name, std::size_t width, const std::string& unit,
                             bool per_column = false);
  void create_observables();
  void copy_row(std::size_t index, std::span<const double> values);
  void copy_value(std::size_t index, double value);
  /// Keeps the pending latest step (the last of the run) as a row.
  void keep_latest();
  void flush_rows();
  void write_field(hid_t group, const solver::TrackField& field);
  /// /track/<support_dataset_name(key)> for every column of layout.supports, with attributes unit
  /// and key, on the sleeper scale `x_sleeper` (nothing when no support key varies).
  void write_supports(hid_t track, hid_t x_sleeper);
  void write_statistics(const solver::RunSummary& summary);
  void write_maxima(const solver::Maxima& maxima);
  h5::Handle exists_or_create(const std::string& name);
};

}  // namespace dati::io
