#pragma once
// The HDF5 result file of a run, written as the run goes (layout: docs/results-format.md).
//
//   /h5md                       H5MD metadata: version [1, 1]; creator (dati + version); author
//   /run                        status ("running" -> "completed" | "interrupted" | "failed"),
//                               steps_written (updated at every flush), analysis, solver statistics
//   /provenance                 dati version, git commit, HDF5/Eigen/Boost versions, start/end time,
//                               command_line (dataset)
//   /input/text                 the input file's text; /input/effective_config: --print-config's INI
//   /track/x_rail, /x_sleeper   m, node and sleeper coordinates (dimension scales)
//   /static/{rail,sleeper,ballast}                 m, static deflections (static runs)
//   /observables/<quantity>/{step,time,value}      per-step time series (dynamic runs), H5MD style
//   /envelopes/{max,min}/{rail,sleeper,ballast}    m, max/min over time (dynamic runs)
//   /maxima                     the maxima of the run as attributes (the JSON summary's "max")
//
// Per-step values are buffered and written as whole chunks of `chunk_steps` steps (shuffle +
// deflate + fletcher32); each chunk write is followed by an H5Fflush and a steps_written update, so
// a killed run leaves the file readable up to the last flush. No allocation per step.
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

class Hdf5ResultWriter : public solver::ResultSink {
 public:
  /// Creates (truncates) the file and writes /h5md, /provenance, /input and /run (status
  /// "running"). Throws IoError.
  Hdf5ResultWriter(const std::string& path, const ResultProvenance& provenance,
                   std::int64_t chunk_steps = 1024);
  ~Hdf5ResultWriter() override;
  Hdf5ResultWriter(const Hdf5ResultWriter&) = delete;
  Hdf5ResultWriter& operator=(const Hdf5ResultWriter&) = delete;

  void begin(const solver::RunLayout& layout) override;
  void static_field(const solver::TrackField& field) override;
  void step(const solver::StepRecord& record) override;
  void envelopes(const solver::Envelopes& envelopes) override;
  /// Flushes the buffered steps, writes status, statistics and maxima, and flushes the file.
  void end(const solver::RunSummary& summary) override;

  /// Marks the run failed with `reason` (after flushing what is buffered); never throws.
  void fail(const std::string& reason) noexcept;
  /// Closes the file; throws IoError if the final write fails. Idempotent.
  void close();

  const std::string& path() const;
  std::int64_t steps_written() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Status words of /run/status.
const char* status_word(solver::RunStatus status);

}  // namespace dati::io
