#pragma once
// The train's wheels as seen by the single-rail model: where each wheel is relative to the leading
// wheel and what static load it puts on its rail. Also the run's default start position and duration
// (docs/conventions.md), and the check that every wheel stays on the modelled track.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "model/input_error.hpp"
#include "model/parameters.hpp"

namespace dati::model {

struct Wheel {
  double offset = 0.0;       ///< m behind the leading wheel (>= 0)
  double static_load = 0.0;  ///< N on the single rail, positive downward
  int vehicle = 0;           ///< vehicle number (0 = leading); moving forces: 0
  int axle = 0;              ///< axle within its vehicle, 0..3 front to back
};

/// Wheels of the train, leading wheel first. Half-car: four per vehicle, loads from the halved
/// whole-vehicle masses (lever rule, symmetric vehicle); moving-force: wheel_loads / wheel_offsets.
/// Throws InputError naming the key for inconsistent wheel lists (model::check_wheel_lists).
std::vector<Wheel> train_wheels(const VehicleParams& vehicle);

/// The train's wheels at time t for a leading wheel that starts at x0 and runs at speed v.
struct TrainMotion {
  double leading_start = 0.0;  ///< m, x of the leading wheel at t = 0
  double speed = 0.0;          ///< m/s
  double duration = 0.0;       ///< s
};

/// Effective start position and duration: [vehicle] start_position (auto: the last wheel two
/// spacings into the track) and [time] duration (0: until the last wheel is two spacings past the
/// middle sleeper). Throws InputError for a half-car train longer than the track
/// (model::check_train_fits_track) or a given start that puts the last wheel behind x = 0
/// (model::check_start_position), and TrackTooShort when a wheel would leave [0, track length]
/// during the run.
TrainMotion train_motion(const Config& config, const std::vector<Wheel>& wheels);

/// A train or duration that would take a wheel off the modelled track: key track.sleepers.
class TrackTooShort : public InputError {
 public:
  TrackTooShort(std::string value, std::string allowed, std::int64_t sleepers_needed)
      : InputError("track.sleepers", std::move(value), std::move(allowed)),
        sleepers_needed_(sleepers_needed) {}
  std::int64_t sleepers_needed() const { return sleepers_needed_; }

 private:
  std::int64_t sleepers_needed_;
};

}  // namespace dati::model
