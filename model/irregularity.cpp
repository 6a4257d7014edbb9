#include "model/irregularity.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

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
    std::ostringstream message;
    message << params.name << "." << key << " = " << value << ": " << allowed;
    throw std::invalid_argument(message.str());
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

// One row per type. Issue 5 adds its types here.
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
  std::ostringstream message;
  message << params.name << ".type = " << params.type << ": unknown irregularity type; allowed: ";
  bool first = true;
  for (const FactoryEntry& entry : kFactories) {
    message << (first ? "" : ", ") << entry.type;
    first = false;
  }
  throw std::invalid_argument(message.str());
}

IrregularityProfile make_irregularity_profile(const std::vector<IrregularityParams>& sections) {
  IrregularityProfile profile;
  for (const IrregularityParams& params : sections) profile.add(make_irregularity(params));
  return profile;
}

}  // namespace dati::model
