#pragma once
// Is a result file whole? The readers of result files (`dati info`, `report`, `compare`) ask this
// first, so that a file left by a killed run is either read up to its last flush or refused with
// one line naming it, never a crash and never garbage taken for data.
//
// A run that ended (status completed, interrupted or failed) closed its file in order: nothing to
// check beyond what reading it checks (fletcher32 on every chunk). A run that did not end (status
// "running": killed, crashed, or still being written) left the file as its last H5Fflush left it,
// unless the kill came during a flush, or HDF5 had evicted metadata between two flushes: HDF5 1.10
// without SWMR promises nothing then. So for such a file every time series (/observables/*/value,
// step, time) and every snapshot dataset is checked up to the rows /run says are on disk
// (steps_written, snapshots_written):
//   - the dataset exists and has at least that many rows;
//   - every chunk holding those rows is allocated (an unallocated one would read as zeros);
//   - the rows read back, fletcher32 checked (in blocks of at most kCheckBlockValues values);
//   - step starts at 0 and increases, time is finite and increases;
//   - the per-sleeper support values under /track, if any, read as read_track_supports says.
// Cost: one read of the recorded rows of an unfinished file; nothing for a finished one.

#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

#include "io/hdf5_file.hpp"

namespace dati::io {

/// Values read at a time per dataset by check_result_file.
inline constexpr std::uint64_t kCheckBlockValues = std::uint64_t{1} << 20;

/// What check_result_file found.
struct ResultFileState {
  std::string status;                  ///< /run status: running, completed, interrupted, failed
  bool ended = false;                  ///< the run ended in order (any status but "running")
  std::int64_t steps_written = 0;      ///< rows of every time series that are on disk
  std::int64_t snapshots_written = 0;  ///< rows of /snapshots that are on disk
};

/// One column of per-sleeper support values in a result file: /track/<name> with attribute `key`
/// (written when a support key varies along the track; docs/results-format.md).
struct TrackSupport {
  std::string dataset;         ///< "/track/pad_stiffness"
  std::string key;             ///< the input key, "pad.stiffness"
  std::string unit;            ///< SI unit, "N/m"
  std::vector<double> values;  ///< one per sleeper
};

/// Every dataset of /track that has an attribute `key`, in name order, each checked: a 1-D float
/// dataset of as many values as /track/x_sleeper, its key a string whose dataset name
/// (support_dataset_name, io/result_writer.hpp) is the dataset's, its unit a string. Empty when the
/// file has no /track or no such dataset (a uniform track). Throws IoError "<path>: damaged result
/// file: /track/<name>: <what is wrong>".
std::vector<TrackSupport> read_track_supports(hid_t file, const std::string& path);

/// Opens a result file for reading. Throws ConfigError "<path>: not a dati result file: ..." for a
/// regular file without an HDF5 signature, or an HDF5 file without /h5md/creator name "dati";
/// IoError naming the file otherwise; when it exists and is HDF5 but HDF5 cannot open it, the
/// message says why that may be: locked by a writer (a run still going), or damaged or incomplete
/// (a run killed during a flush can leave it so). (docs/results-format.md, "Reading damaged or
/// foreign files".)
h5::Handle open_result_file(const std::string& path);

/// Checks the open result file `file` (named `path` in messages) as described above. Throws
/// IoError "<path>: damaged result file ..." (no /run, no status, /run unreadable) or "<path>:
/// incomplete result file (status running: the run was killed or is still being written):
/// <dataset>: <what is wrong>".
ResultFileState check_result_file(hid_t file, const std::string& path);

}  // namespace dati::io
