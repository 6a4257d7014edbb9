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
#include "io/result_writer_impl.hpp"
#include "io/version.hpp"
#include "io/xdmf.hpp"

namespace dati::io {

namespace {

std::string eigen_version() {
  return std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
         std::to_string(EIGEN_MINOR_VERSION);
}

std::string boost_version() {
  return std::to_string(BOOST_VERSION / 100000) + "." + std::to_string(BOOST_VERSION / 100 % 1000) + "." +
         std::to_string(BOOST_VERSION % 100);
}

// The versions dati was built against (its headers): CHOLMOD is loaded only by a run that uses it.
std::string suitesparse_version() {
  return std::to_string(SUITESPARSE_MAIN_VERSION) + "." + std::to_string(SUITESPARSE_SUB_VERSION) + "." +
         std::to_string(SUITESPARSE_SUBSUB_VERSION);
}

std::string cholmod_library_version() {
  return std::to_string(CHOLMOD_MAIN_VERSION) + "." + std::to_string(CHOLMOD_SUB_VERSION) + "." +
         std::to_string(CHOLMOD_SUBSUB_VERSION);
}

}  // namespace

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm parts{};
  gmtime_r(&now, &parts);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &parts);
  return text;
}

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

Hdf5ResultWriter::Hdf5ResultWriter(const std::string& path, const ResultProvenance& provenance,
                                   std::int64_t chunk_steps, std::int64_t record_interval, int deflate_level)
    : impl_(std::make_unique<Impl>()) {
  if (deflate_level < 0 || deflate_level > 9) {
    throw std::invalid_argument("Hdf5ResultWriter: deflate_level = " + std::to_string(deflate_level) +
                                ": must be 0..9");
  }
  if (chunk_steps < 1) throw std::invalid_argument("Hdf5ResultWriter: chunk_steps must be >= 1");
  if (record_interval < 1) {
    throw std::invalid_argument("Hdf5ResultWriter: record_interval = " + std::to_string(record_interval) +
                                ": must be >= 1");
  }
  Impl& m = *impl_;
  m.path = path;
  m.chunk_steps = static_cast<std::size_t>(chunk_steps);
  m.record_interval = record_interval;
  m.deflate_level = deflate_level;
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
  h5::Handle x_sleeper = h5::write_vector(track.get(), "x_sleeper", layout.sleeper_x, "m");
  m.write_supports(track.get(), x_sleeper.get());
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

}  // namespace dati::io
