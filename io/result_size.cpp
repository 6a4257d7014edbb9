// The size estimate of a result file, before a run writes it.
#include "io/result_writer.hpp"

#include <algorithm>
#include <cstdint>

namespace dati::io {

std::int64_t recorded_rows(std::int64_t steps, std::int64_t record_interval) {
  if (steps < 0) return 0;
  const std::int64_t interval = std::max<std::int64_t>(record_interval, 1);
  return steps / interval + 1 + (steps % interval != 0 ? 1 : 0);
}

std::int64_t series_chunk_rows(std::int64_t rows, std::int64_t chunk_steps) {
  return std::clamp<std::int64_t>(rows, 1, std::max<std::int64_t>(chunk_steps, 1));
}

std::uint64_t estimate_result_bytes(const solver::RunLayout& layout, std::int64_t snapshots,
                                    std::uint64_t text_bytes, std::int64_t record_interval) {
  const auto rail = static_cast<std::uint64_t>(layout.rail_node_x.size());
  const auto sleepers = static_cast<std::uint64_t>(layout.sleeper_x.size());
  const std::uint64_t field = rail + 2 * sleepers;  // one TrackField
  std::uint64_t values = rail + sleepers;           // /track coordinates
  values += layout.supports.size() * sleepers;      // /track per-sleeper support values
  if (layout.analysis == model::AnalysisType::Static) {
    values += field;
  } else {
    const auto wheels = static_cast<std::uint64_t>(layout.wheels);
    const auto vehicle_dofs = static_cast<std::uint64_t>(layout.vehicle_dofs);
    // step, time, wheel_position, contact_force, rail_deflection_at_wheel, 3 vehicle series, 12
    // probe series, pad and ballast force; the initial state is a row too.
    const std::uint64_t per_step = 2 + 3 * wheels + 3 * vehicle_dofs + 3 * solver::kProbeCount + 2;
    // Whole chunks: an uncompressed file (output.compression = 0) stores the last, partial chunk of
    // each series at its full size.
    const auto rows =
        static_cast<std::uint64_t>(recorded_rows(std::max<std::int64_t>(layout.steps, 0), record_interval));
    const auto chunk =
        static_cast<std::uint64_t>(series_chunk_rows(static_cast<std::int64_t>(rows), kChunkSteps));
    const std::uint64_t stored_rows = (rows + chunk - 1) / chunk * chunk;
    values += stored_rows * per_step + 2 * field + wheels + vehicle_dofs;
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
