#pragma once
// Parameter structs, one per concern, with the defaults of shared/INPUT.md (the paper's Table 1:
// ICE2 on UIC60 at 160 km/h). io/ fills them from the INI file and the command line; model/ and
// solver/ never see a file format. Units and signs: model/conventions.hpp.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace dati::model {

enum class AnalysisType { Dynamic, Static };
enum class StartState { Static, Rest };  ///< static equilibrium under the train's weight | load drops on
struct AnalysisParams {
  AnalysisType type = AnalysisType::Dynamic;
  StartState start = StartState::Static;
};

enum class TrackEnds { SemiInfinite, Clamped, Free };
struct TrackParams {
  std::int64_t sleepers = 100;    ///< supports in the finite track, >= 3
  double sleeper_spacing = 0.55;  ///< m
  int elements_per_bay = 2;       ///< rail beam elements between two supports, >= 1
  TrackEnds ends = TrackEnds::SemiInfinite;
};

enum class BeamTheory { Timoshenko, EulerBernoulli };
struct RailParams {
  BeamTheory beam = BeamTheory::Timoshenko;
  double youngs_modulus = 206e9;   ///< Pa
  double shear_modulus = 81e9;     ///< Pa
  double area = 76.7e-4;           ///< m^2
  double second_moment = 32.2e-6;  ///< m^4
  double shear_coefficient = 0.4;  ///< kappa
  double mass_per_length = 60.0;   ///< kg/m
  // Rayleigh damping C = alpha M + beta K from two modal damping ratios (paper eq. 2-4).
  double damping_ratio_1 = 0.0;
  double damping_frequency_1 = 100.0;  ///< Hz
  double damping_ratio_2 = 0.0;
  double damping_frequency_2 = 2000.0;  ///< Hz
};

struct PadParams {
  double stiffness = 240e6;  ///< N/m per rail seat
  double damping = 248e3;    ///< N s/m
};

enum class SleeperModel { Rigid, Beam };
struct SleeperParams {
  SleeperModel model = SleeperModel::Rigid;
  double mass = 320.0;  ///< kg per rail seat (half sleeper)
};

struct BallastParams {
  double mass = 1400.0;          ///< kg per rail seat
  double stiffness = 70e6;       ///< N/m   sleeper -> ballast
  double damping = 180e3;        ///< N s/m
  double shear_stiffness = 0.0;  ///< N/m   ballast mass <-> neighbouring ballast mass
  double shear_damping = 0.0;    ///< N s/m
};

struct FormationParams {
  double stiffness = 130e6;  ///< N/m   ballast -> ground
  double damping = 62.3e3;   ///< N s/m
};

enum class VehicleModel { HalfCar, MovingForce };
struct VehicleParams {
  VehicleModel model = VehicleModel::HalfCar;
  std::vector<double> wheel_loads;    ///< moving-force only: N per wheel (single rail)
  std::vector<double> wheel_offsets;  ///< moving-force only: m behind the leading wheel
  int count = 1;                      ///< vehicles in the train
  double length = 26.4;               ///< m between the centres of consecutive vehicles
  // Whole-vehicle values; model/ halves them for the single-rail model.
  double carbody_mass = 49500.0;           ///< kg
  double carbody_pitch_inertia = 1.7e6;    ///< kg m^2
  double bogie_mass = 10750.0;             ///< kg
  double bogie_pitch_inertia = 9.6e3;      ///< kg m^2
  double wheelset_mass = 2200.0;           ///< kg
  double primary_stiffness = 4.36e6;       ///< N/m per wheelset
  double primary_damping = 220e3;          ///< N s/m per wheelset
  double secondary_stiffness = 1.72e6;     ///< N/m per bogie
  double secondary_damping = 300e3;        ///< N s/m per bogie
  double bogie_spacing = 19.0;             ///< m between bogie centres
  double wheelbase = 2.5;                  ///< m between the axles of one bogie
  double speed = 44.444;                   ///< m/s
  std::optional<double> start_position;    ///< m, x of the leading wheel at t = 0; empty = auto
};

enum class ContactModel { Hertz, Linear };
struct ContactParams {
  ContactModel model = ContactModel::Hertz;
  double hertz_coefficient = 0.0;  ///< N/m^1.5; 0 = derive from wheel_radius (Zhai)
  double wheel_radius = 0.46;      ///< m
  double linear_stiffness = 2.4e8; ///< N/m
};

/// One [irregularity.N] section. `type` selects the shape; each shape reads the fields it needs and
/// the others keep their defaults. r > 0 lowers the rail surface.
struct IrregularityParams {
  std::string name;           ///< the section name, e.g. "irregularity.1", for error messages
  std::string type = "v-shape";
  double start = 14.0;        ///< m
  double length = 0.6;        ///< m
  double depth = 2e-3;        ///< m
};

struct TimeParams {
  double step = 1e-4;      ///< s
  double duration = 0.0;   ///< s; 0 = until the last wheel is two spacings past the middle sleeper
  double newmark_beta = 0.25;
  double newmark_gamma = 0.5;
};

enum class SolverType { Frontal, Band, Cholmod };
struct SolverParams {
  SolverType type = SolverType::Frontal;
  std::string scratch_dir;            ///< empty = system temp dir
  std::uint64_t memory_budget = 0;    ///< bytes; 0 = keep the factor in memory
  double window_tolerance = 1e-12;    ///< active-window time steps; 0 = full solve every step
};

struct OutputParams {
  std::string file = "dati.h5";
  std::string summary;  ///< optional JSON summary path
};

/// Everything a run needs, as parsed and validated by io/.
struct Config {
  AnalysisParams analysis;
  TrackParams track;
  RailParams rail;
  PadParams pad;
  SleeperParams sleeper;
  BallastParams ballast;
  FormationParams formation;
  VehicleParams vehicle;
  ContactParams contact;
  std::vector<IrregularityParams> irregularities;
  TimeParams time;
  SolverParams solver;
  OutputParams output;
};

}  // namespace dati::model
