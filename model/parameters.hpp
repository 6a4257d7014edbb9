#pragma once
// Parameter structs, one per concern, with the defaults of docs/input.md (the paper's Table 1:
// ICE2 on UIC60 at 160 km/h). io/ fills them from the INI file and the command line; model/ and
// solver/ never see a file format. Units and signs: model/conventions.hpp.

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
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
/// [sleeper]. model = rigid: one lumped mass under the rail seat (`mass`); the fields below are not
/// read. model = beam: the half sleeper (sleeper end at y = 0 to the track centre at y = length) as
/// Timoshenko beam elements on a visco-elastic (Winkler) foundation that connects it to the ballast
/// mass (model/sleeper_beam.hpp, docs/model.md "Flexible sleeper"); `mass` is not read. Defaults: a
/// B70-like prestressed concrete monoblock sleeper (2.6 m long, 214 mm high under the rail seat,
/// 175 mm at the centre; docs/model.md gives the sources and the reasoning for every number).
struct SleeperParams {
  SleeperModel model = SleeperModel::Rigid;
  double mass = 320.0;  ///< kg per rail seat (half sleeper)

  // model = beam only. Lengths in m along the sleeper from its end.
  double length = 1.3;                   ///< m, half sleeper (end to centre), > 0
  double rail_seat = 0.5;                ///< m from the sleeper end, in [0, length - centre_length]
  int elements = 3;                      ///< beam elements, >= the mesh's segments (2 or 3), <= 200
  double youngs_modulus = 38e9;          ///< Pa, > 0
  double shear_modulus = 15.8e9;         ///< Pa, > 0 (E / 2(1 + nu), nu = 0.2)
  double shear_coefficient = 5.0 / 6.0;  ///< kappa of the (rectangular) section, > 0
  double density = 2500.0;               ///< kg/m^3, >= 0
  double height = 0.214;                 ///< m, section height outside the centre part, > 0
  double width = 0.23;                   ///< m, mean section width outside the centre part, > 0
  double centre_length = 0.35;           ///< m, centre part (from the centre), in [0, length - rail_seat]
  double centre_height = 0.175;          ///< m, section height in the centre part, > 0
  double centre_width = 0.20;            ///< m, mean section width in the centre part, > 0
  /// Per-element section heights and widths (m, > 0), end to centre, each list empty or of size
  /// `elements`; a non-empty list replaces height / centre_height (width / centre_width).
  std::vector<double> heights, widths;
  /// Foundation modulus under the sleeper outside the centre part, N/m^2 (>= 0); empty = the
  /// value that makes the whole foundation equal ballast.stiffness:
  /// ballast.stiffness / (length - centre_length + centre_factor * centre_length).
  std::optional<double> foundation_stiffness;
  /// Foundation damping per length, N s/m^2 (>= 0); empty = from ballast.damping likewise.
  std::optional<double> foundation_damping;
  double centre_factor = 1.0;  ///< foundation stiffness and damping factor under the centre part, >= 0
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
  double carbody_mass = 49500.0;         ///< kg
  double carbody_pitch_inertia = 1.7e6;  ///< kg m^2
  double bogie_mass = 10750.0;           ///< kg
  double bogie_pitch_inertia = 9.6e3;    ///< kg m^2
  double wheelset_mass = 2200.0;         ///< kg
  double primary_stiffness = 4.36e6;     ///< N/m per wheelset
  double primary_damping = 220e3;        ///< N s/m per wheelset
  double secondary_stiffness = 1.72e6;   ///< N/m per bogie
  double secondary_damping = 300e3;      ///< N s/m per bogie
  double bogie_spacing = 19.0;           ///< m between bogie centres
  double wheelbase = 2.5;                ///< m between the axles of one bogie
  double speed = 44.444;                 ///< m/s
  std::optional<double> start_position;  ///< m, x of the leading wheel at t = 0; empty = auto
};

enum class ContactModel { Hertz, Linear };
struct ContactParams {
  ContactModel model = ContactModel::Hertz;
  double hertz_coefficient = 0.0;   ///< N/m^1.5; 0 = derive from wheel_radius (Zhai)
  double wheel_radius = 0.46;       ///< m
  double linear_stiffness = 2.4e8;  ///< N/m
  /// m, length of rail over which a wheel's force is spread uniformly (the contact patch; must not
  /// exceed a rail element); empty = auto: 2 sqrt(R delta), the chord of a wheel of radius R pressed
  /// delta = (P/C_H)^(2/3) into the rail by the mean static wheel load P (Hertz, whatever `model`):
  /// 14 mm for the ICE2. 0 = a point load. docs/dynamics.md section 5.
  std::optional<double> patch_length;
};

/// One [irregularity.N] section. `type` selects the shape; each shape reads the fields it needs and
/// the others keep their defaults. r > 0 lowers the rail surface.
struct IrregularityParams {
  std::string name;  ///< the section name, e.g. "irregularity.1", for error messages
  std::string type = "v-shape";
  double start = 14.0;  ///< m
  double length = 0.6;  ///< m
  double depth = 2e-3;  ///< m
  // The other types (model/rail_irregularities.hpp, model/random_profile.hpp; docs/irregularities.md).
  double angle = 0.01;                   ///< rad, dipped-joint: the total angle 2 alpha at the joint
  std::string shape = "linear";          ///< dipped-joint (linear = a V), rail-joint-step: linear | cosine
  std::optional<double> end;             ///< m, corrugation, random: where it ends; io/: empty = track end
  double wavelength = 0.05;              ///< m, corrugation
  double amplitude = 20e-6;              ///< m, corrugation
  std::optional<double> taper;           ///< m, corrugation, random: end tapers; empty = the type's default
  std::string spectrum = "fra-4";        ///< random: fra-1 .. fra-6 | german-low | german-high
  std::optional<double> wavelength_min;  ///< m, random: shortest wavelength; empty = the spectrum's band
  std::optional<double> wavelength_max;  ///< m, random: longest wavelength; empty = the spectrum's band
  int harmonics = 1000;                  ///< random: number of harmonics N
  std::int64_t seed = 1;                 ///< random: SplitMix64 seed of the phases, >= 0
  std::string file;  ///< measured: CSV file x,r (io/ reads it; relative paths: from the INI's directory)
  /// measured: the points (m), filled by io/ from `file`; not INI keys.
  std::vector<double> profile_x, profile_r;
};

/// One [defect.N] section: a track defect at one sleeper (`sleeper`) or at every sleeper with
/// start <= x_i <= end (m), or, for a rail joint, at the rail node nearest `x` (or over `sleeper`).
/// Each type reads its own values; the others keep their (neutral) defaults. Several defects on one
/// support multiply their factors (model/track_defects.hpp, docs/model.md "Track defects").
enum class TrackDefectType { HangingSleeper, Fastening, Ballast, Formation, RailJoint };
struct TrackDefectParams {
  std::string name;  ///< the section name, e.g. "defect.1", for error messages
  TrackDefectType type = TrackDefectType::Fastening;
  std::optional<std::int64_t> sleeper;  ///< sleeper index, 0 <= sleeper < track.sleepers
  std::optional<double> start;          ///< m, with `end`: every sleeper with start <= x_i <= end
  std::optional<double> end;            ///< m, >= start; the range must contain a sleeper
  std::optional<double> x;              ///< m, rail-joint: the rail node nearest x, in [0, track length]
  double stiffness_factor = 1.0;        ///< fastening (pad), ballast, formation: stiffness factor, >= 0
  double damping_factor = 1.0;          ///< fastening (pad), ballast, formation: damping factor, >= 0
  double bending_factor = 1.0;  ///< rail-joint: EI factor of the two rail elements at the node, (0, 1]
  double gap = 0.0;             ///< hanging-sleeper: m, >= 0; the ballast link acts once z_s - z_b >= gap
};

/// One [wheel_defect.N] section: a defect of the wheel's running surface, repeating every
/// revolution. `type` selects the defect; each type reads the fields it needs.
struct WheelDefectParams {
  std::string name = "wheel_defect.1";  ///< the section name, for error messages
  std::string type = "flat";            ///< flat | out-of-round
  std::string shape = "new";            ///< flat: new (chord) | rounded (haversine)
  double length = 0.05;                 ///< m, flat length (the chord), 0 < length < 2 R
  std::optional<double> depth;          ///< m, rounded flats only; empty = R - sqrt(R^2 - length^2/4)
  std::optional<double> wheel_radius;   ///< m; empty = [contact] wheel_radius
  int order = 1;                        ///< out-of-round: harmonic order n (waves per revolution), >= 1
  double amplitude = 0.1e-3;            ///< m, out-of-round amplitude, >= 0
  double phase = 0.0;                   ///< rad, out-of-round phase
  double position = 0.0;                ///< m, x where the defect's origin is under the wheel (above)
  std::vector<int> wheels;              ///< wheel numbers from 1, train order (leading first); empty = all
};

/// The time integrator: Newmark's family (newmark_beta, newmark_gamma) or generalized-alpha
/// (Chung & Hulbert 1993, its parameters from rho_infinity).
enum class TimeIntegratorType { Newmark, GeneralizedAlpha };

struct TimeParams {
  double step = 1e-4;     ///< s
  double duration = 0.0;  ///< s; 0 = until the last wheel is two spacings past the middle sleeper
  double newmark_beta = 0.25;
  double newmark_gamma = 0.5;
  TimeIntegratorType integrator = TimeIntegratorType::Newmark;
  double rho_infinity = 0.9;  ///< generalized-alpha: spectral radius as omega dt -> infinity, in [0, 1]
};

enum class SolverType { Frontal, Band, Cholmod };
struct SolverParams {
  SolverType type = SolverType::Frontal;
  std::string scratch_dir;          ///< empty = system temp dir
  std::uint64_t memory_budget = 0;  ///< bytes; 0 = keep the factor in memory
  double window_tolerance = 1e-12;  ///< active-window time steps; 0 = full solve every step
};

struct OutputParams {
  std::string file = "dati.h5";
  std::string summary;                 ///< optional JSON summary path
  std::int64_t snapshot_interval = 0;  ///< steps between whole-track snapshots; 0 = none
  /// >= 1: the HDF5 time series keep steps 0, N, 2N, ... and the last step; the analysis still hands
  /// every step to the sink (maxima, envelopes and the summary cover every step).
  std::int64_t record_interval = 1;
  /// Deflate level (0..9) of the appendable series (/observables, /snapshots); 0: not compressed
  /// (shuffle and deflate off; the fletcher32 checksum stays). Deflate saves ~25 % of a result
  /// file's bytes and costs about a quarter of a short run's wall time (docs/performance.md).
  std::int64_t compression = 0;
};

/// The support properties that may vary along the track ([zone.N], [field.N], [track] supports_file;
/// model/support_profile.hpp, docs/model.md "A track that varies along the line"). Each is a per rail
/// seat value of the uniform track's keys; SleeperSpacing is the bay length after a sleeper and
/// varies in zones only.
enum class SupportKey : std::uint8_t {
  PadStiffness,
  PadDamping,
  SleeperMass,
  BallastMass,
  BallastStiffness,
  BallastDamping,
  BallastShearStiffness,
  BallastShearDamping,
  FormationStiffness,
  FormationDamping,
  SleeperSpacing,
};
inline constexpr int kSupportKeyCount = 11;

/// One [zone.N] section: between start and end (m, start <= x <= end, x of the sleeper) the listed
/// keys take the zone's values. A ramp goes linearly from the value outside the zone at start to the
/// zone's value at start + ramp_in, and back to the outside value over the last ramp_out before end
/// (0: a step).
struct ZoneParams {
  std::string name;  ///< the section name, e.g. "zone.1", for error messages
  double start = 0.0;
  double end = 0.0;
  double ramp_in = 0.0;                               ///< m, >= 0
  double ramp_out = 0.0;                              ///< m, >= 0; ramp_in + ramp_out <= end - start
  std::vector<std::pair<SupportKey, double>> values;  ///< each key once
};

enum class FieldDistribution { Normal, Lognormal };
/// One [field.N] section: a stationary Gaussian field over the sleepers (exponential correlation of
/// length correlation_length), mapped to `distribution` with the given mean and coefficient of
/// variation. It multiplies the key's zone / table / uniform value by F(x) / u, u the key's uniform
/// value (over the uniform track the values are F, of the field's mean and cov).
struct SupportFieldParams {
  std::string name;  ///< the section name, e.g. "field.1", for error messages
  SupportKey key = SupportKey::BallastStiffness;
  FieldDistribution distribution = FieldDistribution::Lognormal;
  std::optional<double> mean;       ///< empty: the key's uniform value
  double cov = 0.1;                 ///< coefficient of variation, >= 0
  double correlation_length = 3.0;  ///< m, > 0
  std::int64_t seed = 1;            ///< SplitMix64 seed, >= 0
  std::optional<double> start;      ///< m; empty: the track's start
  std::optional<double> end;        ///< m; empty: the track's end
};

/// [track] supports_file: measured per-sleeper support values, read by io/ from a CSV file. Rows are
/// at x (m, increasing; linear interpolation between rows, the key's uniform value outside them) or
/// at sleeper indices (by_sleeper; each listed sleeper takes its row's values, the others the uniform
/// value).
struct SupportTableParams {
  std::string file;  ///< as given, for messages
  bool by_sleeper = false;
  std::vector<double> position;                                     ///< m, or sleeper index
  std::vector<std::pair<SupportKey, std::vector<double>>> columns;  ///< each key once, one value per row
};

/// [settlement]: the track's permanent settlement over many train passages, coupled with the
/// dynamics (model/settlement.hpp for the laws, solver/settlement/ for the staged loop,
/// docs/settlement.md). Absent: a single run.
enum class SettlementLawType { Varandas, Sato, LiSelig };
struct SettlementParams {
  SettlementLawType law = SettlementLawType::Varandas;
  std::int64_t passages = 1000000;  ///< total train passages, >= 1
  double max_increment = 0.5e-3;    ///< m, the largest settlement change of any sleeper in one stage, > 0
  /// m, the largest difference in one stage between a sleeper's settlement change and the mean of
  /// its neighbours' (the bed's change of shape), >= 0; 0: no limit
  double max_differential_increment = 0.05e-3;
  bool coupled = true;            ///< false: the first stage's forces drive every stage
  std::int64_t max_stages = 200;  ///< a stage limit, >= 1: the run stops (incomplete) when reached
  // Varandas et al. (2014), driven by the peak sleeper-ballast force of each load cycle.
  double varandas_alpha = 0.6;             ///< load exponent
  double varandas_beta = 0.82;             ///< cycle exponent
  double varandas_gamma = 10e-3;           ///< m, settlement of the reference test
  double varandas_reference_force = 50e3;  ///< N, F0
  double varandas_reference_cycles = 1e6;  ///< N0
  // Sato (1995): gamma (1 - exp(-alpha N)) + beta (F / F_ref)^exponent N, driven like Varandas.
  double sato_gamma = 1e-3;            ///< m, the initial (compaction) settlement
  double sato_alpha = 1e-4;            ///< 1/cycle
  double sato_beta = 3e-9;             ///< m/cycle at the reference force
  double sato_reference_force = 50e3;  ///< N
  double sato_exponent = 1.0;          ///< the load's exponent in the rate term
  // Li & Selig (1996) for the formation, driven by the ballast-formation force over `area`.
  std::string li_selig_soil = "CH";  ///< CH | CL | MH | ML (the published a, b, m)
  double li_selig_strength = 100e3;  ///< Pa, the soil's compressive strength sigma_s
  double li_selig_area = 0.9;        ///< m^2, the area the force spreads over at the formation
  double li_selig_thickness = 1.0;   ///< m, the layer's thickness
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
  std::vector<WheelDefectParams> wheel_defects;
  std::vector<TrackDefectParams> defects;           ///< [defect.N] sections; none by default
  std::vector<ZoneParams> zones;                    ///< [zone.N] sections; none by default
  std::vector<SupportFieldParams> fields;           ///< [field.N] sections; none by default
  std::optional<SupportTableParams> support_table;  ///< [track] supports_file
  TimeParams time;
  SolverParams solver;
  OutputParams output;
  std::optional<SettlementParams> settlement;  ///< [settlement]; empty: a single run
};

}  // namespace dati::model
