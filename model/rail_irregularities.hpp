#pragma once
// Rail-surface irregularities beyond the v-shape and cosine dip of model/irregularity.hpp:
// the dipped joint given by its angle, the bad weld, the rail-joint step, corrugation and the
// tabulated (measured) profile. The random profile from a spectrum is in model/random_profile.hpp.
//
// Sign: r(x) > 0 LOWERS the rail surface (a dip), as everywhere in dati (model/conventions.hpp); the
// contact compression is delta = z_wheel - z_rail(x) - r(x). x and r in m, slopes dr/dx dimensionless.
//
// Errors: every constructor checks its values and throws std::invalid_argument with the message
//   <name>.<key> = <value>: <what is allowed>
// where <name> is the section the values came from ("irregularity.3"); the default name is the type
// word, so a class used directly still names its key ("corrugation.wavelength = -0.05: ...").
//
// Docs: docs/irregularities.md (formulas, INI keys, defaults).

#include <optional>
#include <string>
#include <vector>

#include "model/input_error.hpp"
#include "model/irregularity.hpp"

namespace dati::model {

/// Shape of a ramp or of the two arms of a dip: straight lines (a V) or a cosine (slope continuous).
enum class RampShape { Linear, Cosine };

/// The words of RampShape for the INI key `shape`: "linear", "cosine".
std::vector<std::string> ramp_shape_names();
/// "linear" -> Linear, "cosine" -> Cosine; anything else throws naming `<name>.shape`, the value and
/// the allowed words.
RampShape parse_ramp_shape(const std::string& word, const std::string& name);

/// dipped-joint: a dip over [start, start + length] whose depth follows from the TOTAL angle 2 alpha
/// (rad) between the two rail ends at the joint (Jenkins et al. 1974; docs/validation.md). Each
/// arm has the maximum slope tan(alpha):
///   Linear (a V with its bottom at the joint, start + length/2):  depth = (length / 2) tan(alpha)
///   Cosine (r = depth/2 (1 - cos 2 pi s), s = (x - start)/length; max slope pi depth / length at the
///           quarter points):                                       depth = (length / pi) tan(alpha)
/// Requires finite start, length > 0, 0 < total_angle < pi (a dip: r >= 0 everywhere).
class DippedJointIrregularity final : public Irregularity {
 public:
  DippedJointIrregularity(double start, double length, double total_angle,
                          RampShape shape = RampShape::Linear, const std::string& name = "dipped-joint");
  double elevation(double x) const override;
  std::optional<double> slope(double x) const override;
  double support_begin() const override { return start_; }
  double support_end() const override { return start_ + length_; }

  double depth() const { return depth_; }  ///< m, at the joint (start + length / 2)
  RampShape shape() const { return shape_; }

 private:
  double start_, length_, depth_;
  RampShape shape_;
};

/// bad-weld: a short cosine bump or dip centred on the weld at start + length/2,
///   r = depth/2 (1 - cos(2 pi (x - start) / length)) over [start, start + length], 0 outside;
/// depth > 0 is a dip, depth < 0 a bump (a proud weld). Requires finite start and depth, length > 0.
class BadWeldIrregularity final : public Irregularity {
 public:
  BadWeldIrregularity(double start, double length, double depth, const std::string& name = "bad-weld");
  double elevation(double x) const override;
  std::optional<double> slope(double x) const override;
  double support_begin() const override { return start_; }
  double support_end() const override { return start_ + length_; }

 private:
  double start_, length_, depth_;
};

/// rail-joint-step: a step of height h (m) reached over a ramp [start, start + length],
///   r = 0 before start, r = h ramp(s) on the ramp (s = (x - start)/length), r = h after it,
///   ramp(s) = s (Linear) or (1 - cos(pi s))/2 (Cosine: slope continuous at both ends).
/// h > 0: the rail surface steps DOWN (the wheel runs off a higher rail end); h < 0 steps up (the wheel
/// runs into a raised rail end). Support [start, +inf). Requires finite start and height, and
/// length > 0 (a vertical step, length 0, would make the contact slope infinite).
class RailJointStepIrregularity final : public Irregularity {
 public:
  RailJointStepIrregularity(double start, double length, double height, RampShape shape = RampShape::Linear,
                            const std::string& name = "rail-joint-step");
  double elevation(double x) const override;
  std::optional<double> slope(double x) const override;
  double support_begin() const override { return start_; }
  double support_end() const override;  // +infinity

 private:
  double start_, length_, height_;
  RampShape shape_;
};

/// corrugation: r = w(x) amplitude sin(2 pi (x - start) / wavelength) on [start, end], 0 outside,
/// with the cosine taper w = (1 - cos(pi d / taper))/2 over the distance d < taper from either end
/// (w = 1 in between), so that r and dr/dx are continuous everywhere (both vanish at start and end).
/// Requires finite start, end > start, wavelength > 0, amplitude finite (m; its sign sets the phase),
/// 0 < taper <= (end - start)/2. `taper` empty = one wavelength, or (end - start)/2 if shorter.
/// `end` empty is an error naming <name>.end (the caller decides its default, e.g. the track's end).
class CorrugationIrregularity final : public Irregularity {
 public:
  CorrugationIrregularity(double start, std::optional<double> end, double wavelength, double amplitude,
                          std::optional<double> taper = std::nullopt,
                          const std::string& name = "corrugation");
  double elevation(double x) const override;
  std::optional<double> slope(double x) const override;
  double support_begin() const override { return start_; }
  double support_end() const override { return end_; }

  double taper() const { return taper_; }  ///< m, as used

 private:
  double start_, end_, wavelength_, amplitude_, taper_;
};

/// measured: a tabulated profile r(x) at points x[0] < x[1] < ... (m), linearly interpolated between
/// them; r = 0 OUTSIDE [x.front(), x.back()] (a profile whose end values are not 0 therefore steps
/// there: measured profiles should start and end at 0, or be tapered by the user). The slope is that
/// of the interpolant: the segment's slope (the right-hand segment's at a point), 0 outside.
/// Evaluation is a binary search, O(log n).
/// Errors (std::invalid_argument naming <name>, the point index counted from 0 and the values): fewer
/// than 2 points, x and r of different sizes, a non-finite x or r, x not strictly increasing
/// (unsorted or duplicate). Reading the points from a CSV file is io/'s job (io/profile_csv.hpp).
class TabulatedIrregularity final : public Irregularity {
 public:
  TabulatedIrregularity(std::vector<double> x, std::vector<double> r, const std::string& key = "",
                        const std::string& value = "");
  double elevation(double x) const override;
  std::optional<double> slope(double x) const override;
  double support_begin() const override { return x_.front(); }
  double support_end() const override { return x_.back(); }

  std::size_t size() const { return x_.size(); }

 private:
  /// Index i of the segment [x_i, x_i+1] that holds x (x inside the support).
  std::size_t segment(double x) const;
  std::vector<double> x_, r_;
};

namespace detail {
/// Shared by the irregularity and wheel-defect constructors: throws std::invalid_argument
/// "<name>.<key> = <value>: <allowed>" with the value in shortest round-trip form.
[[noreturn]] void throw_bad_value(const std::string& name, const char* key, double value,
                                  const std::string& allowed);
[[noreturn]] void throw_bad_word(const std::string& name, const char* key, const std::string& value,
                                 const std::vector<std::string>& allowed);
/// The value as the shortest text that reads back to the same double ("0.6", "1e-05", "inf").
std::string format_double(double value);
}  // namespace detail

}  // namespace dati::model
