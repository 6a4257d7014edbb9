// The per-step buffering: rows of every series kept in memory, appended a chunk at a time.
#include "io/result_writer.hpp"

#include <algorithm>
#include <span>
#include <stdexcept>
#include <string>

#include "io/result_writer_impl.hpp"

namespace dati::io {

void Hdf5ResultWriter::Impl::copy_row(std::size_t index, std::span<const double> values) {
  if (index == kNone) return;
  Observable& observable = observables[index];
  if (values.size() != observable.width) {
    throw std::logic_error("Hdf5ResultWriter: " + observable.name + " has " + std::to_string(values.size()) +
                           " values in a step, the layout announced " + std::to_string(observable.width));
  }
  std::copy(values.begin(), values.end(),
            observable.buffer.begin() + static_cast<std::ptrdiff_t>(buffered * observable.width));
}

void Hdf5ResultWriter::Impl::copy_value(std::size_t index, double value) {
  observables[index].buffer[buffered] = value;
}

void Hdf5ResultWriter::Impl::keep_latest() {
  if (!latest_pending) return;
  latest_pending = false;
  ++buffered;  // < chunk_steps before: every full buffer is flushed at once
}

void Hdf5ResultWriter::Impl::flush_rows() {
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

}  // namespace dati::io
