#include "io/result_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <system_error>
#include <vector>

#include "io/errors.hpp"
#include "io/hdf5_file.hpp"
#include "io/result_writer.hpp"

namespace dati::io {
namespace {

herr_t collect_name(hid_t, const char* name, const H5L_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}

/// The names of the links in a group, in name order.
std::vector<std::string> members(hid_t group, const std::string& name) {
  std::vector<std::string> names;
  hsize_t index = 0;
  h5::check(H5Literate(group, H5_INDEX_NAME, H5_ITER_INC, &index, collect_name, &names), "list " + name);
  return names;
}

/// What is checked of the values of one dataset, beyond reading them.
enum class Order { None, StepsFromZero, IncreasingTimes };

/// Reads rows [0, rows) of a 1-D or 2-D dataset in blocks (fletcher32 checked by HDF5), after
/// checking its extent and that every chunk over those rows is allocated. Throws IoError naming the
/// dataset (the caller adds the file).
class RowChecker {
 public:
  void check(hid_t parent, const std::string& name, std::int64_t rows, Order order) {
    if (rows <= 0) return;
    if (!h5::exists(parent, name)) throw IoError(name + ": missing");
    h5::Handle dataset = h5::open_dataset(parent, name);
    h5::Handle space(H5Dget_space(dataset.get()), "read the shape of " + name);
    const std::vector<hsize_t> shape = h5::dimensions(space.get(), name);
    const int rank = static_cast<int>(shape.size());
    if (rank < 1 || rank > 2) throw IoError(name + ": rank " + std::to_string(rank) + ", expected 1 or 2");
    h5::check_dataset_size(dataset.get(), name);
    const hsize_t dims[2] = {shape[0], rank == 2 ? shape[1] : 1};
    const auto wanted = static_cast<hsize_t>(rows);
    if (dims[0] < wanted) {
      throw IoError(name + ": " + std::to_string(dims[0]) + " rows, /run says " + std::to_string(rows) +
                    " are on disk");
    }
    check_chunks(dataset.get(), name, rank, wanted);

    const hsize_t width = rank == 2 ? dims[1] : 1;
    const hsize_t block_rows = std::max<hsize_t>(1, kCheckBlockValues / std::max<hsize_t>(width, 1));
    double last = 0.0;
    for (hsize_t first = 0; first < wanted; first += block_rows) {
      const hsize_t count_rows = std::min(block_rows, wanted - first);
      const hsize_t start[2] = {first, 0};
      const hsize_t count[2] = {count_rows, width};
      h5::Handle selection(H5Scopy(space.get()), "copy the dataspace of " + name);
      h5::check(H5Sselect_hyperslab(selection.get(), H5S_SELECT_SET, start, nullptr, count, nullptr),
                "select rows of " + name);
      h5::Handle memory(H5Screate_simple(rank, count, nullptr), "create a dataspace for " + name);
      values_.resize(count_rows * width);  // grows to one block at most, then reused
      h5::check(H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, memory.get(), selection.get(), H5P_DEFAULT,
                        values_.data()),
                "read rows " + std::to_string(first) + " .. " + std::to_string(first + count_rows - 1) +
                    " of " + name);
      if (order == Order::None) continue;
      for (hsize_t i = 0; i < count_rows; ++i) {
        const double value = values_[i];
        const hsize_t row = first + i;
        const bool first_row = row == 0;
        const bool good = order == Order::StepsFromZero ? (first_row ? value == 0.0 : value > last)
                                                        : std::isfinite(value) && (first_row || value > last);
        if (!good) {
          throw IoError(name + ": row " + std::to_string(row) + " is " + std::to_string(value) +
                        (order == Order::StepsFromZero ? ", expected steps increasing from 0"
                                                       : ", expected finite times increasing"));
        }
        last = value;
      }
    }
  }

 private:
  /// Every chunk over rows [0, rows) has file space (a missing one reads as the fill value 0).
  static void check_chunks(hid_t dataset, const std::string& name, int rank, hsize_t rows) {
    h5::Handle plist(H5Dget_create_plist(dataset), "read the creation properties of " + name);
    if (H5Pget_layout(plist.get()) != H5D_CHUNKED) return;  // contiguous: written at once
    hsize_t chunk[2] = {1, 1};
    if (H5Pget_chunk(plist.get(), rank, chunk) < 0 || chunk[0] == 0)
      throw IoError(name + ": cannot read its chunk size");
    for (hsize_t first = 0; first < rows; first += chunk[0]) {
      const hsize_t offset[2] = {first, 0};
      unsigned filter_mask = 0;
      haddr_t address = HADDR_UNDEF;
      hsize_t size = 0;
      h5::check(H5Dget_chunk_info_by_coord(dataset, offset, &filter_mask, &address, &size),
                "locate the chunk at row " + std::to_string(first) + " of " + name);
      if (address == HADDR_UNDEF || size == 0) {
        throw IoError(name + ": the chunk at row " + std::to_string(first) + " was never written");
      }
    }
  }

  std::vector<double> values_;  ///< one block, reused across datasets
};

std::int64_t integer_or(hid_t object, const std::string& name, std::int64_t missing) {
  return h5::has_attribute(object, name) ? h5::int_attribute(object, name) : missing;
}

}  // namespace

namespace {

/// Throws ConfigError when the open file is HDF5 but no dati result (no /h5md/creator of name
/// "dati"); IoError when that cannot be read.
void check_creator(hid_t file, const std::string& path) {
  const std::string not_dati = path + ": not a dati result file: ";
  if (!h5::exists(file, "/h5md/creator")) throw ConfigError(not_dati + "an HDF5 file without /h5md/creator");
  h5::Handle creator = h5::open_group(file, "/h5md/creator");
  if (!h5::has_attribute(creator.get(), "name"))
    throw ConfigError(not_dati + "an HDF5 file whose /h5md/creator has no name");
  const std::string name = h5::string_attribute(creator.get(), "name");
  if (name != "dati") {
    std::string shown = name.substr(0, 40);
    for (char& c : shown)
      if (static_cast<unsigned char>(c) < 0x20) c = ' ';
    throw ConfigError(not_dati + "an HDF5 file written by \"" + shown +
                      "\" (/h5md/creator name), expected \"dati\"");
  }
}

}  // namespace

std::vector<TrackSupport> read_track_supports(hid_t file, const std::string& path) {
  std::vector<TrackSupport> supports;
  std::string where = "/track";
  try {
    if (!h5::exists(file, "/track")) return supports;
    h5::Handle track = h5::open_group(file, "/track");
    std::int64_t sleepers = -1;  // read when the first column is found
    for (const std::string& name : members(track.get(), "/track")) {
      if (name == "x_rail" || name == "x_sleeper") continue;
      where = "/track/" + name;
      h5::Handle object(H5Oopen(track.get(), name.c_str(), H5P_DEFAULT), "open " + where);
      if (!h5::has_attribute(object.get(), "key")) continue;
      TrackSupport column;
      column.dataset = where;
      column.key = h5::string_attribute(object.get(), "key");
      if (support_dataset_name(column.key) != name) {
        throw IoError("key \"" + column.key.substr(0, 40) + "\" is not the key of this dataset");
      }
      if (!h5::has_attribute(object.get(), "unit")) throw IoError("no unit attribute");
      column.unit = h5::string_attribute(object.get(), "unit");
      column.values = h5::read_vector(track.get(), name);
      if (sleepers < 0) {
        where = "/track/x_sleeper";
        if (!h5::exists(track.get(), "x_sleeper")) throw IoError("missing");
        h5::Handle x(H5Dopen2(track.get(), "x_sleeper", H5P_DEFAULT), "open " + where);
        h5::Handle space(H5Dget_space(x.get()), "read the shape of " + where);
        const std::vector<hsize_t> dims = h5::dimensions(space.get(), where);
        if (dims.size() != 1) throw IoError("rank " + std::to_string(dims.size()) + ", expected 1");
        sleepers = static_cast<std::int64_t>(std::min<hsize_t>(dims[0], INT64_MAX));
        where = column.dataset;
      }
      if (static_cast<std::int64_t>(column.values.size()) != sleepers) {
        throw IoError(std::to_string(column.values.size()) + " values, /track/x_sleeper has " +
                      std::to_string(sleepers) + " sleepers");
      }
      supports.push_back(std::move(column));
    }
  } catch (const IoError& e) {
    throw IoError(path + ": damaged result file: " + where + ": " + e.what());
  }
  return supports;
}

h5::Handle open_result_file(const std::string& path) {
  std::error_code error;
  const bool regular = std::filesystem::is_regular_file(path, error);
  if (regular && !h5::is_hdf5(path)) {
    throw ConfigError(
        path + ": not a dati result file: not an HDF5 file (no HDF5 signature" +
        (std::filesystem::file_size(path, error) == 0 ? std::string(": empty") : std::string()) + ")");
  }
  h5::Handle file;
  try {
    file = h5::open_file(path);
  } catch (const IoError& e) {
    if (!regular) throw;  // missing, a directory: as HDF5 says
    const std::string message = e.what();
    if (message.find("unable to lock file") != std::string::npos) {
      throw IoError(message + " (another process has it open for writing: a run still going?)");
    }
    throw IoError(message +
                  " (the file exists and is HDF5: damaged or left incomplete, e.g. by a run killed while it "
                  "wrote)");
  }
  try {
    check_creator(file.get(), path);
  } catch (const IoError& e) {
    throw IoError(path + ": damaged result file: " + e.what());
  }
  return file;
}

ResultFileState check_result_file(hid_t file, const std::string& path) {
  ResultFileState state;
  bool has_run = false;
  try {
    has_run = h5::exists(file, "/run");
  } catch (const IoError& e) {
    throw IoError(path + ": damaged result file: " + e.what());
  }
  if (!has_run) throw IoError(path + ": damaged result file (no /run group)");
  const std::string incomplete =
      path + ": incomplete result file (status running: the run was killed or is still being written): ";
  try {
    h5::Handle run = h5::open_group(file, "/run");
    state.status = h5::has_attribute(run.get(), "status") ? h5::string_attribute(run.get(), "status") : "";
    state.steps_written = integer_or(run.get(), "steps_written", 0);
    state.snapshots_written = integer_or(run.get(), "snapshots_written", 0);
  } catch (const IoError& e) {
    throw IoError(path + ": damaged result file: unreadable /run group: " + e.what());
  }
  state.ended = state.status != "running";
  if (state.status.empty()) throw IoError(path + ": damaged result file (/run has no status)");
  if (state.ended) return state;

  try {
    if (state.steps_written < 0 || state.snapshots_written < 0) {
      throw IoError("/run: steps_written = " + std::to_string(state.steps_written) +
                    ", snapshots_written = " + std::to_string(state.snapshots_written));
    }
    RowChecker rows;
    if (state.steps_written > 0) {
      if (!h5::exists(file, "/observables")) throw IoError("/observables: missing");
      h5::Handle observables = h5::open_group(file, "/observables");
      const std::vector<std::string> names = members(observables.get(), "/observables");
      if (names.empty()) throw IoError("/observables: empty");
      // step and time are one pair of datasets, hard-linked into every observable: checked once.
      const std::string first = "/observables/" + names.front();
      rows.check(file, first + "/step", state.steps_written, Order::StepsFromZero);
      rows.check(file, first + "/time", state.steps_written, Order::IncreasingTimes);
      for (const auto& name : names) {
        rows.check(file, "/observables/" + name + "/value", state.steps_written, Order::None);
      }
    }
    if (state.snapshots_written > 0) {
      rows.check(file, "/snapshots/step", state.snapshots_written, Order::StepsFromZero);
      rows.check(file, "/snapshots/time", state.snapshots_written, Order::IncreasingTimes);
      for (const char* field : {"rail", "sleeper", "ballast"}) {
        rows.check(file, std::string("/snapshots/") + field, state.snapshots_written, Order::None);
      }
    }
  } catch (const IoError& e) {
    throw IoError(incomplete + e.what());
  }
  (void)read_track_supports(file, path);  // written and flushed with the layout, before any step
  return state;
}

}  // namespace dati::io
