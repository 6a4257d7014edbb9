#include "model/train.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "model/conventions.hpp"
#include "model/input_rules.hpp"
#include "model/support_profile.hpp"

namespace dati::model {

std::vector<Wheel> train_wheels(const VehicleParams& vehicle) {
  check_wheel_lists(vehicle);
  std::vector<Wheel> wheels;
  if (vehicle.model == VehicleModel::MovingForce) {
    for (std::size_t i = 0; i < vehicle.wheel_loads.size(); ++i) {
      wheels.push_back({vehicle.wheel_offsets[i], vehicle.wheel_loads[i], 0, static_cast<int>(i)});
    }
    std::stable_sort(wheels.begin(), wheels.end(),
                     [](const Wheel& a, const Wheel& b) { return a.offset < b.offset; });
    return wheels;
  }
  // Half car on one rail: every whole-vehicle mass is halved. The carbody rests on its two bogies
  // (half each, symmetric vehicle), each bogie on its two wheelsets (half each).
  const double carbody = 0.5 * vehicle.carbody_mass;
  const double bogie = 0.5 * vehicle.bogie_mass;
  const double wheelset = 0.5 * vehicle.wheelset_mass;
  const double wheel_load = kGravity * (0.25 * carbody + 0.5 * bogie + wheelset);
  for (int v = 0; v < vehicle.count; ++v) {
    const double front = v * vehicle.length;
    const double axle_offset[4] = {0.0, vehicle.wheelbase, vehicle.bogie_spacing,
                                   vehicle.bogie_spacing + vehicle.wheelbase};
    for (int axle = 0; axle < 4; ++axle) {
      wheels.push_back({front + axle_offset[axle], wheel_load, v, axle});
    }
  }
  return wheels;
}

TrainMotion train_motion(const Config& config, const std::vector<Wheel>& wheels) {
  const double spacing = config.track.sleeper_spacing;
  const double track_length = model::track_length(config);
  const double last_offset = wheels.empty() ? 0.0 : wheels.back().offset;
  check_train_fits_track(config);
  check_start_position(config.vehicle, last_offset);
  TrainMotion motion;
  motion.speed = config.vehicle.speed;
  motion.leading_start = config.vehicle.start_position.value_or(2.0 * spacing + last_offset);
  const bool dynamic = config.analysis.type == AnalysisType::Dynamic;
  if (!dynamic) {
    motion.duration = 0.0;
  } else if (config.time.duration > 0.0) {
    motion.duration = config.time.duration;
  } else {
    const double middle_x = sleeper_position(config, (config.track.sleepers - 1) / 2);
    const double last_end = middle_x + 2.0 * spacing;  // last wheel two spacings past the middle
    const double last_start = motion.leading_start - last_offset;
    motion.duration = motion.speed > 0.0 ? std::max(0.0, (last_end - last_start) / motion.speed) : 0.0;
  }
  const double rear_min = motion.leading_start - last_offset;
  const double front_max = motion.leading_start + motion.speed * motion.duration;
  const double rear_max = rear_min + motion.speed * motion.duration;
  const double lowest = std::min(rear_min, rear_max);
  const double highest = std::max(front_max, motion.leading_start);
  if (lowest < 0.0 || highest > track_length) {
    // Sleepers needed so that every wheel stays within [0, length] with the same start offset.
    const double span = highest - std::min(lowest, 0.0);
    const std::int64_t needed = sleepers_to_reach(config, span);
    std::ostringstream message;
    message << "the train leaves the modelled track ("
            << "wheels reach x = " << (lowest < 0.0 ? lowest : highest) << " m, track spans 0 to "
            << track_length << " m); ";
    if (lowest < 0.0) {
      message << "vehicle.start_position puts a wheel behind x = 0; move it forward or use auto";
    } else {
      message << "use track.sleepers >= " << needed << " or a shorter time.duration";
    }
    throw TrackTooShort(std::to_string(config.track.sleepers), message.str(), needed);
  }
  return motion;
}

}  // namespace dati::model
