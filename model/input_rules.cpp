#include "model/input_rules.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

#include "model/contact.hpp"
#include "model/track.hpp"

namespace dati::model {
namespace {

/// A length computed from the keys ((sleepers - 1) * sleeper_spacing): 10 significant digits, so
/// that 83 * 0.55 shows as 45.65, not 45.650000000000006.
std::string shown_length(double metres) {
  std::ostringstream text;
  text << std::setprecision(10) << metres;
  return text.str();
}

/// A count (of steps, sleepers) computed in double: an integer below 1e15, else 1.2e+20.
std::string shown_count(double count) {
  if (count < 1e15) return std::to_string(static_cast<std::int64_t>(count));
  std::ostringstream text;
  text << std::setprecision(3) << count;
  return text.str();
}

/// vehicle.start_position as the input files print it: the value, or auto.
std::string shown_start(const VehicleParams& vehicle) {
  return vehicle.start_position ? shown_real(*vehicle.start_position) : std::string("auto");
}

}  // namespace

void check_newmark_stability(double beta, double gamma) {
  if (!(gamma >= 0.5)) {
    throw InputError("time.newmark_gamma", shown_real(gamma), "out of range; expected a real number >= 0.5");
  }
  const double beta_min = 0.25 * (0.5 + gamma) * (0.5 + gamma);
  if (beta < beta_min * (1.0 - 1e-12)) {
    throw InputError("time.newmark_beta", shown_real(beta),
                     "expected >= (1/2 + newmark_gamma)^2 / 4 = " + shown_real(beta_min) +
                         " for unconditional stability (time.newmark_gamma = " + shown_real(gamma) + ")");
  }
}

void check_rho_infinity(double rho_infinity) {
  if (!(rho_infinity >= 0.0 && rho_infinity <= 1.0)) {
    throw InputError("time.rho_infinity", shown_default(rho_infinity), "must be in [0, 1]");
  }
}

std::int64_t time_step_count(const Config& config, const TrainMotion& motion) {
  const bool automatic = config.time.duration == 0.0;
  if (automatic && !(config.vehicle.speed > 0.0)) {
    throw InputError(
        "vehicle.speed", shown_real(config.vehicle.speed),
        "the train stands still, so the automatic time.duration = 0 (until the last wheel is two "
        "sleeper spacings past the middle sleeper) has no end; expected > 0 (m/s), or set "
        "time.duration");
  }
  const double steps = std::floor(motion.duration / config.time.step + 1e-9);
  if (!(steps >= 1.0)) {
    if (automatic) {
      const double spacing = config.track.sleeper_spacing;
      throw InputError(
          "vehicle.start_position", shown_start(config.vehicle),
          "the last wheel starts at or past x = " +
              shown_real(sleeper_position(config, (config.track.sleepers - 1) / 2) + 2.0 * spacing) +
              " m (two spacings past the middle sleeper), where the automatic time.duration ends: "
              "0 time steps; expected a start before it, or set time.duration");
    }
    throw InputError("time.duration", shown_real(config.time.duration),
                     "shorter than one time.step = " + shown_real(config.time.step) +
                         " s: 0 time steps; expected >= time.step");
  }
  constexpr double kMaxSteps = 0x1p53;
  if (steps > kMaxSteps) {
    throw InputError("time.step", shown_real(config.time.step),
                     "time.duration / time.step = " + shown_real(motion.duration) + " s / " +
                         shown_real(config.time.step) + " s = " + shown_count(steps) +
                         " time steps: too many; at most 2^53 = 9007199254740992 (step numbers and times "
                         "exact in double)");
  }
  return static_cast<std::int64_t>(steps);
}

void check_rail_damping(double zeta1, double f1_hz, double zeta2, double f2_hz) {
  if (!(zeta1 > 0.0 || zeta2 > 0.0)) return;
  if (!(f2_hz > f1_hz)) {
    throw InputError("rail.damping_frequency_2", shown_real(f2_hz),
                     "expected > rail.damping_frequency_1 = " + shown_real(f1_hz) + " (Hz)");
  }
  // The signs of alpha and beta: the common positive factors (2, 2 pi, w2^2 - w1^2 > 0) cancel.
  if (zeta2 * f2_hz < zeta1 * f1_hz) {
    throw InputError("rail.damping_ratio_2", shown_real(zeta2),
                     "gives a negative stiffness-proportional coefficient; expected >= damping_ratio_1 * "
                     "damping_frequency_1 / damping_frequency_2 = " +
                         shown_real(zeta1 * f1_hz / f2_hz));
  }
  if (zeta1 * f2_hz < zeta2 * f1_hz) {
    throw InputError("rail.damping_ratio_2", shown_real(zeta2),
                     "gives a negative mass-proportional coefficient; expected <= damping_ratio_1 * "
                     "damping_frequency_2 / damping_frequency_1 = " +
                         shown_real(zeta1 * f2_hz / f1_hz));
  }
}

void check_sleepers(std::int64_t sleepers) {
  if (sleepers < kMinimumSleepers) {
    throw InputError("track.sleepers", std::to_string(sleepers),
                     "must be at least " + std::to_string(kMinimumSleepers) +
                         " (a middle sleeper with a bay on each side)");
  }
}

void check_wheel_lists(const VehicleParams& v) {
  if (v.model == VehicleModel::MovingForce) {
    if (v.wheel_loads.empty()) {
      throw InputError("vehicle.wheel_loads", "",
                       "empty; vehicle.model = moving-force needs at least one load (N)");
    }
    if (v.wheel_offsets.size() != v.wheel_loads.size()) {
      throw InputError("vehicle.wheel_offsets", shown_reals(v.wheel_offsets),
                       std::to_string(v.wheel_offsets.size()) + " offsets for " +
                           std::to_string(v.wheel_loads.size()) +
                           " vehicle.wheel_loads; expected one offset (m) per load");
    }
    return;
  }
  if (!v.wheel_loads.empty()) {
    throw InputError("vehicle.wheel_loads", shown_reals(v.wheel_loads),
                     "only used with vehicle.model = moving-force; expected empty for half-car");
  }
  if (!v.wheel_offsets.empty()) {
    throw InputError("vehicle.wheel_offsets", shown_reals(v.wheel_offsets),
                     "only used with vehicle.model = moving-force; expected empty for half-car");
  }
}

void check_vehicle_geometry(const VehicleParams& v) {
  if (v.model != VehicleModel::HalfCar) return;
  if (!(v.wheelbase < v.bogie_spacing)) {
    throw InputError(
        "vehicle.wheelbase", shown_real(v.wheelbase),
        "expected < vehicle.bogie_spacing = " + shown_real(v.bogie_spacing) + " (m): the bogies overlap");
  }
  if (v.count > 1 && !(v.length > v.bogie_spacing + v.wheelbase)) {
    throw InputError("vehicle.length", shown_real(v.length),
                     "expected > vehicle.bogie_spacing + vehicle.wheelbase = " +
                         shown_real(v.bogie_spacing + v.wheelbase) + " (m): consecutive vehicles overlap");
  }
}

void check_train_fits_track(const Config& config) {
  const VehicleParams& v = config.vehicle;
  if (v.model != VehicleModel::HalfCar) return;
  const double track_end = track_length(config);
  const double train_length = static_cast<double>(v.count - 1) * v.length + v.bogie_spacing + v.wheelbase;
  if (train_length > track_end) {
    throw InputError("track.sleepers", std::to_string(config.track.sleepers),
                     "the train leaves the modelled track (vehicle.count = " + std::to_string(v.count) +
                         " vehicles are " + shown_real(train_length) + " m long, the track spans 0 to " +
                         shown_length(track_end) + " m); use track.sleepers >= " +
                         shown_count(track_length(config) == static_cast<double>(config.track.sleepers - 1) *
                                                                 config.track.sleeper_spacing
                                         ? std::ceil(train_length / config.track.sleeper_spacing) + 1.0
                                         : static_cast<double>(sleepers_to_reach(config, train_length))) +
                         " or fewer vehicles");
  }
}

void check_start_position(const VehicleParams& vehicle, double last_offset) {
  if (vehicle.start_position && *vehicle.start_position - last_offset < 0.0) {
    throw InputError("vehicle.start_position", shown_real(*vehicle.start_position),
                     "puts the last wheel at x = " + shown_real(*vehicle.start_position - last_offset) +
                         " m, behind the track (x >= 0); expected >= " + shown_real(last_offset) +
                         " (the train's length, m) or auto");
  }
}

double contact_patch_half_length(const Config& config, const Track& track) {
  const std::vector<Wheel> wheels = train_wheels(config.vehicle);
  double load = 0.0;
  for (const Wheel& wheel : wheels) load += wheel.static_load;
  if (!wheels.empty()) load /= static_cast<double>(wheels.size());
  const double length = contact_patch_length(config.contact, load);
  const double element = track.shortest_element_length();
  if (length > element) {
    const bool given = config.contact.patch_length.has_value();
    std::ostringstream message;
    message << "contact.patch_length = " << length << " m" << (given ? "" : " (auto)") << " exceeds the "
            << (track.spaced() ? "shortest " : "") << "rail element length " << element << " m ("
            << (track.spaced() ? "the shortest " : "track.")
            << "sleeper_spacing / track.elements_per_bay): use fewer elements per bay or a shorter "
               "contact.patch_length";
    const std::string allowed = std::string("expected a contact patch no longer than the ") +
                                (track.spaced() ? "shortest " : "") + "rail element length " +
                                shown_default(element) + " m";
    if (given) throw InputError("contact.patch_length", shown_real(length), allowed, message.str());
    throw InputError("track.elements_per_bay", std::to_string(config.track.elements_per_bay),
                     allowed + " (the automatic patch is " + shown_default(length) + " m)", message.str());
  }
  return 0.5 * length;
}

void check_irregularities_reach_track(const Config& config, const IrregularityProfile& profile) {
  const double track_end = track_length(config);
  for (std::size_t i = 0; i < profile.size() && i < config.irregularities.size(); ++i) {
    const IrregularityParams& section = config.irregularities[i];
    const double begin = profile.section(i).support_begin();
    const double end = profile.section(i).support_end();
    if (end > 0.0 && begin < track_end) continue;
    const bool measured = section.type == "measured";
    throw InputError(measured ? section.name + ".file" : section.name + ".start",
                     measured ? section.file : shown_real(section.start),
                     std::string(measured ? "the profile" : "the irregularity") +
                         " spans x = " + shown_real(begin) + " .. " + shown_real(end) +
                         " m, wholly off the track, which spans x = 0 .. " + shown_length(track_end) +
                         " m (to the last sleeper); expected a profile that reaches the track");
  }
}

}  // namespace dati::model
