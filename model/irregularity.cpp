#include "model/irregularity.hpp"

#include <cmath>
#include <cstdint>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "model/rail_irregularities.hpp"
#include "model/random_profile.hpp"

namespace dati::model {

VShapeIrregularity::VShapeIrregularity(double start, double length, double depth)
    : start_(start), length_(length), depth_(depth) {}

double VShapeIrregularity::elevation(double x) const {
  const double s = (x - start_) / length_;  // 0 .. 1 over the section
  if (!(s > 0.0 && s < 1.0)) return 0.0;
  return depth_ * (s <= 0.5 ? 2.0 * s : 2.0 * (1.0 - s));
}

std::optional<double> VShapeIrregularity::slope(double x) const {
  const double s = (x - start_) / length_;
  if (!(s > 0.0 && s < 1.0)) return 0.0;
  return (s <= 0.5 ? 2.0 : -2.0) * depth_ / length_;
}

CosineDipIrregularity::CosineDipIrregularity(double start, double length, double depth)
    : start_(start), length_(length), depth_(depth) {}

double CosineDipIrregularity::elevation(double x) const {
  const double s = (x - start_) / length_;
  if (!(s > 0.0 && s < 1.0)) return 0.0;
  return 0.5 * depth_ * (1.0 - std::cos(2.0 * std::numbers::pi * s));
}

std::optional<double> CosineDipIrregularity::slope(double x) const {
  const double s = (x - start_) / length_;
  if (!(s > 0.0 && s < 1.0)) return 0.0;
  return depth_ * std::numbers::pi / length_ * std::sin(2.0 * std::numbers::pi * s);
}

void IrregularityProfile::add(std::unique_ptr<Irregularity> section) {
  if (!section) throw std::invalid_argument("IrregularityProfile::add: null section");
  sections_.push_back(std::move(section));
}

double IrregularityProfile::elevation(double x) const {
  double r = 0.0;
  for (const auto& section : sections_) {
    if (x >= section->support_begin() && x <= section->support_end()) r += section->elevation(x);
  }
  return r;
}

std::optional<double> IrregularityProfile::slope(double x) const {
  double slope = 0.0;
  for (const auto& section : sections_) {
    if (!(x >= section->support_begin() && x <= section->support_end())) continue;
    const std::optional<double> s = section->slope(x);
    if (!s) return std::nullopt;
    slope += *s;
  }
  return slope;
}

namespace {

/// Checks shared by the compact shapes: finite start and depth, positive finite length.
void check_compact_shape(const IrregularityParams& params) {
  const auto fail = [&](const char* key, double value, const char* allowed) {
    throw InputError(params.name + "." + key, shown_default(value), allowed);
  };
  if (!std::isfinite(params.start)) fail("start", params.start, "must be finite (m)");
  if (!(params.length > 0.0) || !std::isfinite(params.length))
    fail("length", params.length, "must be > 0 (m)");
  if (!std::isfinite(params.depth)) fail("depth", params.depth, "must be finite (m; > 0 is a dip)");
}

using Factory = std::unique_ptr<Irregularity> (*)(const IrregularityParams&);
struct FactoryEntry {
  const char* type;
  Factory make;
};

// One row per type, in the order the docs list them (docs/irregularities.md). Each constructor checks
// its own values and names "<section>.<key> = <value>" in its message.
constexpr FactoryEntry kFactories[] = {
    {"v-shape",
     [](const IrregularityParams& p) -> std::unique_ptr<Irregularity> {
       check_compact_shape(p);
       return std::make_unique<VShapeIrregularity>(p.start, p.length, p.depth);
     }},
    {"cosine-dip",
     [](const IrregularityParams& p) -> std::unique_ptr<Irregularity> {
       check_compact_shape(p);
       return std::make_unique<CosineDipIrregularity>(p.start, p.length, p.depth);
     }},
    {"dipped-joint",
     [](const IrregularityParams& p) -> std::unique_ptr<Irregularity> {
       return std::make_unique<DippedJointIrregularity>(p.start, p.length, p.angle,
                                                        parse_ramp_shape(p.shape, p.name), p.name);
     }},
    {"bad-weld",
     [](const IrregularityParams& p) -> std::unique_ptr<Irregularity> {
       return std::make_unique<BadWeldIrregularity>(p.start, p.length, p.depth, p.name);
     }},
    {"rail-joint-step",
     [](const IrregularityParams& p) -> std::unique_ptr<Irregularity> {
       return std::make_unique<RailJointStepIrregularity>(p.start, p.length, p.depth,
                                                          parse_ramp_shape(p.shape, p.name), p.name);
     }},
    {"corrugation",
     [](const IrregularityParams& p) -> std::unique_ptr<Irregularity> {
       return std::make_unique<CorrugationIrregularity>(p.start, p.end, p.wavelength, p.amplitude, p.taper,
                                                        p.name);
     }},
    {"random",
     [](const IrregularityParams& p) -> std::unique_ptr<Irregularity> {
       if (p.seed < 0) {
         throw InputError(p.name + ".seed", std::to_string(p.seed),
                          "must be an integer >= 0 (the SplitMix64 seed)");
       }
       return make_random_profile(p.name, p.spectrum, p.start, p.end, p.wavelength_min, p.wavelength_max,
                                  p.harmonics, static_cast<std::uint64_t>(p.seed), p.taper);
     }},
    {"measured",
     [](const IrregularityParams& p) -> std::unique_ptr<Irregularity> {
       if (p.profile_x.empty() && p.profile_r.empty()) {
         throw InputError(p.name + ".file", p.file.empty() ? std::string("\"\"") : p.file,
                          "no points read; type measured needs a CSV file of x,r rows (m), read by io/ into "
                          "profile_x, profile_r");
       }
       return std::make_unique<TabulatedIrregularity>(p.profile_x, p.profile_r, p.name + ".file", p.file);
     }},
};

}  // namespace

std::vector<std::string> irregularity_types() {
  std::vector<std::string> types;
  for (const FactoryEntry& entry : kFactories) types.emplace_back(entry.type);
  return types;
}

std::unique_ptr<Irregularity> make_irregularity(const IrregularityParams& params) {
  for (const FactoryEntry& entry : kFactories) {
    if (params.type == entry.type) return entry.make(params);
  }
  std::string allowed = "unknown irregularity type; allowed: ";
  bool first = true;
  for (const FactoryEntry& entry : kFactories) {
    allowed += (first ? "" : ", ") + std::string(entry.type);
    first = false;
  }
  throw InputError(params.name + ".type", params.type, allowed);
}

IrregularityProfile make_irregularity_profile(const std::vector<IrregularityParams>& sections) {
  IrregularityProfile profile;
  for (const IrregularityParams& params : sections) profile.add(make_irregularity(params));
  return profile;
}

}  // namespace dati::model
