#pragma once
// The HDF5 result file of a run, written as the run goes (layout: docs/results-format.md).
//
//   /h5md                       H5MD metadata: version [1, 1]; creator (dati + version); author
//   /run                        status ("running" -> "completed" | "interrupted" | "failed"),
//                               steps_written (rows), snapshots_written (updated at every flush),
//                               flush_interval_steps (rows), record_interval, analysis, solver
//                               statistics
//   /provenance                 dati version, git commit, HDF5/Eigen/Boost/SuiteSparse/CHOLMOD
//                               versions, start/end time, command_line (dataset)
//   /input/text                 the input file's text; /input/effective_config: --print-config's INI
//   /track/x_rail, /x_sleeper   m, node and sleeper coordinates (dimension scales)
//   /track/<key>                the per-sleeper values of each support key that varies along the
//                               track (RunLayout::supports), named by support_dataset_name; absent
//                               when none varies
//   /train/wheel, /vehicle_dof  indices: the dimension scales of the per-wheel and per-DOF columns
//   /static/{rail,sleeper,ballast}                 m, static deflections (static runs)
//   /observables/<quantity>/{step,time,value}      per-step time series (dynamic runs), H5MD style
//   /snapshots/{step,time,rail,sleeper,ballast}    the whole track every [output] snapshot_interval
//                                                  steps (snapshots x n), and /snapshots/mesh (XDMF)
//   /envelopes/{max,min}/{rail,sleeper,ballast}    m, max/min over time (dynamic runs)
//   /maxima                     the maxima of the run as attributes (the JSON summary's "max")
// Every dimension of every observable, snapshot and field dataset has a dimension scale attached.
// Beside the file, <file stem>.xmf (io/xdmf.hpp) describes the snapshots for ParaView; the command
// line has it written (write_xdmf) at the end of a run that took snapshots (also an interrupted or
// failed one), under the name the result file is published with (io/output_files.hpp).
//
// The time series keep the steps k with k % record_interval == 0 ([output] record_interval; step 0
// always) and the last step handed over (known at end() or fail()); the writer decides this alone,
// the analysis hands it every step (the maxima, envelopes and summary, computed in solver/, cover
// them all). Kept steps are buffered and written as whole chunks of `chunk_steps` rows (shuffle +
// deflate + fletcher32); after each chunk the file is flushed, then steps_written and
// snapshots_written are updated and flushed, so the counts on disk never run ahead of the rows.
// After a kill the file is readable up to the last flush, or detectably incomplete (HDF5 1.10
// without SWMR promises nothing; check_result_file() in io/result_check.hpp tells which). Snapshots
// are appended as they come (one row, one chunk each: never rewritten) and reach the disk with the
// next flush. The final status is written alone in the last flush. No allocation per step.
//
// Errors: every HDF5 failure throws IoError naming the file. If the run fails or the writer is
// destroyed before end(), fail() / the destructor mark the file "failed" where still possible.

#include <cstdint>
#include <memory>
#include <string>

#include "solver/results.hpp"

namespace dati::io {

/// What the file records about where the run came from.
struct ResultProvenance {
  std::string input_name;        ///< the input file's path, or "embedded:paper-ice2.ini"
  std::string input_text;        ///< its text
  std::string effective_config;  ///< format_config of the parsed configuration
  std::string command_line;      ///< the full command line, for provenance
};

/// Rows of the time series per chunk and per flush: what a kill loses at most (kept rows).
inline constexpr std::int64_t kChunkSteps = 1024;

class Hdf5ResultWriter : public solver::ResultSink {
 public:
  /// Creates (truncates) the file and writes /h5md, /provenance, /input and /run (status
  /// "running", record_interval). `chunk_steps` rows per chunk and per flush (>= 1), every
  /// `record_interval`-th step kept (>= 1), the series deflated at `deflate_level` (0..9; 0: not
  /// compressed). Throws IoError; std::invalid_argument for a bad count or level.
  Hdf5ResultWriter(const std::string& path, const ResultProvenance& provenance,
                   std::int64_t chunk_steps = kChunkSteps, std::int64_t record_interval = 1,
                   int deflate_level = 0);
  ~Hdf5ResultWriter() override;
  Hdf5ResultWriter(const Hdf5ResultWriter&) = delete;
  Hdf5ResultWriter& operator=(const Hdf5ResultWriter&) = delete;

  void begin(const solver::RunLayout& layout) override;
  void static_field(const solver::TrackField& field) override;
  void step(const solver::StepRecord& record) override;
  /// Appends one row to /snapshots (created at the first call). Field sizes must match the layout.
  void snapshot(std::int64_t step, double time, const solver::TrackField& field) override;
  void envelopes(const solver::Envelopes& envelopes) override;
  /// Flushes the buffered steps, writes status, statistics and maxima, and flushes the file.
  void end(const solver::RunSummary& summary) override;

  /// Marks the run failed with `reason` (after flushing what is buffered); never throws.
  void fail(const std::string& reason) noexcept;
  /// Closes the file; throws IoError if the final write fails. Idempotent.
  void close();

  const std::string& path() const;
  /// Rows of the time series on disk (recorded steps, not time steps).
  std::int64_t steps_written() const;
  std::int64_t snapshots_written() const;
  /// Writes the XDMF description of the snapshots (io/xdmf.hpp) to `xdmf_path`, naming the HDF5
  /// file `hdf5_name` (its file name once the run's outputs are in place); false, and nothing
  /// written, when the run took no snapshots. Also after close(). Throws IoError.
  bool write_xdmf(const std::string& xdmf_path, const std::string& hdf5_name) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The dataset under /track of the per-sleeper values of support key `key` (the input's name,
/// "pad.stiffness"): the key with every '.' replaced by '_' ("pad_stiffness").
std::string support_dataset_name(const std::string& key);

/// The current UTC time, ISO 8601 ("2026-12-25T04:15:00Z"), for the files' provenance.
std::string utc_now();

/// Status words of /run/status.
const char* status_word(solver::RunStatus status);

/// Upper bound of the result file's size, bytes, for `dati run --dry-run`: every dataset the writer
/// creates for `layout` (recorded_rows(layout.steps, record_interval) rows of time series, rounded
/// up to whole chunks of series_chunk_rows(rows, kChunkSteps) rows, `snapshots` snapshot rows, fields, texts
/// of `text_bytes`) at 8 bytes a value before compression, plus a fixed allowance for HDF5 metadata
/// (kMetadataAllowanceBytes). Deflate (output.compression > 0) usually makes the file smaller; it is
/// never larger.
std::uint64_t estimate_result_bytes(const solver::RunLayout& layout, std::int64_t snapshots,
                                    std::uint64_t text_bytes, std::int64_t record_interval = 1);
/// Rows of the time series of a run of `steps` time steps (steps 0 .. steps) keeping every
/// `record_interval`-th step and the last: steps / record_interval + 1, plus 1 when the last step is
/// not a multiple of the interval.
std::int64_t recorded_rows(std::int64_t steps, std::int64_t record_interval);
/// Rows of a time series' HDF5 chunk: `chunk_steps`, or the `rows` the run records when fewer (an
/// uncompressed chunk is stored whole); at least 1.
std::int64_t series_chunk_rows(std::int64_t rows, std::int64_t chunk_steps);
inline constexpr std::uint64_t kMetadataAllowanceBytes = 256 * 1024;

}  // namespace dati::io
