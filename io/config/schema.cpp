// The schema (io/config.hpp): the table of every key of the input, with where its value lives in
// model::Config and its codec (codecs.hpp), and the numbered section families.
#include <algorithm>
#include <numbers>

#include "io/config/codecs.hpp"
#include "io/config/internal.hpp"
#include "model/input_rules.hpp"
#include "model/irregularity.hpp"
#include "model/rail_irregularities.hpp"
#include "model/random_profile.hpp"
#include "model/support_profile.hpp"
#include "model/track_defects.hpp"
#include "model/wheel_defects.hpp"

namespace dati::io::config_detail {
namespace {

// ----------------------------------------------------------------------------------------------
// Bindings: where a key's value lives in the Config.

template <class T>
struct Binding {
  std::function<T&(Config&, std::size_t)> get;
  std::function<const T&(const Config&, std::size_t)> get_const;
};

template <class Section, class T>
Binding<T> field(Section Config::*section, T Section::*member) {
  return {[section, member](Config& c, std::size_t) -> T& { return (c.*section).*member; },
          [section, member](const Config& c, std::size_t) -> const T& { return (c.*section).*member; }};
}

/// A field of the i-th section of a numbered family ([irregularity.N], [defect.N]).
template <class Section, class T>
Binding<T> numbered_field(std::vector<Section> Config::*list, T Section::*member) {
  return {[list, member](Config& c, std::size_t i) -> T& { return (c.*list).at(i).*member; },
          [list, member](const Config& c, std::size_t i) -> const T& { return (c.*list).at(i).*member; }};
}

/// A field of [settlement], whose presence makes the run a settlement run (Config::settlement): a
/// key given creates the section (with the defaults of model::SettlementParams); read while it is
/// absent, the defaults.
template <class T>
Binding<T> settlement_field(T model::SettlementParams::*member) {
  return {[member](Config& c, std::size_t) -> T& {
            if (!c.settlement) c.settlement.emplace();
            return (*c.settlement).*member;
          },
          [member](const Config& c, std::size_t) -> const T& {
            static const model::SettlementParams defaults;
            return (c.settlement ? *c.settlement : defaults).*member;
          }};
}

template <class Section>
Family family(const char* name, std::vector<Section> Config::*list) {
  return {name,
          [list](Config& c, const std::string& section) {
            Section element;
            element.name = section;
            (c.*list).push_back(element);
          },
          [list](const Config& c) { return (c.*list).size(); },
          [list](const Config& c, std::size_t i) { return (c.*list)[i].name; }};
}

template <class T>
KeySpec key(const char* section, const char* name, const char* unit, Binding<T> binding, Codec<T> codec,
            const char* help) {
  KeySpec spec;
  spec.section = section;
  spec.key = name;
  spec.unit = unit;
  spec.allowed = codec.allowed;
  spec.help = help;
  spec.parse = [binding, parse = codec.parse, unit = std::string(unit)](Config& c, std::size_t i,
                                                                        const std::string& value) {
    T parsed = binding.get_const(c, i);
    std::string refusal = parse(value, parsed);
    if (!refusal.empty()) return unit.empty() ? refusal : refusal + " (" + unit + ")";
    binding.get(c, i) = std::move(parsed);
    return std::string();
  };
  spec.print = [binding, print = codec.print](const Config& c, std::size_t i) {
    return print(binding.get_const(c, i));
  };
  return spec;
}

// ----------------------------------------------------------------------------------------------
// The support that varies along the line: [zone.N], [field.N], [track] supports_file.

/// The support keys a zone sets: `key` of [zone.N] is an optional real (empty: the zone leaves the
/// key alone), kept in ZoneParams::values in the order the keys were given.
KeySpec zone_value_key(model::SupportKey support) {
  const bool spacing = support == model::SupportKey::SleeperSpacing;
  const Codec<std::optional<double>> codec = optional_real(spacing ? kPositive : kNonNegative);
  const std::string unit = model::support_key_unit(support);
  auto find = [support](auto& zone) {
    return std::find_if(zone.values.begin(), zone.values.end(),
                        [support](const auto& entry) { return entry.first == support; });
  };
  KeySpec spec;
  spec.section = "zone.N";
  spec.key = model::support_key_name(support);
  spec.unit = unit;
  spec.allowed = codec.allowed;
  spec.help = spacing ? "the sleeper spacing in the zone (the bay after each sleeper takes the value at that "
                        "sleeper; its track.elements_per_bay rail elements divide it evenly); empty: "
                        "track.sleeper_spacing"
                      : std::string("the zone's ") + model::support_key_name(support) +
                            "; empty: the value outside the zone";
  spec.printed_when_set = true;
  spec.parse = [codec, unit, find, support](Config& c, std::size_t i, const std::string& value) {
    model::ZoneParams& zone = c.zones.at(i);
    std::optional<double> parsed;
    if (const std::string refusal = codec.parse(value, parsed); !refusal.empty()) {
      return refusal + " (" + unit + ")";
    }
    const auto it = find(zone);
    if (!parsed) {
      if (it != zone.values.end()) zone.values.erase(it);
    } else if (it != zone.values.end()) {
      it->second = *parsed;
    } else {
      zone.values.emplace_back(support, *parsed);
    }
    return std::string();
  };
  spec.print = [find](const Config& c, std::size_t i) {
    const model::ZoneParams& zone = c.zones.at(i);
    const auto it = find(zone);
    return it == zone.values.end() ? std::string() : format_real(it->second);
  };
  return spec;
}

/// `ramp` of [zone.N]: sets ramp_in and ramp_out both. Printed as ramp_in and ramp_out only.
KeySpec zone_ramp_key() {
  const Codec<std::optional<double>> codec = optional_real(kNonNegative);
  KeySpec spec;
  spec.section = "zone.N";
  spec.key = "ramp";
  spec.unit = "m";
  spec.allowed = codec.allowed;
  spec.help = "length of the linear ramp at both ends (sets ramp_in and ramp_out; not with them); 0: a step";
  spec.printed_when_set = true;
  spec.parse = [codec](Config& c, std::size_t i, const std::string& value) {
    std::optional<double> parsed;
    if (const std::string refusal = codec.parse(value, parsed); !refusal.empty()) return refusal + " (m)";
    if (parsed) c.zones.at(i).ramp_in = c.zones.at(i).ramp_out = *parsed;
    return std::string();
  };
  spec.print = [](const Config&, std::size_t) { return std::string(); };
  return spec;
}

/// `key` of [field.N]: one of the support keys but the spacing.
Codec<model::SupportKey> field_key_codec() {
  std::vector<std::pair<std::string, model::SupportKey>> table;
  for (int k = 0; k < model::kSupportKeyCount; ++k) {
    const auto key = static_cast<model::SupportKey>(k);
    if (key != model::SupportKey::SleeperSpacing) table.emplace_back(model::support_key_name(key), key);
  }
  Codec<model::SupportKey> codec = words<model::SupportKey>(table);
  codec.parse = [parse = codec.parse, allowed = codec.allowed](std::string_view text,
                                                               model::SupportKey& out) -> std::string {
    if (text == "sleeper_spacing" || text == "track.sleeper_spacing") {
      return "the spacing varies in [zone.N] only; expected one of " + allowed;
    }
    return parse(text, out);
  };
  return codec;
}

/// [track] supports_file: the CSV file's name; io reads it after parsing (resolve_support_table).
KeySpec supports_file_key() {
  KeySpec spec;
  spec.section = "track";
  spec.key = "supports_file";
  spec.allowed = "empty (none) | a CSV file";
  spec.help =
      "CSV file of measured support values: a header line `x` (m) or `sleeper` (index from 0), then any of "
      "the support keys pad.stiffness ... formation.damping; one row per position; a relative path is "
      "taken from the directory of the INI file (docs/input.md, [zone.N])";
  spec.parse = [](Config& c, std::size_t, const std::string& value) {
    if (value.empty()) {
      c.support_table.reset();
    } else {
      model::SupportTableParams table;
      table.file = value;
      c.support_table = std::move(table);
    }
    return std::string();
  };
  spec.print = [](const Config& c, std::size_t) {
    return c.support_table ? c.support_table->file : std::string();
  };
  return spec;
}

std::vector<KeySpec> make_schema() {
  using namespace model;
  const char* irr = "irregularity.N";
  const char* defect = "defect.N";
  const char* wheel = "wheel_defect.N";
  // One line per key. The default of every key is the member initialiser in model/parameters.hpp.
  std::vector<KeySpec> schema = {
      key("analysis", "type", "", field(&Config::analysis, &AnalysisParams::type),
          words<AnalysisType>({{"dynamic", AnalysisType::Dynamic}, {"static", AnalysisType::Static}}),
          "dynamic: the train runs over the track (Newmark); static: its static wheel loads at their start "
          "positions"),
      key("analysis", "start", "", field(&Config::analysis, &AnalysisParams::start),
          words<StartState>({{"static", StartState::Static}, {"rest", StartState::Rest}}),
          "dynamic runs: start from static equilibrium under the train's weight, or at rest with the load "
          "dropped on"),

      key("track", "sleepers", "", field(&Config::track, &TrackParams::sleepers),
          integer<std::int64_t>(model::kMinimumSleepers),
          "number of supports (sleepers) in the finite track; sleeper i is at x = i * sleeper_spacing"),
      key("track", "sleeper_spacing", "m", field(&Config::track, &TrackParams::sleeper_spacing),
          real(kPositive), "distance between consecutive sleepers, the same along the whole track"),
      key("track", "elements_per_bay", "", field(&Config::track, &TrackParams::elements_per_bay),
          integer<int>(1), "rail beam elements between two supports"),
      key("track", "ends", "", field(&Config::track, &TrackParams::ends),
          words<TrackEnds>({{"semi-infinite", TrackEnds::SemiInfinite},
                            {"clamped", TrackEnds::Clamped},
                            {"free", TrackEnds::Free}}),
          "boundary of the rail at both ends: semi-infinite boundary elements, clamped (w = theta = 0) or "
          "free"),
      supports_file_key(),

      key("rail", "beam", "", field(&Config::rail, &RailParams::beam),
          words<BeamTheory>(
              {{"timoshenko", BeamTheory::Timoshenko}, {"euler-bernoulli", BeamTheory::EulerBernoulli}}),
          "rail beam theory: timoshenko (shear deformation + rotary inertia) or euler-bernoulli"),
      key("rail", "youngs_modulus", "Pa", field(&Config::rail, &RailParams::youngs_modulus), real(kPositive),
          "Young's modulus E of the rail steel"),
      key("rail", "shear_modulus", "Pa", field(&Config::rail, &RailParams::shear_modulus), real(kPositive),
          "shear modulus G of the rail steel"),
      key("rail", "area", "m^2", field(&Config::rail, &RailParams::area), real(kPositive),
          "cross-section area A of the rail"),
      key("rail", "second_moment", "m^4", field(&Config::rail, &RailParams::second_moment), real(kPositive),
          "second moment of area I of the rail (vertical bending)"),
      key("rail", "shear_coefficient", "", field(&Config::rail, &RailParams::shear_coefficient),
          real(kShearCoefficient), "Timoshenko shear coefficient kappa (shear area = kappa A)"),
      key("rail", "mass_per_length", "kg/m", field(&Config::rail, &RailParams::mass_per_length),
          real(kPositive), "rail mass per unit length"),
      key("rail", "damping_ratio_1", "", field(&Config::rail, &RailParams::damping_ratio_1), real(kRatio),
          "Rayleigh damping of the rail: modal damping ratio at damping_frequency_1 (paper eq. 2-4)"),
      key("rail", "damping_frequency_1", "Hz", field(&Config::rail, &RailParams::damping_frequency_1),
          real(kPositive), "frequency of the first Rayleigh damping ratio"),
      key("rail", "damping_ratio_2", "", field(&Config::rail, &RailParams::damping_ratio_2), real(kRatio),
          "Rayleigh damping of the rail: modal damping ratio at damping_frequency_2"),
      key("rail", "damping_frequency_2", "Hz", field(&Config::rail, &RailParams::damping_frequency_2),
          real(kPositive), "frequency of the second Rayleigh damping ratio (> damping_frequency_1)"),

      key("pad", "stiffness", "N/m", field(&Config::pad, &PadParams::stiffness), real(kPositive),
          "rail pad stiffness per rail seat"),
      key("pad", "damping", "N s/m", field(&Config::pad, &PadParams::damping), real(kNonNegative),
          "rail pad damping per rail seat"),

      key("sleeper", "model", "", field(&Config::sleeper, &SleeperParams::model),
          words<SleeperModel>({{"rigid", SleeperModel::Rigid}, {"beam", SleeperModel::Beam}}),
          "rigid: lumped sleeper mass; beam: half sleeper as a Timoshenko beam on a visco-elastic "
          "foundation"),
      key("sleeper", "mass", "kg", field(&Config::sleeper, &SleeperParams::mass), real(kPositive),
          "model = rigid: sleeper mass per rail seat (half a sleeper)"),
      // model = beam: the half sleeper, y from its end (0) to the track centre (length).
      key("sleeper", "length", "m", field(&Config::sleeper, &SleeperParams::length), real(kPositive),
          "model = beam: half sleeper length, end to track centre"),
      key("sleeper", "rail_seat", "m", field(&Config::sleeper, &SleeperParams::rail_seat), real(kNonNegative),
          "model = beam: y of the rail seat from the sleeper end (<= length - centre_length)"),
      key("sleeper", "elements", "", field(&Config::sleeper, &SleeperParams::elements), integer<int>(1, 200),
          "model = beam: beam elements of the half sleeper (at least the mesh's 2 or 3 segments)"),
      key("sleeper", "youngs_modulus", "Pa", field(&Config::sleeper, &SleeperParams::youngs_modulus),
          real(kPositive), "model = beam: Young's modulus of the sleeper concrete"),
      key("sleeper", "shear_modulus", "Pa", field(&Config::sleeper, &SleeperParams::shear_modulus),
          real(kPositive), "model = beam: shear modulus of the sleeper concrete"),
      key("sleeper", "shear_coefficient", "", field(&Config::sleeper, &SleeperParams::shear_coefficient),
          real(kShearCoefficient), "model = beam: Timoshenko shear coefficient of the sleeper section"),
      key("sleeper", "density", "kg/m^3", field(&Config::sleeper, &SleeperParams::density),
          real(kNonNegative), "model = beam: density of the sleeper"),
      key("sleeper", "height", "m", field(&Config::sleeper, &SleeperParams::height), real(kPositive),
          "model = beam: section height outside the centre part"),
      key("sleeper", "width", "m", field(&Config::sleeper, &SleeperParams::width), real(kPositive),
          "model = beam: mean section width outside the centre part"),
      key("sleeper", "centre_length", "m", field(&Config::sleeper, &SleeperParams::centre_length),
          real(kNonNegative), "model = beam: length of the centre part, from the track centre"),
      key("sleeper", "centre_height", "m", field(&Config::sleeper, &SleeperParams::centre_height),
          real(kPositive), "model = beam: section height in the centre part"),
      key("sleeper", "centre_width", "m", field(&Config::sleeper, &SleeperParams::centre_width),
          real(kPositive), "model = beam: mean section width in the centre part"),
      key("sleeper", "heights", "m", field(&Config::sleeper, &SleeperParams::heights), real_list(kPositive),
          "model = beam: per-element section heights, end to centre (empty or one per element; replaces "
          "height and centre_height)"),
      key("sleeper", "widths", "m", field(&Config::sleeper, &SleeperParams::widths), real_list(kPositive),
          "model = beam: per-element section widths, end to centre (empty or one per element; replaces width "
          "and centre_width)"),
      key("sleeper", "foundation_stiffness", "N/m^2",
          field(&Config::sleeper, &SleeperParams::foundation_stiffness), real_or_auto(kNonNegative),
          "model = beam: foundation modulus under the sleeper outside the centre part; auto: the value that "
          "makes the whole foundation equal ballast.stiffness"),
      key("sleeper", "foundation_damping", "N s/m^2",
          field(&Config::sleeper, &SleeperParams::foundation_damping), real_or_auto(kNonNegative),
          "model = beam: foundation damping per length; auto: from ballast.damping likewise"),
      key("sleeper", "centre_factor", "", field(&Config::sleeper, &SleeperParams::centre_factor),
          real(kNonNegative),
          "model = beam: factor of the foundation stiffness and damping under the centre part"),

      key("ballast", "mass", "kg", field(&Config::ballast, &BallastParams::mass), real(kPositive),
          "vibrating ballast mass per rail seat"),
      key("ballast", "stiffness", "N/m", field(&Config::ballast, &BallastParams::stiffness), real(kPositive),
          "ballast stiffness, sleeper to ballast mass, per rail seat"),
      key("ballast", "damping", "N s/m", field(&Config::ballast, &BallastParams::damping), real(kNonNegative),
          "ballast damping, sleeper to ballast mass, per rail seat"),
      key("ballast", "shear_stiffness", "N/m", field(&Config::ballast, &BallastParams::shear_stiffness),
          real(kNonNegative),
          "shear (interlocking) stiffness between neighbouring ballast masses (paper eq. 7)"),
      key("ballast", "shear_damping", "N s/m", field(&Config::ballast, &BallastParams::shear_damping),
          real(kNonNegative), "shear damping between neighbouring ballast masses"),

      key("formation", "stiffness", "N/m", field(&Config::formation, &FormationParams::stiffness),
          real(kPositive), "formation (subgrade) stiffness, ballast mass to ground, per rail seat"),
      key("formation", "damping", "N s/m", field(&Config::formation, &FormationParams::damping),
          real(kNonNegative), "formation damping, ballast mass to ground, per rail seat"),

      key("vehicle", "model", "", field(&Config::vehicle, &VehicleParams::model),
          words<VehicleModel>(
              {{"half-car", VehicleModel::HalfCar}, {"moving-force", VehicleModel::MovingForce}}),
          "half-car: 10-DOF vehicles of the paper; moving-force: constant wheel loads (validation)"),
      key("vehicle", "wheel_loads", "N", field(&Config::vehicle, &VehicleParams::wheel_loads),
          real_list(kPositive), "moving-force only: the load of each wheel on the single rail"),
      key("vehicle", "wheel_offsets", "m", field(&Config::vehicle, &VehicleParams::wheel_offsets),
          real_list(kNonNegative),
          "moving-force only: distance of each wheel behind the leading wheel, one per load"),
      key("vehicle", "count", "", field(&Config::vehicle, &VehicleParams::count), integer<int>(1, 10000),
          "number of half-car vehicles in the train (the contact solve holds a matrix of wheels x wheels)"),
      key("vehicle", "length", "m", field(&Config::vehicle, &VehicleParams::length), real(kPositive),
          "distance between the centres of consecutive vehicles"),
      key("vehicle", "carbody_mass", "kg", field(&Config::vehicle, &VehicleParams::carbody_mass),
          real(kPositive), "carbody mass, whole vehicle"),
      key("vehicle", "carbody_pitch_inertia", "kg m^2",
          field(&Config::vehicle, &VehicleParams::carbody_pitch_inertia), real(kPositive),
          "carbody pitch moment of inertia, whole vehicle"),
      key("vehicle", "bogie_mass", "kg", field(&Config::vehicle, &VehicleParams::bogie_mass), real(kPositive),
          "mass of one bogie frame"),
      key("vehicle", "bogie_pitch_inertia", "kg m^2",
          field(&Config::vehicle, &VehicleParams::bogie_pitch_inertia), real(kPositive),
          "pitch moment of inertia of one bogie frame"),
      key("vehicle", "wheelset_mass", "kg", field(&Config::vehicle, &VehicleParams::wheelset_mass),
          real(kPositive), "mass of one wheelset (both wheels)"),
      key("vehicle", "primary_stiffness", "N/m", field(&Config::vehicle, &VehicleParams::primary_stiffness),
          real(kPositive), "primary suspension stiffness per wheelset (both sides)"),
      key("vehicle", "primary_damping", "N s/m", field(&Config::vehicle, &VehicleParams::primary_damping),
          real(kNonNegative), "primary suspension damping per wheelset (both sides)"),
      key("vehicle", "secondary_stiffness", "N/m",
          field(&Config::vehicle, &VehicleParams::secondary_stiffness), real(kPositive),
          "secondary suspension stiffness per bogie (both sides)"),
      key("vehicle", "secondary_damping", "N s/m", field(&Config::vehicle, &VehicleParams::secondary_damping),
          real(kNonNegative), "secondary suspension damping per bogie (both sides)"),
      key("vehicle", "bogie_spacing", "m", field(&Config::vehicle, &VehicleParams::bogie_spacing),
          real(kPositive), "distance between the two bogie centres of a vehicle"),
      key("vehicle", "wheelbase", "m", field(&Config::vehicle, &VehicleParams::wheelbase), real(kPositive),
          "distance between the two axles of a bogie"),
      key("vehicle", "speed", "m/s", field(&Config::vehicle, &VehicleParams::speed), real(kNonNegative),
          "train speed, towards +x"),
      key("vehicle", "start_position", "m", field(&Config::vehicle, &VehicleParams::start_position),
          real_or_auto(),
          "x of the leading wheel at t = 0; auto: the last wheel two sleeper spacings into the track"),

      key("contact", "model", "", field(&Config::contact, &ContactParams::model),
          words<ContactModel>({{"hertz", ContactModel::Hertz}, {"linear", ContactModel::Linear}}),
          "wheel-rail contact law: hertz f = C_H d^1.5 or linear f = K_H d (both zero when d <= 0)"),
      key("contact", "hertz_coefficient", "N/m^1.5",
          field(&Config::contact, &ContactParams::hertz_coefficient), real(kNonNegative),
          "Hertz coefficient C_H; 0: derived from wheel_radius (Zhai: G = 4.57 R^-0.149 1e-8)"),
      key("contact", "wheel_radius", "m", field(&Config::contact, &ContactParams::wheel_radius),
          real(kPositive), "wheel rolling radius"),
      key("contact", "linear_stiffness", "N/m", field(&Config::contact, &ContactParams::linear_stiffness),
          real(kPositive), "contact stiffness K_H of the linear contact law"),
      key("contact", "patch_length", "m", field(&Config::contact, &ContactParams::patch_length),
          real_or_auto(kNonNegative),
          "length of rail over which a wheel's force is spread uniformly (at most one rail element); auto: "
          "the Hertz chord 2 sqrt(R delta) under the mean static wheel load (14 mm for the ICE2); 0: a point "
          "load"),

      key("time", "step", "s", field(&Config::time, &TimeParams::step), real(kPositive), "time step"),
      key("time", "duration", "s", field(&Config::time, &TimeParams::duration), real(kNonNegative),
          "simulated time; 0: until the last wheel is two sleeper spacings past the middle sleeper"),
      key("time", "newmark_beta", "", field(&Config::time, &TimeParams::newmark_beta), real(kPositive),
          "Newmark beta; unconditionally stable for beta >= (1/2 + gamma)^2 / 4"),
      key("time", "newmark_gamma", "", field(&Config::time, &TimeParams::newmark_gamma), real(kNewmarkGamma),
          "Newmark gamma; 1/2 (with beta = 1/4: average acceleration, no numerical damping)"),
      key("time", "integrator", "", field(&Config::time, &TimeParams::integrator),
          words<TimeIntegratorType>({{"newmark", TimeIntegratorType::Newmark},
                                     {"generalized-alpha", TimeIntegratorType::GeneralizedAlpha}}),
          "newmark (newmark_beta, newmark_gamma) or generalized-alpha (Chung-Hulbert, from rho_infinity; "
          "the Newmark keys are then not used)"),
      key("time", "rho_infinity", "", field(&Config::time, &TimeParams::rho_infinity), real(kRhoInfinity),
          "generalized-alpha: spectral radius at infinite frequency; 1: no numerical damping (average "
          "acceleration), 0: the high modes annihilated in one step"),

      key("solver", "type", "", field(&Config::solver, &SolverParams::type),
          words<SolverType>({{"frontal", SolverType::Frontal},
                             {"band", SolverType::Band},
                             {"cholmod", SolverType::Cholmod}}),
          "linear solver: frontal (out-of-core capable), band (in-core variable band) or cholmod "
          "(reference)"),
      key("solver", "scratch_dir", "", field(&Config::solver, &SolverParams::scratch_dir), text(true),
          "directory of the frontal solver's scratch file; empty: the system temp directory"),
      key("solver", "memory_budget", "bytes", field(&Config::solver, &SolverParams::memory_budget), bytes(),
          "bytes of factor buffers the frontal solver may hold; 0: keep the whole factor in memory"),
      key("solver", "window_tolerance", "", field(&Config::solver, &SolverParams::window_tolerance),
          real(kNonNegative), "active-window time steps on long tracks; 0: a full solve every step"),

      key("output", "file", "", field(&Config::output, &OutputParams::file), text(false),
          "HDF5 result file (overwritten)"),
      key("output", "summary", "", field(&Config::output, &OutputParams::summary), text(true),
          "JSON summary file written at the end of the run; empty: none"),
      key("output", "snapshot_interval", "", field(&Config::output, &OutputParams::snapshot_interval),
          integer<std::int64_t>(0),
          "steps between whole-track snapshots (/snapshots and the .xmf file for ParaView); 0: none"),
      key("output", "record_interval", "", field(&Config::output, &OutputParams::record_interval),
          integer<std::int64_t>(1),
          "the time series in /observables keep every N-th step (and step 0 and the last step); maxima, "
          "envelopes and the JSON summary still cover every step"),
      key("output", "compression", "", field(&Config::output, &OutputParams::compression),
          integer<std::int64_t>(0, 9),
          "deflate level of the time series and snapshots (/observables, /snapshots): 1 (fastest) to 9 "
          "(smallest), 0: not compressed (about a third larger, written faster); fletcher32 "
          "checksums either way"),

      key("settlement", "law", "", settlement_field(&SettlementParams::law),
          words<SettlementLawType>({{"varandas", SettlementLawType::Varandas},
                                    {"sato", SettlementLawType::Sato},
                                    {"li-selig", SettlementLawType::LiSelig}}),
          "the accumulation law of the permanent settlement (docs/settlement.md): varandas, sato (both "
          "driven by the sleeper-ballast force) or li-selig (the formation, driven by the "
          "ballast-formation force)"),
      key("settlement", "passages", "", settlement_field(&SettlementParams::passages), count(1),
          "the train passages to accumulate"),
      key("settlement", "max_increment", "m", settlement_field(&SettlementParams::max_increment),
          real(kPositive),
          "the largest settlement change of any sleeper in one stage: each stage jumps over as many "
          "passages as keep every sleeper within it (at least one)"),
      key("settlement", "max_differential_increment", "m",
          settlement_field(&SettlementParams::max_differential_increment), real(kNonNegative),
          "the largest difference in one stage between a sleeper's settlement change and the mean of its "
          "neighbours' (the change of the bed's shape, which changes the next stage's forces); 0: no limit"),
      key("settlement", "coupled", "", settlement_field(&SettlementParams::coupled),
          words<bool>({{"true", true}, {"false", false}}),
          "true: every stage runs the train over the settled track; false: the first stage's forces "
          "drive every stage"),
      key("settlement", "max_stages", "", settlement_field(&SettlementParams::max_stages),
          integer<std::int64_t>(1),
          "the most stages of a run: reached, the run stops incomplete (`dati run --resume` goes on)"),
      key("settlement.varandas", "alpha", "", settlement_field(&SettlementParams::varandas_alpha),
          real(kNonNegative), "Varandas: the load exponent"),
      key("settlement.varandas", "beta", "", settlement_field(&SettlementParams::varandas_beta),
          real(kNonNegative), "Varandas: the cycle exponent"),
      key("settlement.varandas", "gamma", "m", settlement_field(&SettlementParams::varandas_gamma),
          real(kNonNegative), "Varandas: the settlement of the reference test"),
      key("settlement.varandas", "reference_force", "N",
          settlement_field(&SettlementParams::varandas_reference_force), real(kPositive),
          "Varandas: the reference test's force F0"),
      key("settlement.varandas", "reference_cycles", "",
          settlement_field(&SettlementParams::varandas_reference_cycles), real(kAtLeastOne),
          "Varandas: the reference test's load cycles N0"),
      key("settlement.sato", "gamma", "m", settlement_field(&SettlementParams::sato_gamma),
          real(kNonNegative), "Sato: the initial (compaction) settlement"),
      key("settlement.sato", "alpha", "1/cycle", settlement_field(&SettlementParams::sato_alpha),
          real(kPositive), "Sato: the rate of the initial settlement's exponential"),
      key("settlement.sato", "beta", "m/cycle", settlement_field(&SettlementParams::sato_beta),
          real(kNonNegative), "Sato: the settlement per cycle at the reference force"),
      key("settlement.sato", "reference_force", "N",
          settlement_field(&SettlementParams::sato_reference_force), real(kPositive),
          "Sato: the reference force of the rate term"),
      key("settlement.sato", "exponent", "", settlement_field(&SettlementParams::sato_exponent),
          real(kNonNegative), "Sato: the load's exponent in the rate term"),
      key("settlement.li_selig", "soil", "", settlement_field(&SettlementParams::li_selig_soil),
          word_string({"CH", "CL", "MH", "ML"}),
          "Li & Selig: the soil class of the formation, for the published a, b, m"),
      key("settlement.li_selig", "strength", "Pa", settlement_field(&SettlementParams::li_selig_strength),
          real(kPositive), "Li & Selig: the soil's compressive strength sigma_s"),
      key("settlement.li_selig", "area", "m^2", settlement_field(&SettlementParams::li_selig_area),
          real(kPositive), "Li & Selig: the area the ballast-formation force spreads over at the formation"),
      key("settlement.li_selig", "thickness", "m", settlement_field(&SettlementParams::li_selig_thickness),
          real(kPositive), "Li & Selig: the thickness of the formation layer"),

      key(irr, "type", "", numbered_field(&Config::irregularities, &IrregularityParams::type),
          word_string(irregularity_types()),
          "shape of the rail irregularity; each type reads its own keys below and ignores the others "
          "(docs/irregularities.md)"),
      key(irr, "start", "m", numbered_field(&Config::irregularities, &IrregularityParams::start),
          real(kAnyReal), "x where the irregularity begins"),
      key(irr, "length", "m", numbered_field(&Config::irregularities, &IrregularityParams::length),
          real(kPositive), "length of the irregularity along the track"),
      key(irr, "depth", "m", numbered_field(&Config::irregularities, &IrregularityParams::depth),
          real(kAnyReal),
          "v-shape, cosine-dip, bad-weld: depth, > 0 lowers the rail surface (a dip), < 0 a bump; "
          "rail-joint-step: the step height, > 0 steps down"),
      key(irr, "angle", "rad", numbered_field(&Config::irregularities, &IrregularityParams::angle),
          real(Range{0.0, false, std::numbers::pi, false}),
          "dipped-joint: the total angle 2 alpha between the rail ends; depth (length/2) tan alpha (linear) "
          "or (length/pi) tan alpha (cosine)"),
      key(irr, "shape", "", numbered_field(&Config::irregularities, &IrregularityParams::shape),
          word_string(ramp_shape_names()),
          "dipped-joint: linear (a V) or cosine arms; rail-joint-step: linear or cosine ramp"),
      key(irr, "end", "m", numbered_field(&Config::irregularities, &IrregularityParams::end),
          optional_real(kAnyReal),
          "corrugation, random: x where it ends (> start); empty: the track's end, (sleepers - 1) * "
          "sleeper_spacing"),
      key(irr, "wavelength", "m", numbered_field(&Config::irregularities, &IrregularityParams::wavelength),
          real(kPositive), "corrugation: wavelength"),
      key(irr, "amplitude", "m", numbered_field(&Config::irregularities, &IrregularityParams::amplitude),
          real(kAnyReal), "corrugation: amplitude of the sine (its sign sets the phase)"),
      key(irr, "taper", "m", numbered_field(&Config::irregularities, &IrregularityParams::taper),
          optional_real(kPositive),
          "corrugation, random: cosine taper at both ends (<= (end - start)/2); empty: corrugation one "
          "wavelength, random 5 m (or (end - start)/4 if shorter)"),
      key(irr, "spectrum", "", numbered_field(&Config::irregularities, &IrregularityParams::spectrum),
          word_string(track_spectrum_names()),
          "random: FRA class 1-6 (6 the best track) or German (ERRI) low / high interference spectrum"),
      key(irr, "wavelength_min", "m",
          numbered_field(&Config::irregularities, &IrregularityParams::wavelength_min),
          optional_real(kPositive), "random: shortest wavelength of the band; empty: FRA 1.524, German 1"),
      key(irr, "wavelength_max", "m",
          numbered_field(&Config::irregularities, &IrregularityParams::wavelength_max),
          optional_real(kPositive),
          "random: longest wavelength of the band (> wavelength_min); empty: FRA 304.8, German 80"),
      key(irr, "harmonics", "", numbered_field(&Config::irregularities, &IrregularityParams::harmonics),
          integer<int>(1, 1000000),
          "random: number of harmonics, equally spaced in wavenumber over the band"),
      key(irr, "seed", "", numbered_field(&Config::irregularities, &IrregularityParams::seed),
          integer<std::int64_t>(0),
          "random: seed of the phases (SplitMix64); same keys and seed, same profile bit for bit"),
      key(irr, "file", "", numbered_field(&Config::irregularities, &IrregularityParams::file), text(true),
          "measured: CSV file of x,r rows (m), linearly interpolated; a relative path is taken from the "
          "directory of the INI file (of the working directory on the command line)"),

      key(wheel, "type", "", numbered_field(&Config::wheel_defects, &WheelDefectParams::type),
          word_string(wheel_defect_types()),
          "the wheel defect: a wheel flat or out-of-roundness (one harmonic), repeating every revolution"),
      key(wheel, "shape", "", numbered_field(&Config::wheel_defects, &WheelDefectParams::shape),
          word_string(wheel_flat_shape_names()), "flat: new (the chord) or rounded (haversine)"),
      key(wheel, "length", "m", numbered_field(&Config::wheel_defects, &WheelDefectParams::length),
          real(kPositive), "flat: the chord length L (< 2 wheel_radius)"),
      key(wheel, "depth", "m", numbered_field(&Config::wheel_defects, &WheelDefectParams::depth),
          optional_real(kPositive),
          "rounded flat: depth (< wheel_radius); empty: the new flat's R - sqrt(R^2 - L^2/4); an error for "
          "new flats"),
      key(wheel, "wheel_radius", "m",
          numbered_field(&Config::wheel_defects, &WheelDefectParams::wheel_radius), optional_real(kPositive),
          "radius R of the defective wheel; empty: contact.wheel_radius"),
      key(wheel, "order", "", numbered_field(&Config::wheel_defects, &WheelDefectParams::order),
          integer<int>(1), "out-of-round: harmonic order n, waves per revolution"),
      key(wheel, "amplitude", "m", numbered_field(&Config::wheel_defects, &WheelDefectParams::amplitude),
          real(kNonNegative), "out-of-round: amplitude of r_w = amplitude cos(n s / R + phase)"),
      key(wheel, "phase", "rad", numbered_field(&Config::wheel_defects, &WheelDefectParams::phase),
          real(kAnyReal), "out-of-round: phase"),
      key(wheel, "position", "m", numbered_field(&Config::wheel_defects, &WheelDefectParams::position),
          real(kAnyReal),
          "x at which the defect's origin (a flat's leading edge) is under the wheel; repeats every 2 pi R"),
      key(wheel, "wheels", "", numbered_field(&Config::wheel_defects, &WheelDefectParams::wheels),
          integer_list(1, "every wheel"),
          "the wheels that carry it, numbered from 1 = the leading wheel in train order (half-car vehicle v: "
          "4v - 3 .. 4v)"),

      key(defect, "type", "", numbered_field(&Config::defects, &TrackDefectParams::type),
          words<TrackDefectType>(
              {{track_defect_type_name(TrackDefectType::HangingSleeper), TrackDefectType::HangingSleeper},
               {track_defect_type_name(TrackDefectType::Fastening), TrackDefectType::Fastening},
               {track_defect_type_name(TrackDefectType::Ballast), TrackDefectType::Ballast},
               {track_defect_type_name(TrackDefectType::Formation), TrackDefectType::Formation},
               {track_defect_type_name(TrackDefectType::RailJoint), TrackDefectType::RailJoint}}),
          "the track defect: hanging-sleeper (gap under it), fastening (pad factors), ballast, formation "
          "(support factors) or rail-joint (rail bending stiffness factor)"),
      key(defect, "sleeper", "", numbered_field(&Config::defects, &TrackDefectParams::sleeper),
          optional_integer(0),
          "the sleeper it is at (index from 0); or give start and end, or for a rail joint x"),
      key(defect, "start", "m", numbered_field(&Config::defects, &TrackDefectParams::start),
          optional_real(kAnyReal), "with end: the defect is at every sleeper with start <= x <= end"),
      key(defect, "end", "m", numbered_field(&Config::defects, &TrackDefectParams::end),
          optional_real(kAnyReal), "with start: the end of the range of sleepers (>= start)"),
      key(defect, "x", "m", numbered_field(&Config::defects, &TrackDefectParams::x), optional_real(kAnyReal),
          "rail-joint: at the rail node nearest x"),
      key(defect, "stiffness_factor", "",
          numbered_field(&Config::defects, &TrackDefectParams::stiffness_factor), real(kNonNegative),
          "fastening, ballast, formation: factor on the stiffness there"),
      key(defect, "damping_factor", "", numbered_field(&Config::defects, &TrackDefectParams::damping_factor),
          real(kNonNegative), "fastening, ballast, formation: factor on the damping there"),
      key(defect, "bending_factor", "", numbered_field(&Config::defects, &TrackDefectParams::bending_factor),
          real(kUnitInterval), "rail-joint: factor on EI of the two rail elements at the joint node"),
      key(defect, "gap", "m", numbered_field(&Config::defects, &TrackDefectParams::gap), real(kNonNegative),
          "hanging-sleeper: the gap between sleeper and ballast; the ballast acts once z_s - z_b >= gap"),
  };
  const char* zone = "zone.N";
  const char* rf = "field.N";
  schema.insert(
      schema.end(),
      {key(zone, "start", "m", numbered_field(&Config::zones, &ZoneParams::start), real(kNonNegative),
           "x where the zone begins (the sleepers with start <= x <= end are in it)"),
       key(zone, "end", "m", numbered_field(&Config::zones, &ZoneParams::end), real(kNonNegative),
           "x where the zone ends (> start)"),
       zone_ramp_key(),
       key(zone, "ramp_in", "m", numbered_field(&Config::zones, &ZoneParams::ramp_in), real(kNonNegative),
           "length of the linear ramp from the outside value at start to the zone's value; 0: a step"),
       key(zone, "ramp_out", "m", numbered_field(&Config::zones, &ZoneParams::ramp_out), real(kNonNegative),
           "length of the linear ramp back to the outside value at end (ramp_in + ramp_out <= end - "
           "start); 0: a step")});
  for (int k = 0; k < kSupportKeyCount; ++k) schema.push_back(zone_value_key(static_cast<SupportKey>(k)));
  schema.insert(
      schema.end(),
      {key(rf, "key", "", numbered_field(&Config::fields, &SupportFieldParams::key), field_key_codec(),
           "the support key the field varies: its value is multiplied by F(x) / (its uniform value)"),
       key(rf, "distribution", "", numbered_field(&Config::fields, &SupportFieldParams::distribution),
           words<FieldDistribution>(
               {{"lognormal", FieldDistribution::Lognormal}, {"normal", FieldDistribution::Normal}}),
           "the distribution of F at each sleeper: lognormal (positive always) or normal"),
       key(rf, "mean", "", numbered_field(&Config::fields, &SupportFieldParams::mean),
           optional_real(kPositive), "mean of F, in the key's unit; empty: the key's uniform value"),
       key(rf, "cov", "", numbered_field(&Config::fields, &SupportFieldParams::cov), real(kNonNegative),
           "coefficient of variation of F (standard deviation / mean)"),
       key(rf, "correlation_length", "m",
           numbered_field(&Config::fields, &SupportFieldParams::correlation_length), real(kPositive),
           "correlation length L: the correlation of F at two sleepers dx apart is exp(-|dx| / L)"),
       key(rf, "seed", "", numbered_field(&Config::fields, &SupportFieldParams::seed),
           integer<std::int64_t>(0),
           "seed of the field (SplitMix64); same keys and seed, same values bit for bit"),
       key(rf, "start", "m", numbered_field(&Config::fields, &SupportFieldParams::start),
           optional_real(kNonNegative), "x where the field begins; empty: the track's start"),
       key(rf, "end", "m", numbered_field(&Config::fields, &SupportFieldParams::end),
           optional_real(kNonNegative), "x where the field ends (> start); empty: the track's end")});
  return schema;
}

}  // namespace

/// Adding a family: one line here, and its keys in make_schema with section "<family>.N".
const std::vector<Family>& families() {
  static const std::vector<Family> all = {family("irregularity", &Config::irregularities),
                                          family("defect", &Config::defects),
                                          family("wheel_defect", &Config::wheel_defects),
                                          family("zone", &Config::zones), family("field", &Config::fields)};
  return all;
}

const Family* family_named(std::string_view name) {
  for (const auto& f : families()) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

bool section_in_force(const Config& config, const std::string& section) {
  return config.settlement || (section != "settlement" && section.rfind("settlement.", 0) != 0);
}

/// The order of the sections in printed output.
std::vector<std::string> section_order(const std::vector<KeySpec>& schema) {
  std::vector<std::string> order;
  for (const auto& spec : schema) {
    if (std::find(order.begin(), order.end(), spec.section) == order.end()) order.push_back(spec.section);
  }
  return order;
}

/// The family a section name looks like it belongs to ("defect", "defect.x", "defect.1"), or null.
const Family* family_like(std::string_view section) {
  return family_named(section.substr(0, section.find('.')));
}

}  // namespace dati::io::config_detail

namespace dati::io {

using namespace config_detail;

const std::vector<KeySpec>& config_schema() {
  static const std::vector<KeySpec> schema = make_schema();
  return schema;
}

}  // namespace dati::io
