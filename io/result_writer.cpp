#include "io/result_writer.hpp"

#include <boost/version.hpp>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <ctime>
#include <stdexcept>
#include <vector>

#include "io/hdf5_file.hpp"
#include "io/version.hpp"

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
  // Where each StepRecord field goes (kNone when not recorded).
  std::size_t wheel_position = kNone, contact_force = kNone;
  std::size_t rail_deflection_at_wheel = kNone;  ///< created at the first step, if the analysis gives it
  bool first_step = true;
  std::size_t vehicle_displacement = kNone, vehicle_velocity = kNone, vehicle_acceleration = kNone;
  std::array<std::array<std::size_t, 3>, solver::kProbeCount> probe{};
  std::size_t pad_force = kNone, ballast_force = kNone;

  std::size_t add_observable(const std::string& name, std::size_t width, const std::string& unit) {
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
    observable.value = h5::AppendableDataset(observable.group.get(), "value",
                                             h5::AppendableDataset::Type::Double, width, chunk_steps);
    h5::set_attribute(observable.value.id(), "unit", unit);
    observable.buffer.assign(chunk_steps * width, 0.0);
    observables.push_back(std::move(observable));
    return observables.size() - 1;
  }

  void create_observables() {
    observables_group = h5::create_group(file.get(), "observables");
    const auto wheels = static_cast<std::size_t>(layout.wheels);
    wheel_position = add_observable("wheel_position", wheels, "m");
    contact_force = add_observable("contact_force", wheels, "N");
    if (layout.vehicle_dofs > 0) {
      const auto dofs = static_cast<std::size_t>(layout.vehicle_dofs);
      vehicle_displacement = add_observable("vehicle_displacement", dofs, "m | rad");
      vehicle_velocity = add_observable("vehicle_velocity", dofs, "m/s | rad/s");
      vehicle_acceleration = add_observable("vehicle_acceleration", dofs, "m/s^2 | rad/s^2");
      for (const std::size_t index : {vehicle_displacement, vehicle_velocity, vehicle_acceleration}) {
        h5::set_attribute(observables[index].group.get(), "dof_names", layout.vehicle_dof_names);
      }
    }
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

  void flush_rows() {
    if (buffered == 0) return;
    steps.append(step_buffer.data(), buffered);
    times.append(time_buffer.data(), buffered);
    for (auto& observable : observables) observable.value.append(observable.buffer.data(), buffered);
    written += static_cast<std::int64_t>(buffered);
    buffered = 0;
    h5::set_attribute(run.get(), "steps_written", written);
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
                                   std::int64_t chunk_steps)
    : impl_(std::make_unique<Impl>()) {
  if (chunk_steps < 1) throw std::invalid_argument("Hdf5ResultWriter: chunk_steps must be >= 1");
  Impl& m = *impl_;
  m.path = path;
  m.chunk_steps = static_cast<std::size_t>(chunk_steps);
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
  h5::set_attribute(p, "start_time", utc_now());
  h5::write_text(p, "command_line", provenance.command_line);

  h5::Handle input = h5::create_group(root, "input");
  h5::set_attribute(input.get(), "name", provenance.input_name);
  h5::write_text(input.get(), "text", provenance.input_text);
  h5::write_text(input.get(), "effective_config", provenance.effective_config);

  m.run = h5::create_group(root, "run");
  h5::set_attribute(m.run.get(), "status", "running");
  h5::set_attribute(m.run.get(), "steps_written", std::int64_t{0});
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
          m.add_observable("rail_deflection_at_wheel", m.observables[m.wheel_position].width, "m");
      const hid_t value[] = {m.observables[m.rail_deflection_at_wheel].value.id()};
      h5::attach_scale(m.times.id(), "time", value, 0);
      h5::set_attribute(
          m.observables[m.rail_deflection_at_wheel].group.get(), "description",
          "rail deflection at each wheel's contact point, with the loaded element's interior compliance");
    }
  }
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
  if (++m.buffered == m.chunk_steps) m.flush_rows();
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
  m.flush_rows();
  m.write_statistics(summary);
  m.write_maxima(summary.maxima);
  h5::set_attribute(m.provenance.get(), "end_time", utc_now());
  h5::set_attribute(m.run.get(), "status", status_word(summary.status));
  h5::flush(m.file.get());
  m.ended = true;
}

void Hdf5ResultWriter::fail(const std::string& reason) noexcept {
  Impl& m = *impl_;
  if (!m.file.valid()) return;
  m.ended = true;
  try {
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

}  // namespace dati::io
