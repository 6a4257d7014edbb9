#pragma once
// Rail surface irregularities: r(x) in metres, r > 0 LOWERS the rail surface (a dip; the contact
// compression is delta = z_wheel - z_rail - r, model/conventions.hpp). Each [irregularity.N] section
// is one Irregularity; a run's profile is the sum of its sections.
//
// Adding a type means one class deriving from Irregularity, one row in the factory table of
// irregularity.cpp and its keys in io/config/schema.cpp; the solver only sees IrregularityProfile and never
// changes. The shapes beyond v-shape and cosine-dip live in model/rail_irregularities.hpp and
// model/random_profile.hpp.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "model/parameters.hpp"

namespace dati::model {

class Irregularity {
 public:
  virtual ~Irregularity() = default;
  /// r(x), m. Defined for every x (zero outside the section's support).
  virtual double elevation(double x) const = 0;
  /// dr/dx (dimensionless) where the type can give it analytically; empty otherwise.
  virtual std::optional<double> slope(double /*x*/) const { return std::nullopt; }
  /// The x interval (m) outside which r = 0; [-inf, +inf] for profiles without compact support.
  virtual double support_begin() const = 0;
  virtual double support_end() const = 0;
};

/// v-shape (paper Fig. 8): r rises linearly from 0 at start to depth at start + length/2 and falls
/// back to 0 at start + length.
class VShapeIrregularity final : public Irregularity {
 public:
  VShapeIrregularity(double start, double length, double depth);
  double elevation(double x) const override;
  std::optional<double> slope(double x) const override;
  double support_begin() const override { return start_; }
  double support_end() const override { return start_ + length_; }

 private:
  double start_, length_, depth_;
};

/// cosine-dip: r = depth/2 (1 - cos(2 pi (x - start) / length)) over [start, start + length].
class CosineDipIrregularity final : public Irregularity {
 public:
  CosineDipIrregularity(double start, double length, double depth);
  double elevation(double x) const override;
  std::optional<double> slope(double x) const override;
  double support_begin() const override { return start_; }
  double support_end() const override { return start_ + length_; }

 private:
  double start_, length_, depth_;
};

/// The sum of a run's sections (empty = smooth rail, r = 0). Owns its sections; movable, not copyable.
class IrregularityProfile {
 public:
  IrregularityProfile() = default;
  void add(std::unique_ptr<Irregularity> section);
  bool empty() const { return sections_.empty(); }
  std::size_t size() const { return sections_.size(); }
  const Irregularity& section(std::size_t i) const { return *sections_[i]; }

  /// Sum of the sections' r(x), m.
  double elevation(double x) const;
  /// Sum of the slopes; empty when any section contributing at x has no analytic slope.
  std::optional<double> slope(double x) const;

 private:
  std::vector<std::unique_ptr<Irregularity>> sections_;
};

/// The type words the factory knows, in the order docs/irregularities.md lists them: "v-shape",
/// "cosine-dip", "dipped-joint", "bad-weld", "rail-joint-step", "corrugation", "random", "measured".
std::vector<std::string> irregularity_types();

/// One section from its parameters; each type reads its own fields (parameters.hpp, docs/irregularities.md)
/// and ignores the others. Throws std::invalid_argument "<section>.<key> = <value>: <what is allowed>"
/// for an unknown type (the allowed words listed) and for every value out of range (the type's
/// constructor checks them: model/rail_irregularities.hpp, model/random_profile.hpp). The factory
/// resolves no defaults that need the track or a file: `end` of corrugation and random must be set
/// (io/ puts the track's end there), and `measured` takes its points from profile_x / profile_r (io/
/// reads `file` into them); both missing are errors naming the key.
std::unique_ptr<Irregularity> make_irregularity(const IrregularityParams& params);

/// The run's profile from Config::irregularities.
IrregularityProfile make_irregularity_profile(const std::vector<IrregularityParams>& sections);

}  // namespace dati::model
