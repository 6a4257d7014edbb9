#include "model/support_profile.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "model/input_error.hpp"
#include "model/random_profile.hpp"

namespace dati::model {
namespace {

struct KeyInfo {
  const char* name;
  const char* unit;
};
constexpr std::array<KeyInfo, kSupportKeyCount> kKeys{{
    {"pad.stiffness", "N/m"},
    {"pad.damping", "N s/m"},
    {"sleeper.mass", "kg"},
    {"ballast.mass", "kg"},
    {"ballast.stiffness", "N/m"},
    {"ballast.damping", "N s/m"},
    {"ballast.shear_stiffness", "N/m"},
    {"ballast.shear_damping", "N s/m"},
    {"formation.stiffness", "N/m"},
    {"formation.damping", "N s/m"},
    {"sleeper_spacing", "m"},
}};

/// A sleeper position within 1e-9 m of a bound counts as on it (positions are sums of spacings).
constexpr double kSlack = 1e-9;

std::string section_name(const std::string& name, const char* family, std::size_t index) {
  return name.empty() ? std::string(family) + "." + std::to_string(index + 1) : name;
}

/// The zone's weight at x: 1 inside, ramping to 0 at its ends; < 0 outside (not in the zone).
double zone_weight(const ZoneParams& zone, double x) {
  if (x < zone.start - kSlack || x > zone.end + kSlack) return -1.0;
  double weight = 1.0;
  if (zone.ramp_in > 0.0 && x < zone.start + zone.ramp_in)
    weight = std::min(weight, std::max(0.0, x - zone.start) / zone.ramp_in);
  if (zone.ramp_out > 0.0 && x > zone.end - zone.ramp_out)
    weight = std::min(weight, std::max(0.0, zone.end - x) / zone.ramp_out);
  return weight;
}

/// Zones setting the same key must not overlap (touching is allowed: the later start wins there).
void check_zones(const std::vector<ZoneParams>& zones) {
  for (std::size_t a = 0; a < zones.size(); ++a) {
    const ZoneParams& z = zones[a];
    const std::string name = section_name(z.name, "zone", a);
    if (!(z.end > z.start)) {
      throw InputError(name + ".start", shown_real(z.start),
                       "a zone needs start < end (end = " + shown_real(z.end) + ")");
    }
    if (!(z.ramp_in >= 0.0) || !(z.ramp_out >= 0.0) ||
        !(z.ramp_in + z.ramp_out <= z.end - z.start + kSlack)) {
      throw InputError(name + ".ramp", shown_real(z.ramp_in) + " + " + shown_real(z.ramp_out),
                       "the ramps in and out must be >= 0 and together no longer than the zone (" +
                           shown_real(z.end - z.start) + " m from start " + shown_real(z.start) + " to end " +
                           shown_real(z.end) + ")");
    }
    for (std::size_t b = 0; b < a; ++b) {
      const ZoneParams& o = zones[b];
      if (!(z.start < o.end && o.start < z.end)) continue;
      for (const auto& [key, value] : z.values) {
        for (const auto& [other_key, other_value] : o.values) {
          if (key != other_key) continue;
          const std::string other = section_name(o.name, "zone", b);
          throw InputError(name + "." + support_key_name(key), shown_real(value),
                           "zones " + other + " (" + shown_real(o.start) + " to " + shown_real(o.end) +
                               " m) and " + name + " (" + shown_real(z.start) + " to " + shown_real(z.end) +
                               " m) overlap and both set " + support_key_name(key) +
                               "; make them adjacent or set the key in one of them");
        }
      }
    }
  }
}

/// The zones in order of start (stable): a later start wins at a shared bound.
std::vector<const ZoneParams*> zones_by_start(const std::vector<ZoneParams>& zones) {
  std::vector<const ZoneParams*> order;
  for (const ZoneParams& z : zones) order.push_back(&z);
  std::stable_sort(order.begin(), order.end(),
                   [](const ZoneParams* a, const ZoneParams* b) { return a->start < b->start; });
  return order;
}

double zone_value(const std::vector<const ZoneParams*>& zones, SupportKey key, double x, double outside) {
  // (`outside`: the value before any zone.)
  double value = outside;
  for (const ZoneParams* zone : zones) {
    for (const auto& [zone_key, zone_value] : zone->values) {
      if (zone_key != key) continue;
      const double weight = zone_weight(*zone, x);
      if (weight < 0.0) continue;
      // A ramp starts from the value so far: the uniform or table value, or at a bound shared with
      // the zone before, that zone's.
      value = weight == 1.0 ? zone_value : value + (zone_value - value) * weight;
    }
  }
  return value;
}

bool zones_set(const std::vector<ZoneParams>& zones, SupportKey key) {
  return std::any_of(zones.begin(), zones.end(), [&](const ZoneParams& z) {
    return std::any_of(z.values.begin(), z.values.end(),
                       [&](const auto& entry) { return entry.first == key; });
  });
}

/// The measured table's value of `column` at sleeper i (x its position), or `outside` where the
/// table does not cover it.
double table_value(const SupportTableParams& table, const std::vector<double>& column, std::int64_t i,
                   double x, double outside) {
  const std::vector<double>& at = table.position;
  if (at.empty()) return outside;
  if (table.by_sleeper) {
    const auto it = std::lower_bound(at.begin(), at.end(), static_cast<double>(i));
    if (it == at.end() || *it != static_cast<double>(i)) return outside;
    return column[static_cast<std::size_t>(it - at.begin())];
  }
  if (x < at.front() - kSlack || x > at.back() + kSlack) return outside;
  if (at.size() == 1) return column.front();
  const auto upper = std::upper_bound(at.begin(), at.end(), x);
  std::size_t k = upper == at.begin() ? 0 : static_cast<std::size_t>(upper - at.begin()) - 1;
  k = std::min(k, at.size() - 2);
  const double t = std::clamp((x - at[k]) / (at[k + 1] - at[k]), 0.0, 1.0);
  return column[k] + (column[k + 1] - column[k]) * t;
}

/// Every sleeper's x: x_0 = 0, x_{i+1} = x_i + s(x_i) (the SupportProfile's rule), or i * spacing
/// when no zone sets sleeper_spacing, into `out` (if not null, resized); returns the last x. count:
/// the first `count` sleepers only (-1: all). bays (if not null): the spacing s that placed each
/// next sleeper, exactly (the last entry: the spacing). zones: sorted by start (zones_by_start).
double positions_of(const Config& config, const std::vector<const ZoneParams*>& zones,
                    std::vector<double>* out, std::int64_t count = -1, std::vector<double>* bays = nullptr) {
  const auto n =
      static_cast<std::size_t>(std::max<std::int64_t>(count < 0 ? config.track.sleepers : count, 0));
  if (out != nullptr) out->assign(n, 0.0);
  if (bays != nullptr) bays->assign(n, config.track.sleeper_spacing);
  const double spacing = config.track.sleeper_spacing;
  const bool spaced = zones_set(config.zones, SupportKey::SleeperSpacing);
  double x = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!spaced) {
      x = static_cast<double>(i) * spacing;
    } else if (i > 0) {
      const double s = zone_value(zones, SupportKey::SleeperSpacing, x, spacing);
      if (!(s > 0.0 && std::isfinite(s))) {
        throw InputError(
            "sleeper_spacing", shown_real(s),
            "the spacing after sleeper " + std::to_string(i - 1) + " must be finite and > 0 (m)");
      }
      x += s;
      if (bays != nullptr) (*bays)[i - 1] = s;
      if (!std::isfinite(x)) {
        throw InputError(
            "sleeper_spacing", shown_real(s),
            "puts sleeper " + std::to_string(i) + " beyond any finite x; expected a spacing of metres");
      }
    }
    if (out != nullptr) (*out)[i] = x;
  }
  return x;
}

}  // namespace

const char* support_key_name(SupportKey key) {
  return kKeys[static_cast<std::size_t>(key)].name;
}
const char* support_key_unit(SupportKey key) {
  return kKeys[static_cast<std::size_t>(key)].unit;
}

bool support_key_from_name(const std::string& name, SupportKey& key) {
  for (int k = 0; k < kSupportKeyCount; ++k) {
    if (name == kKeys[static_cast<std::size_t>(k)].name) {
      key = static_cast<SupportKey>(k);
      return true;
    }
  }
  if (name == "track.sleeper_spacing") {
    key = SupportKey::SleeperSpacing;
    return true;
  }
  return false;
}

double uniform_support_value(const Config& config, SupportKey key) {
  switch (key) {
    case SupportKey::PadStiffness:
      return config.pad.stiffness;
    case SupportKey::PadDamping:
      return config.pad.damping;
    case SupportKey::SleeperMass:
      return config.sleeper.mass;
    case SupportKey::BallastMass:
      return config.ballast.mass;
    case SupportKey::BallastStiffness:
      return config.ballast.stiffness;
    case SupportKey::BallastDamping:
      return config.ballast.damping;
    case SupportKey::BallastShearStiffness:
      return config.ballast.shear_stiffness;
    case SupportKey::BallastShearDamping:
      return config.ballast.shear_damping;
    case SupportKey::FormationStiffness:
      return config.formation.stiffness;
    case SupportKey::FormationDamping:
      return config.formation.damping;
    case SupportKey::SleeperSpacing:
      return config.track.sleeper_spacing;
  }
  return 0.0;
}

std::vector<double> standard_gaussian_field(std::span<const double> x, double correlation_length,
                                            std::uint64_t seed) {
  std::vector<double> g(x.size());
  SplitMix64 random(seed);
  // Box-Muller: two uniforms give two independent standard normals; 1 - u in (0, 1] keeps log finite.
  double spare = 0.0;
  bool have_spare = false;
  const auto normal = [&]() {
    if (have_spare) {
      have_spare = false;
      return spare;
    }
    const double radius = std::sqrt(-2.0 * std::log(1.0 - random.next_unit()));
    const SinCos angle = portable_sincos(2.0 * 3.14159265358979323846 * random.next_unit());
    spare = radius * angle.sin;
    have_spare = true;
    return radius * angle.cos;
  };
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (i == 0) {
      g[i] = normal();
      continue;
    }
    const double r = std::exp(-(x[i] - x[i - 1]) / correlation_length);
    g[i] = r * g[i - 1] + std::sqrt(std::max(0.0, 1.0 - r * r)) * normal();
  }
  return g;
}

SupportProfile::SupportProfile(const Config& config) {
  for (int k = 0; k < kSupportKeyCount; ++k)
    uniform_[static_cast<std::size_t>(k)] = uniform_support_value(config, static_cast<SupportKey>(k));
  const std::int64_t sleepers = config.track.sleepers;
  const auto n = static_cast<std::size_t>(std::max<std::int64_t>(sleepers, 0));
  check_zones(config.zones);
  const std::vector<const ZoneParams*> zones = zones_by_start(config.zones);

  // Positions first: every other key is sampled at its sleeper's x.
  const bool spaced = zones_set(config.zones, SupportKey::SleeperSpacing);
  std::vector<double> x, bays;
  positions_of(config, zones, &x, -1, &bays);
  const double length = n > 0 ? x.back() : 0.0;
  for (std::size_t a = 0; a < config.zones.size(); ++a) {
    const ZoneParams& z = config.zones[a];
    if (z.start > length + kSlack || !(z.end > z.start)) {
      throw InputError(section_name(z.name, "zone", a) + ".start", shown_real(z.start),
                       "a zone needs start < end (end = " + shown_real(z.end) +
                           ") and start within the track (0 to " + shown_real(length) + " m)");
    }
  }

  for (int k = 0; k < kSupportKeyCount; ++k) {
    const auto key = static_cast<SupportKey>(k);
    if (key == SupportKey::SleeperSpacing) continue;
    const std::vector<double>* table_column = nullptr;
    if (config.support_table) {
      for (const auto& [column_key, column] : config.support_table->columns)
        if (column_key == key) table_column = &column;
    }
    std::vector<const SupportFieldParams*> fields;
    for (const SupportFieldParams& f : config.fields)
      if (f.key == key) fields.push_back(&f);
    if (table_column == nullptr && fields.empty() && !zones_set(config.zones, key)) continue;

    const double uniform = uniform_[static_cast<std::size_t>(k)];
    std::vector<double> values(n);
    for (std::size_t i = 0; i < n; ++i) {
      double v = uniform;
      if (table_column != nullptr)
        v = table_value(*config.support_table, *table_column, static_cast<std::int64_t>(i), x[i], v);
      values[i] = zone_value(zones, key, x[i], v);
    }
    for (std::size_t f = 0; f < config.fields.size(); ++f) {
      const SupportFieldParams& field = config.fields[f];
      if (field.key != key) continue;
      const std::string name = section_name(field.name, "field", f);
      const double mean = field.mean.value_or(uniform);
      if (!(uniform > 0.0)) {
        throw InputError(name + ".key", support_key_name(key),
                         std::string("the field multiplies the key's value by F / mean, and ") +
                             support_key_name(key) + " = " + shown_real(uniform) + "; set " +
                             support_key_name(key) + " > 0");
      }
      if (!(mean > 0.0)) {
        throw InputError(name + ".mean", shown_real(mean), "expected > 0");
      }
      const double lo = field.start.value_or(0.0), hi = field.end.value_or(length);
      // The field's sleepers: those within [lo, hi]; the process runs over them only.
      std::size_t first = 0, last = n;
      while (first < n && x[first] < lo - kSlack) ++first;
      while (last > first && x[last - 1] > hi + kSlack) --last;
      if (first >= last) {
        throw InputError(name + ".start", shown_real(lo),
                         "the field covers no sleeper (start " + shown_real(lo) + ", end " + shown_real(hi) +
                             " m; the track runs from 0 to " + shown_real(length) + " m)");
      }
      const std::span<const double> at(x.data() + first, last - first);
      const std::vector<double> g =
          standard_gaussian_field(at, field.correlation_length, static_cast<std::uint64_t>(field.seed));
      const double sigma = std::sqrt(std::log1p(field.cov * field.cov));
      const double mu = std::log(mean) - 0.5 * sigma * sigma;
      for (std::size_t j = 0; j < g.size(); ++j) {
        const double draw = field.distribution == FieldDistribution::Lognormal
                                ? std::exp(mu + sigma * g[j])
                                : mean * (1.0 + field.cov * g[j]);
        const std::size_t i = first + j;
        values[i] *= draw / uniform;
        if (!(values[i] >= 0.0)) {
          std::ostringstream allowed;
          allowed << "the normal field gives " << support_key_name(key) << " = " << values[i]
                  << " at sleeper " << i << " (x = " << x[i]
                  << " m); use distribution = lognormal (positive always) or a smaller cov";
          throw InputError(name + ".distribution", "normal", allowed.str());
        }
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!(values[i] >= 0.0 && std::isfinite(values[i]))) {
        std::ostringstream allowed;
        allowed << "comes out as " << values[i] << " at sleeper " << i << " (x = " << x[i]
                << " m); the value must be finite and >= 0";
        throw InputError(support_key_name(key), shown_real(uniform), allowed.str());
      }
    }
    slot_[static_cast<std::size_t>(k)] = static_cast<int>(columns_.size());
    columns_.push_back(std::move(values));
    varied_.push_back(key);
  }
  if (spaced) {
    // The spacing as a column too (the results' /track/sleeper_spacing): the bay after each sleeper,
    // the last sleeper the bay before it; each the spacing s that placed the next sleeper, exactly.
    if (n >= 2) bays[n - 1] = bays[n - 2];
    slot_[index(SupportKey::SleeperSpacing)] = static_cast<int>(columns_.size());
    columns_.push_back(std::move(bays));
    varied_.push_back(SupportKey::SleeperSpacing);
    for (std::size_t i = 0; i < n; i += kCheckpointInterval) checkpoints_.push_back(x[i]);
  }
}

std::span<const double> SupportProfile::values(SupportKey key) const {
  const int slot = slot_[index(key)];
  if (slot < 0) return {};
  return columns_[static_cast<std::size_t>(slot)];
}

std::vector<double> SupportProfile::positions() const {
  std::vector<double> x;
  if (!spaced()) return x;
  const std::span<const double> s = values(SupportKey::SleeperSpacing);
  x.resize(s.size());
  for (std::size_t i = 1; i < x.size(); ++i) x[i] = x[i - 1] + s[i - 1];
  return x;
}

std::int64_t SupportProfile::bay_holding(double x) const {
  const std::span<const double> s = values(SupportKey::SleeperSpacing);
  const auto n = static_cast<std::int64_t>(s.size());
  const auto above = std::upper_bound(checkpoints_.begin(), checkpoints_.end(), x);
  const std::size_t k =
      above == checkpoints_.begin() ? 0 : static_cast<std::size_t>(above - checkpoints_.begin()) - 1;
  auto i = static_cast<std::int64_t>(k * kCheckpointInterval);
  double at = checkpoints_[k];
  while (i + 2 < n && at + s[static_cast<std::size_t>(i)] <= x) {
    at += s[static_cast<std::size_t>(i)];
    ++i;
  }
  return std::clamp<std::int64_t>(i, 0, std::max<std::int64_t>(n - 2, 0));
}

std::size_t SupportProfile::bytes() const {
  std::size_t total = checkpoints_.size() * sizeof(double);
  for (const auto& column : columns_) total += column.size() * sizeof(double);
  return total;
}

std::vector<double> sleeper_positions(const Config& config) {
  check_zones(config.zones);
  std::vector<double> x;
  positions_of(config, zones_by_start(config.zones), &x);
  return x;
}

double track_length(const Config& config) {
  if (config.track.sleepers < 1) return 0.0;
  if (!zones_set(config.zones, SupportKey::SleeperSpacing))
    return static_cast<double>(config.track.sleepers - 1) * config.track.sleeper_spacing;
  check_zones(config.zones);
  return positions_of(config, zones_by_start(config.zones), nullptr);
}

double sleeper_position(const Config& config, std::int64_t i) {
  if (!zones_set(config.zones, SupportKey::SleeperSpacing))
    return static_cast<double>(i) * config.track.sleeper_spacing;
  check_zones(config.zones);
  return positions_of(config, zones_by_start(config.zones), nullptr,
                      std::clamp<std::int64_t>(i + 1, 1, config.track.sleepers));
}

std::int64_t sleepers_to_reach(const Config& config, double x) {
  const double spacing = config.track.sleeper_spacing;
  if (!zones_set(config.zones, SupportKey::SleeperSpacing))
    return static_cast<std::int64_t>(std::ceil(x / spacing - 1e-9)) + 1;
  check_zones(config.zones);
  const std::vector<const ZoneParams*> zones = zones_by_start(config.zones);
  double at = 0.0;
  std::int64_t count = 1;
  while (at < x - 1e-9 * spacing) {
    at += zone_value(zones, SupportKey::SleeperSpacing, at, spacing);
    ++count;
  }
  return count;
}

}  // namespace dati::model
