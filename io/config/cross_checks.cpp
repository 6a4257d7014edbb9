// The checks that involve several keys (internal.hpp check_cross_keys), one function per topic, in
// the order they run. Each refuses through Origins: the key to change, where it was set, its value
// and what is allowed.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "io/config/internal.hpp"
#include "model/irregularity.hpp"
#include "model/rail_irregularities.hpp"
#include "model/track.hpp"
#include "model/train.hpp"
#include "model/wheel_defects.hpp"
#include "solver/dynamic_analysis.hpp"

namespace dati::io::config_detail {
namespace {

/// A length computed from the keys ((sleepers - 1) * sleeper_spacing): 10 significant digits, so
/// that 83 * 0.55 shows as 45.65, not 45.650000000000006.
std::string format_length(double metres) {
  std::ostringstream text;
  text << std::setprecision(10) << metres;
  return text.str();
}

/// A count (of DOFs, steps, sleepers) computed in double: an integer below 1e15, else 1.2e+20.
std::string format_count(double count) {
  if (count < 1e15) return std::to_string(static_cast<std::int64_t>(count));
  std::ostringstream text;
  text << std::setprecision(3) << count;
  return text.str();
}

/// time.newmark_beta against time.newmark_gamma.
void check_integrator(const Config& c, const Origins& where) {
  // Newmark: unconditional stability of the average-acceleration family (gamma >= 1/2 is a key rule).
  const double beta_min = 0.25 * (0.5 + c.time.newmark_gamma) * (0.5 + c.time.newmark_gamma);
  if (c.time.newmark_beta < beta_min * (1.0 - 1e-12)) {
    where.refuse(
        "time.newmark_beta", format_real(c.time.newmark_beta),
        "expected >= (1/2 + newmark_gamma)^2 / 4 = " + format_real(beta_min) +
            " for unconditional stability (time.newmark_gamma = " + format_real(c.time.newmark_gamma) + ")");
  }
}

/// rail.damping_* as a pair of Rayleigh ratios.
void check_rail_damping(const Config& c, const Origins& where) {
  // Rail Rayleigh damping: two distinct frequencies and non-negative coefficients.
  const auto& rail = c.rail;
  if (rail.damping_ratio_1 > 0.0 || rail.damping_ratio_2 > 0.0) {
    if (!(rail.damping_frequency_2 > rail.damping_frequency_1)) {
      where.refuse(
          "rail.damping_frequency_2", format_real(rail.damping_frequency_2),
          "expected > rail.damping_frequency_1 = " + format_real(rail.damping_frequency_1) + " (Hz)");
    }
    const double w1 = rail.damping_frequency_1, w2 = rail.damping_frequency_2;  // the 2 pi cancels in signs
    if (rail.damping_ratio_2 * w2 < rail.damping_ratio_1 * w1) {
      where.refuse("rail.damping_ratio_2", format_real(rail.damping_ratio_2),
                   "gives a negative stiffness-proportional coefficient; expected >= damping_ratio_1 * "
                   "damping_frequency_1 / damping_frequency_2 = " +
                       format_real(rail.damping_ratio_1 * w1 / w2));
    }
    if (rail.damping_ratio_1 * w2 < rail.damping_ratio_2 * w1) {
      where.refuse("rail.damping_ratio_2", format_real(rail.damping_ratio_2),
                   "gives a negative mass-proportional coefficient; expected <= damping_ratio_1 * "
                   "damping_frequency_2 / damping_frequency_1 = " +
                       format_real(rail.damping_ratio_1 * w2 / w1));
    }
  }
}

/// The vehicle's keys against vehicle.model, and its geometry.
void check_train(const Config& c, const Origins& where) {
  // The train.
  const auto& v = c.vehicle;
  if (v.model == model::VehicleModel::MovingForce) {
    if (v.wheel_loads.empty()) {
      where.refuse("vehicle.wheel_loads", "",
                   "empty; vehicle.model = moving-force needs at least one load (N)");
    }
    if (v.wheel_offsets.size() != v.wheel_loads.size()) {
      where.refuse("vehicle.wheel_offsets", field_text(c, "vehicle.wheel_offsets"),
                   std::to_string(v.wheel_offsets.size()) + " offsets for " +
                       std::to_string(v.wheel_loads.size()) +
                       " vehicle.wheel_loads; expected one offset (m) per load");
    }
  } else {
    if (!v.wheel_loads.empty()) {
      where.refuse("vehicle.wheel_loads", field_text(c, "vehicle.wheel_loads"),
                   "only used with vehicle.model = moving-force; expected empty for half-car");
    }
    if (!v.wheel_offsets.empty()) {
      where.refuse("vehicle.wheel_offsets", field_text(c, "vehicle.wheel_offsets"),
                   "only used with vehicle.model = moving-force; expected empty for half-car");
    }
    if (!(v.wheelbase < v.bogie_spacing)) {
      where.refuse(
          "vehicle.wheelbase", format_real(v.wheelbase),
          "expected < vehicle.bogie_spacing = " + format_real(v.bogie_spacing) + " (m): the bogies overlap");
    }
    if (v.count > 1 && !(v.length > v.bogie_spacing + v.wheelbase)) {
      where.refuse("vehicle.length", format_real(v.length),
                   "expected > vehicle.bogie_spacing + vehicle.wheelbase = " +
                       format_real(v.bogie_spacing + v.wheelbase) + " (m): consecutive vehicles overlap");
    }
  }
}

/// output.file and output.summary.
void check_outputs(const Config& c, const Origins& where) {
  // Outputs.
  if (!c.output.summary.empty() && c.output.summary == c.output.file) {
    where.refuse("output.summary", c.output.summary, "the same path as output.file; expected another file");
  }
}

/// Every [irregularity.N] as model/ builds it, and where it lies against the track.
void check_irregularities(const Config& c, const Origins& where) {
  // What model/ checks itself (its messages start with "<section.key> = <value>: "): each
  // irregularity section (types it adds later included) and the track (e.g. sleeper.model = beam
  // before the flexible sleeper exists).
  const double track_end = static_cast<double>(c.track.sleepers - 1) * c.track.sleeper_spacing;
  for (const auto& section : c.irregularities) {
    std::unique_ptr<model::Irregularity> irregularity;
    try {
      irregularity = model::make_irregularity(section);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(where.origin_of_message(e.what(), section.name + ".type") + ": " + e.what());
    }
    // An irregularity that lies wholly off the track would change nothing: a mistake in its place
    // or in the track's length.
    const double begin = irregularity->support_begin();
    const double end = irregularity->support_end();
    if (!(end > 0.0 && begin < track_end)) {
      const bool measured = section.type == "measured";
      where.refuse(measured ? section.name + ".file" : section.name + ".start",
                   measured ? section.file : format_real(section.start),
                   std::string(measured ? "the profile" : "the irregularity") +
                       " spans x = " + format_real(begin) + " .. " + format_real(end) +
                       " m, wholly off the track, which spans x = 0 .. " + format_length(track_end) +
                       " m ((sleepers - 1) * sleeper_spacing); expected a profile that reaches the track");
    }
  }
}

/// The track's size against the solver's index type, then the track as model/ builds it (returned,
/// for the contact patch).
std::optional<model::Track> check_track_size(const Config& c, const Origins& where) {
  // The track's counts, in double, before anything of their size exists: the frontal solver's
  // factor records index DOFs with int32.
  model::TrackCounts counts;
  try {
    counts = model::track_counts(c);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(where.origin_of_message(e.what(), "") + ": " + e.what());
  }
  if (c.solver.type == model::SolverType::Frontal) {
    constexpr double kFrontalDofs = static_cast<double>(std::numeric_limits<std::int32_t>::max());
    if (counts.dofs > kFrontalDofs) {
      const std::string key = size_key(where.rank("track.sleepers"), where.rank("track.elements_per_bay"));
      const double most_sleepers = std::floor((kFrontalDofs - counts.support_dofs) / counts.stride) + 1.0;
      const double most_elements =
          std::floor(((kFrontalDofs - counts.support_dofs) / (counts.sleepers - 1.0) - counts.support_dofs) /
                     2.0) +
          1.0;
      const std::string bound =
          most_sleepers >= 3.0
              ? "track.sleepers <= " + format_count(most_sleepers) +
                    " with track.elements_per_bay = " + std::to_string(c.track.elements_per_bay)
              : "track.elements_per_bay <= " + format_count(std::max(most_elements, 0.0)) +
                    " with track.sleepers = " + std::to_string(c.track.sleepers);
      where.refuse(key, field_text(c, key),
                   "the track would have " + format_count(counts.dofs) +
                       " DOFs; the frontal solver indexes DOFs with int32: at most 2147483647 DOFs, " +
                       bound + " and this sleeper.model");
    }
  }
  std::optional<model::Track> track;
  try {
    track.emplace(c);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(where.origin_of_message(e.what(), "") + ": " + e.what());
  }
  return track;
}

/// The train's length and start against the track, then its motion as model/ computes it (returned,
/// for the time steps).
model::TrainMotion check_train_on_track(const Config& c, const Origins& where) {
  const auto& v = c.vehicle;
  const double track_end = static_cast<double>(c.track.sleepers - 1) * c.track.sleeper_spacing;
  // Every wheel stays on the modelled track for the whole run (model/train). A train longer than
  // the track is refused before its wheels are listed (vehicle.count can be 2^31 - 1).
  if (v.model == model::VehicleModel::HalfCar) {
    const double train_length = static_cast<double>(v.count - 1) * v.length + v.bogie_spacing + v.wheelbase;
    if (train_length > track_end) {
      where.refuse("track.sleepers", field_text(c, "track.sleepers"),
                   "the train leaves the modelled track (vehicle.count = " + std::to_string(v.count) +
                       " vehicles are " + format_real(train_length) + " m long, the track spans 0 to " +
                       format_length(track_end) + " m); use track.sleepers >= " +
                       format_count(std::ceil(train_length / c.track.sleeper_spacing) + 1.0) +
                       " or fewer vehicles");
    }
  }
  model::TrainMotion motion;
  try {
    const auto wheels = model::train_wheels(v);
    const double last_offset = wheels.empty() ? 0.0 : wheels.back().offset;
    if (v.start_position && *v.start_position - last_offset < 0.0) {
      where.refuse("vehicle.start_position", format_real(*v.start_position),
                   "puts the last wheel at x = " + format_real(*v.start_position - last_offset) +
                       " m, behind the track (x >= 0); expected >= " + format_real(last_offset) +
                       " (the train's length, m) or auto");
    }
    motion = model::train_motion(c, wheels);
  } catch (const model::TrackTooShort& e) {
    throw ConfigError(where.origin("track.sleepers") + ": " + e.what());
  } catch (const std::invalid_argument& e) {
    throw ConfigError(where.origin("vehicle.model") + ": " + e.what());
  }
  return motion;
}

/// The time steps of a dynamic run, floor(duration / step) as solver/dynamic_analysis.cpp counts
/// them: at least one, and few enough that every step's number and time are exact in double (2^53).
void check_steps(const Config& c, const model::TrainMotion& motion, const Origins& where) {
  if (c.analysis.type != model::AnalysisType::Dynamic) return;
  const bool automatic = c.time.duration == 0.0;
  if (automatic && !(c.vehicle.speed > 0.0)) {
    where.refuse("vehicle.speed", format_real(c.vehicle.speed),
                 "the train stands still, so the automatic time.duration = 0 (until the last wheel is two "
                 "sleeper spacings past the middle sleeper) has no end; expected > 0 (m/s), or set "
                 "time.duration");
  }
  const double steps = std::floor(motion.duration / c.time.step + 1e-9);
  if (!(steps >= 1.0)) {
    if (automatic) {
      where.refuse("vehicle.start_position", field_text(c, "vehicle.start_position"),
                   "the last wheel starts at or past x = " +
                       format_real(static_cast<double>((c.track.sleepers - 1) / 2) * c.track.sleeper_spacing +
                                   2.0 * c.track.sleeper_spacing) +
                       " m (two spacings past the middle sleeper), where the automatic time.duration ends: "
                       "0 time steps; expected a start before it, or set time.duration");
    }
    where.refuse("time.duration", format_real(c.time.duration),
                 "shorter than one time.step = " + format_real(c.time.step) +
                     " s: 0 time steps; expected >= time.step");
  }
  constexpr double kMaxSteps = 0x1p53;
  if (steps > kMaxSteps) {
    where.refuse("time.step", format_real(c.time.step),
                 "time.duration / time.step = " + format_real(motion.duration) + " s / " +
                     format_real(c.time.step) + " s = " + format_count(steps) +
                     " time steps: too many; at most 2^53 = 9007199254740992 (step numbers and times "
                     "exact in double)");
  }
}

/// contact.patch_length against a rail element of `track`.
void check_contact_patch(const Config& c, const std::optional<model::Track>& track, const Origins& where) {
  // The contact patch (given, or auto from the Hertz contact) must fit in one rail element
  // (solver/dynamic_analysis.hpp): refused here, before anything runs. The origin is the key's line,
  // or for auto the line of track.elements_per_bay (the other half of the conflict).
  try {
    (void)solver::contact_patch_half_length(c, *track);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(
        where.origin(c.contact.patch_length ? "contact.patch_length" : "track.elements_per_bay") + ": " +
        e.what());
  }
}

/// Every [wheel_defect.N] as model/ builds it, with the train's wheel count.
void check_wheel_defects(const Config& c, const Origins& where) {
  const auto& v = c.vehicle;
  // Wheel defects (model/wheel_defects checks each section's values and the wheel numbers).
  if (!c.wheel_defects.empty()) {
    const std::size_t wheel_count = model::train_wheels(v).size();
    try {
      (void)model::make_wheel_defect_profile(c.wheel_defects, wheel_count, c.contact.wheel_radius);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(where.origin_of_message(e.what(), "") + ": " + e.what());
    }
  }
}

}  // namespace

/// The key named for a track too large, from where each was set (2 the command line, 1 a file, 0 a
/// default): track.elements_per_bay when it was set by a more senior source than track.sleepers.
std::string size_key(int sleepers_rank, int elements_rank) {
  return elements_rank > sleepers_rank ? "track.elements_per_bay" : "track.sleepers";
}

void check_cross_keys(const Config& c, const Origins& where) {
  check_integrator(c, where);
  check_rail_damping(c, where);
  check_train(c, where);
  check_outputs(c, where);
  check_irregularities(c, where);
  const std::optional<model::Track> track = check_track_size(c, where);
  const model::TrainMotion motion = check_train_on_track(c, where);
  check_steps(c, motion, where);
  check_contact_patch(c, track, where);
  check_wheel_defects(c, where);
}

}  // namespace dati::io::config_detail
