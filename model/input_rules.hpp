#pragma once
// The rules of the input that involve the physics, each written once: the time integrator's
// stability, the rail's Rayleigh damping, the track's size, the train's geometry and its place on the
// track, the time-step count, the contact patch. Each check throws model::InputError naming the key
// to blame, the value and what is allowed; io/ reports it against the line that set the key.
// Values in the messages are printed as the input files print them (model::shown_real).

#include <cstdint>
#include <vector>

#include "model/input_error.hpp"
#include "model/irregularity.hpp"
#include "model/parameters.hpp"
#include "model/train.hpp"

namespace dati::model {

class Track;

// ---- Time integration ----------------------------------------------------------------------------

/// Unconditional stability of Newmark's family on linear systems (Hughes, The Finite Element Method,
/// section 9.1): gamma >= 1/2, and beta >= (1/2 + gamma)^2 / 4, the bound at which the amplification
/// matrix's eigenvalues stay on or inside the unit circle for every omega dt with the largest
/// high-frequency dissipation; it implies beta >= gamma / 2 (the bound that is merely stable) since
/// (1/2 + gamma)^2 / 4 - gamma / 2 = (gamma - 1/2)^2 / 4 >= 0. The beta bound is taken with a relative
/// slack of 1e-12, so that parameters computed to satisfy it with equality (generalized-alpha's
/// beta = (1 - am + af)^2 / 4 with gamma = 1/2 - am + af) pass despite their rounding.
/// Throws InputError naming time.newmark_gamma, then time.newmark_beta.
void check_newmark_stability(double beta, double gamma);

/// Generalized-alpha's spectral radius at omega dt -> infinity, rho_infinity in [0, 1] (Chung &
/// Hulbert 1993: 1 dissipates nothing, 0 annihilates the highest modes in one step; outside, the
/// optimal parameters are not unconditionally stable). Throws InputError naming time.rho_infinity.
void check_rho_infinity(double rho_infinity);

/// The time steps of a dynamic run of duration motion.duration (s) with step config.time.step (s):
/// floor(duration / step + 1e-9) (the 1e-9 keeps a duration that is a whole number of steps from
/// losing its last step to rounding). Refuses (InputError) a standing train under the automatic
/// duration (vehicle.speed: the duration has no end), 0 steps (vehicle.start_position when the
/// duration is automatic: the train starts where it would stop; else time.duration) and more than
/// 2^53 steps (time.step: step numbers and times would no longer be exact in double).
/// For config.analysis.type = dynamic; `motion` is model::train_motion's.
std::int64_t time_step_count(const Config& config, const TrainMotion& motion);

// ---- The rail --------------------------------------------------------------------------------------

/// Rayleigh damping of the rail from two modal ratios zeta_i at f_i (paper eq. 2-4):
/// alpha = 2 w1 w2 (zeta1 w2 - zeta2 w1) / (w2^2 - w1^2), beta = 2 (zeta2 w2 - zeta1 w1) / (w2^2 - w1^2),
/// w = 2 pi f. Two ratios need two frequencies, f2 > f1 (the system is singular for f1 = f2), and
/// both coefficients must be >= 0 (a negative one damps some modes negatively, they grow):
/// zeta2 f2 >= zeta1 f1 (beta) and zeta1 f2 >= zeta2 f1 (alpha). Nothing is checked when both ratios
/// are 0 (no damping, whatever the frequencies). Throws InputError naming rail.damping_frequency_2 or
/// rail.damping_ratio_2. The ratios' signs and the frequencies' positivity are the caller's.
void check_rail_damping(double zeta1, double f1_hz, double zeta2, double f2_hz);

// ---- The track -------------------------------------------------------------------------------------

/// The fewest sleepers of a track. Two supports make one bay, enough for the DOF map (model::DofMap
/// accepts 2), but then both supports are end supports (the semi-infinite end elements sit on them)
/// and the middle sleeper (sleepers - 1) / 2 = 0 is an end too: the probe over the middle sleeper
/// and the automatic start and duration (relative to the middle sleeper) need a support with a bay on
/// each side, which takes 3. Whether a given train and duration fit is model::train_motion's check
/// (the automatic duration, two spacings past the middle sleeper, needs at least 4).
inline constexpr std::int64_t kMinimumSleepers = 3;

/// sleepers >= kMinimumSleepers; throws InputError naming track.sleepers.
void check_sleepers(std::int64_t sleepers);

// ---- The train -------------------------------------------------------------------------------------

/// The wheel lists: vehicle.model = moving-force needs at least one load and one offset per load;
/// half-car uses neither (both must be empty). Throws InputError naming vehicle.wheel_loads or
/// vehicle.wheel_offsets.
void check_wheel_lists(const VehicleParams& vehicle);

/// Half-car geometry: wheelbase < bogie_spacing (the two bogies' axles would otherwise coincide or
/// cross), and for a train of more than one vehicle length > bogie_spacing + wheelbase (the last axle
/// of a vehicle is bogie_spacing + wheelbase behind its first, so a shorter length puts two vehicles'
/// axles on one another). Throws InputError naming vehicle.wheelbase or vehicle.length. Nothing for
/// moving-force.
void check_vehicle_geometry(const VehicleParams& vehicle);

/// Half-car: the train, (count - 1) length + bogie_spacing + wheelbase long, fits the track,
/// (sleepers - 1) sleeper_spacing long; checked before any wheel is listed (count may be large).
/// Throws InputError naming track.sleepers with the sleepers it would need.
void check_train_fits_track(const Config& config);

/// A given vehicle.start_position keeps the last wheel (`last_offset`, m, behind the leading wheel)
/// on the track at t = 0: start_position - last_offset >= 0. Throws InputError naming
/// vehicle.start_position. Nothing for auto (the default places the last wheel on the track).
void check_start_position(const VehicleParams& vehicle, double last_offset);

// ---- Contact ---------------------------------------------------------------------------------------

/// Half the wheel-rail contact patch (m): model::contact_patch_length of config.contact for the
/// train's mean static wheel load, halved. The patch spreads a wheel's force over the rail element
/// under it, so it must not be longer than a rail element (track.sleeper_spacing /
/// track.elements_per_bay). Throws InputError naming contact.patch_length when the patch was given,
/// track.elements_per_bay when it is automatic (the Hertz chord is not a key the user set).
double contact_patch_half_length(const Config& config, const Track& track);

// ---- Irregularities ----------------------------------------------------------------------------

/// Every [irregularity.N] reaches the track, x = 0 .. (sleepers - 1) sleeper_spacing: one that lies
/// wholly off it would change nothing, a mistake in its place or in the track's length. `profile` is
/// make_irregularity_profile(config.irregularities) (section i of the profile is config's i). Throws
/// InputError naming irregularity.N.start, or irregularity.N.file for a measured profile.
void check_irregularities_reach_track(const Config& config, const IrregularityProfile& profile);

}  // namespace dati::model
