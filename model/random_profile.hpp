#pragma once
// Random rail-surface profiles from a track irregularity spectrum (docs/irregularities.md), the
// seeded generator behind them and the portable sine/cosine that makes them reproducible.
//
// Spectra S(Omega), ONE-SIDED in the spatial angular frequency (wavenumber) Omega = 2 pi / lambda,
// rad/m, in SI: m^2 / (rad/m) = m^3/rad, so that the profile's variance is integral S dOmega (m^2).
//   FRA class 1..6 (US Federal Railroad Administration, vertical profile):
//     S(Omega) = 1e-4 * k A_v Omega_c^2 / [Omega^2 (Omega^2 + Omega_c^2)]
//     with A_v in cm^2 rad/m as tabulated (1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339 for classes
//     1..6), k = 0.25, Omega_c = 0.8245 rad/m; the formula with A_v in cm^2 rad/m gives S in
//     cm^2/(rad/m), and 1 cm^2 = 1e-4 m^2 is the factor 1e-4. Default band 1.524-304.8 m (5-1000 ft).
//   German (ERRI B176) low / high interference:
//     S(Omega) = A_v Omega_c^2 / [(Omega^2 + Omega_r^2)(Omega^2 + Omega_c^2)]
//     with A_v = 4.032e-7 (low) / 1.080e-6 (high) m rad, Omega_c = 0.8246, Omega_r = 0.0206 rad/m:
//     already SI. Default band 1-80 m.
//
// Profile (Rice / Shinozuka harmonic superposition) over [start, end]:
//   r(x) = w(x) sum_k a_k cos(Omega_k (x - start) + phi_k),   a_k = sqrt(2 S(Omega_k) dOmega),
//   Omega_k = Omega_lo + (k + 1/2) dOmega, dOmega = (Omega_hi - Omega_lo) / N, k = 0..N-1,
// Omega_lo = 2 pi / longest wavelength, Omega_hi = 2 pi / shortest; w is a cosine taper over `taper`
// metres at both ends (w = 0 with zero slope at start and end, 1 in between); r = 0 outside.
// The untapered variance is sum_k a_k^2 / 2 = sum_k S(Omega_k) dOmega, the midpoint rule for
// integral S dOmega over the band. With uniform frequencies the profile repeats every
// 2 pi / dOmega (1.53 km for FRA with N = 1000): raise N for longer tracks.
//
// Phases phi_k = 2 pi u_k, u_k the k-th output of SplitMix64(seed) mapped to [0, 1) as
// (z >> 11) * 2^-53 (exact). The profile is sampled ONCE at construction on a uniform grid of spacing
// dx <= shortest / samples_per_wavelength (values and exact derivatives), then evaluated by cubic
// Hermite interpolation: elevation and slope cost O(1), slope is continuous.
//
// Reproducibility: the same spec and seed give the same profile BIT FOR BIT on every platform with
// IEEE-754 binary64 arithmetic, whatever the C++ library: the generator is integer arithmetic, and
// the sampling uses only +, -, *, /, sqrt, floor and ceil (correctly rounded or exact by IEEE-754) and
// portable_sincos below, never std::sin/cos/atan (whose last bits differ between libm versions) nor
// std::uniform_real_distribution (whose algorithm is unspecified). The one condition: the compiler
// must not contract a*b+c into fused multiply-adds (the default on x86-64 without -mfma / -march;
// elsewhere compile with -ffp-contract=off).

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "model/irregularity.hpp"

namespace dati::model {

enum class TrackSpectrum { Fra1, Fra2, Fra3, Fra4, Fra5, Fra6, GermanLow, GermanHigh };

/// The words of the INI key `spectrum`, in enum order: "fra-1" ... "fra-6", "german-low", "german-high".
std::vector<std::string> track_spectrum_names();
std::string track_spectrum_name(TrackSpectrum spectrum);
/// The spectrum of a word; anything else throws std::invalid_argument naming `<name>.spectrum`, the
/// value and the allowed words.
TrackSpectrum parse_track_spectrum(const std::string& word, const std::string& name);

/// A wavelength band, m (0 < shortest < longest).
struct WavelengthBand {
  double shortest = 0.0;
  double longest = 0.0;
};
/// FRA: 1.524-304.8 m; German: 1-80 m.
WavelengthBand default_band(TrackSpectrum spectrum);

/// S(Omega), one-sided, m^2/(rad/m), for Omega > 0 in rad/m (formulas above).
double spectral_density(TrackSpectrum spectrum, double wavenumber);
/// integral of S over [wavenumber_lo, wavenumber_hi] (rad/m, 0 < lo <= hi), m^2, in closed form
/// (partial fractions: FRA 1/W^2 - 1/(W^2 + Wc^2); German the difference of two arctangents). Uses
/// std::atan: a reference for checks, not part of the reproducible profile.
double spectral_variance(TrackSpectrum spectrum, double wavenumber_lo, double wavenumber_hi);

/// SplitMix64 (Steele, Lea & Flood 2014; the reference splitmix64.c of Vigna): a 64-bit counter
/// advanced by the golden-ratio increment and hashed. Any seed, 0 included, is good.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform on [0, 1) in steps of 2^-53: the top 53 bits of next() times 2^-53 (exact in binary64).
  double next_unit() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

 private:
  std::uint64_t state_;
};

struct SinCos {
  double sin = 0.0;
  double cos = 1.0;
};
/// sin and cos of `angle` (rad) from +, -, *, floor only: Cody-Waite reduction by pi/2 in three
/// parts, then Taylor polynomials to degree 17/18 on [-pi/4, pi/4] (truncation < 1e-19). Within
/// 2.5e-16 of the exact values (a few ulps of 1) and bitwise the same on every IEEE-754 platform
/// (see above). Valid for |angle| <= kPortableSinCosLimit; beyond, throws std::domain_error.
SinCos portable_sincos(double angle);
inline constexpr double kPortableSinCosLimit = 1.0e6;  ///< rad; k pi/2 stays exact for k < 2^20

/// Everything a random profile needs, resolved (no defaults left open).
struct RandomProfileSpec {
  TrackSpectrum spectrum = TrackSpectrum::Fra4;
  double start = 0.0;               ///< m, x where the profile (and its start taper) begins
  double end = 0.0;                 ///< m, x where it ends (> start)
  WavelengthBand band;              ///< m
  int harmonics = 1000;             ///< N, 1 .. 1e6
  std::uint64_t seed = 1;           ///< SplitMix64 seed of the phases
  double taper = 5.0;               ///< m at each end, 0 < taper <= (end - start)/2
  int samples_per_wavelength = 16;  ///< grid points per shortest wavelength, 8 .. 1024
};

/// random: the profile above. Construction samples it (cost N x grid points, e.g. 1000 x 573 for a
/// 55 m FRA track: 1.6 ms; memory 16 bytes per grid point, 32 during construction). Throws
/// std::invalid_argument naming <name>.<key> and the value for every value out of range (keys start, end,
/// wavelength_min, wavelength_max, harmonics, taper; samples_per_wavelength is not an INI key), and when 2 pi
/// / shortest * (end - start) exceeds kPortableSinCosLimit (a track of ~160 km at 1 m).
class RandomProfileIrregularity final : public Irregularity {
 public:
  explicit RandomProfileIrregularity(const RandomProfileSpec& spec, const std::string& name = "random");

  /// r(x), m: Hermite interpolation of the sampled profile; 0 outside [start, end].
  double elevation(double x) const override;
  /// dr/dx of the interpolant (continuous); 0 outside [start, end].
  std::optional<double> slope(double x) const override;
  double support_begin() const override { return spec_.start; }
  double support_end() const override { return spec_.end; }

  const RandomProfileSpec& spec() const { return spec_; }
  std::size_t harmonic_count() const { return wavenumbers_.size(); }
  double wavenumber(std::size_t k) const { return wavenumbers_[k]; }  ///< Omega_k, rad/m
  double amplitude(std::size_t k) const { return amplitudes_[k]; }    ///< a_k, m
  double phase(std::size_t k) const { return phases_[k]; }            ///< phi_k, rad in [0, 2 pi)
  double wavenumber_step() const { return wavenumber_step_; }         ///< dOmega, rad/m
  /// sum_k a_k^2 / 2 (m^2): the untapered profile's variance.
  double harmonic_variance() const;
  double grid_spacing() const { return dx_; }  ///< m
  std::size_t grid_points() const { return nodes_.size() / 2; }
  /// r at grid point j (m), as sampled (tapered).
  double grid_value(std::size_t j) const { return nodes_[2 * j]; }

 private:
  RandomProfileSpec spec_;
  std::vector<double> wavenumbers_, amplitudes_, phases_;
  double wavenumber_step_ = 0.0;
  double dx_ = 0.0;
  std::vector<double> nodes_;  ///< per grid point j: r_j, (dr/dx)_j, interleaved
};

/// The factory's view: raw INI values with their optional defaults resolved (band: default_band;
/// taper: 5 m, or (end - start)/4 when shorter). `end` empty is an error naming <name>.end.
std::unique_ptr<RandomProfileIrregularity> make_random_profile(
    const std::string& name, const std::string& spectrum, double start, std::optional<double> end,
    std::optional<double> wavelength_min, std::optional<double> wavelength_max, int harmonics,
    std::uint64_t seed, std::optional<double> taper);

}  // namespace dati::model
