#include "model/random_profile.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "model/rail_irregularities.hpp"

namespace dati::model {

namespace {

using detail::format_double;
using detail::throw_bad_value;

constexpr double kTwoPi = 6.283185307179586476925286766559;  // 2 pi, rounded to binary64

// FRA (docs/irregularities.md, "Random profile from a spectrum"): A_v in cm^2 rad/m for classes 1..6.
constexpr double kFraAv[6] = {1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339};
constexpr double kFraK = 0.25;
constexpr double kFraOmegaC = 0.8245;        // rad/m
constexpr double kSquareCmToSquareM = 1e-4;  // 1 cm^2 = 1e-4 m^2
// German (ERRI) spectra: A_v in m rad.
constexpr double kGermanAvLow = 4.032e-7;
constexpr double kGermanAvHigh = 1.080e-6;
constexpr double kGermanOmegaC = 0.8246;  // rad/m
constexpr double kGermanOmegaR = 0.0206;  // rad/m

bool is_fra(TrackSpectrum s) {
  return s != TrackSpectrum::GermanLow && s != TrackSpectrum::GermanHigh;
}
double fra_av_si(TrackSpectrum s) {
  return kSquareCmToSquareM * kFraAv[static_cast<int>(s)];
}  // m^2 rad/m
double german_av(TrackSpectrum s) {
  return s == TrackSpectrum::GermanLow ? kGermanAvLow : kGermanAvHigh;
}

/// atan(b) - atan(a) for 0 <= a <= b, without the cancellation of the plain difference.
double atan_difference(double a, double b) {
  return std::atan((b - a) / (1.0 + a * b));
}

// Taylor coefficients (-1)^n / (2n+1)! and (-1)^n / (2n)!; the divisions are folded at compile time
// with correct rounding, so they are the same constants everywhere.
constexpr double kSin[9] = {1.0,
                            -1.0 / 6.0,
                            1.0 / 120.0,
                            -1.0 / 5040.0,
                            1.0 / 362880.0,
                            -1.0 / 39916800.0,
                            1.0 / 6227020800.0,
                            -1.0 / 1307674368000.0,
                            1.0 / 355687428096000.0};
constexpr double kCos[10] = {1.0,
                             -1.0 / 2.0,
                             1.0 / 24.0,
                             -1.0 / 720.0,
                             1.0 / 40320.0,
                             -1.0 / 3628800.0,
                             1.0 / 479001600.0,
                             -1.0 / 87178291200.0,
                             1.0 / 20922789888000.0,
                             -1.0 / 6402373705728000.0};

// pi/2 = kPio2Hi + kPio2Mid + kPio2Lo (+ 1e-37): the first two with 33 significant bits, so that
// k * part is exact for |k| < 2^20 (the fdlibm split).
constexpr double kPio2Hi = 0x1.921fb544p+0;
constexpr double kPio2Mid = 0x1.0b4611a6p-34;
constexpr double kPio2Lo = 0x1.3198a2e037073p-69;
constexpr double kTwoOverPi = 0x1.45f306dc9c883p-1;  // 2/pi rounded to binary64

}  // namespace

// ---------------------------------------------------------------------------------------------------
std::vector<std::string> track_spectrum_names() {
  return {"fra-1", "fra-2", "fra-3", "fra-4", "fra-5", "fra-6", "german-low", "german-high"};
}

std::string track_spectrum_name(TrackSpectrum spectrum) {
  return track_spectrum_names()[static_cast<std::size_t>(spectrum)];
}

TrackSpectrum parse_track_spectrum(const std::string& word, const std::string& name) {
  const std::vector<std::string> names = track_spectrum_names();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (word == names[i]) return static_cast<TrackSpectrum>(i);
  }
  detail::throw_bad_word(name, "spectrum", word, names);
}

WavelengthBand default_band(TrackSpectrum spectrum) {
  if (is_fra(spectrum)) return {1.524, 304.8};  // 5 ft .. 1000 ft
  return {1.0, 80.0};
}

double spectral_density(TrackSpectrum spectrum, double wavenumber) {
  const double w2 = wavenumber * wavenumber;
  if (is_fra(spectrum)) {
    const double c2 = kFraOmegaC * kFraOmegaC;
    return kFraK * fra_av_si(spectrum) * c2 / (w2 * (w2 + c2));
  }
  const double c2 = kGermanOmegaC * kGermanOmegaC;
  const double r2 = kGermanOmegaR * kGermanOmegaR;
  return german_av(spectrum) * c2 / ((w2 + r2) * (w2 + c2));
}

double spectral_variance(TrackSpectrum spectrum, double lo, double hi) {
  if (is_fra(spectrum)) {
    // Wc^2 / (W^2 (W^2 + Wc^2)) = 1/W^2 - 1/(W^2 + Wc^2)
    const double c = kFraOmegaC;
    return kFraK * fra_av_si(spectrum) * ((hi - lo) / (lo * hi) - atan_difference(lo / c, hi / c) / c);
  }
  // Wc^2 / ((W^2 + Wr^2)(W^2 + Wc^2)) = Wc^2 / (Wc^2 - Wr^2) [1/(W^2 + Wr^2) - 1/(W^2 + Wc^2)]
  const double c = kGermanOmegaC;
  const double r = kGermanOmegaR;
  return german_av(spectrum) * c * c / (c * c - r * r) *
         (atan_difference(lo / r, hi / r) / r - atan_difference(lo / c, hi / c) / c);
}

// ---------------------------------------------------------------------------------------------------
SinCos portable_sincos(double angle) {
  if (!(std::abs(angle) <= kPortableSinCosLimit)) {
    throw std::domain_error("portable_sincos: |angle| = " + format_double(angle) + " rad exceeds " +
                            format_double(kPortableSinCosLimit));
  }
  const double k = std::floor(angle * kTwoOverPi + 0.5);                  // nearest multiple of pi/2
  const double r = ((angle - k * kPio2Hi) - k * kPio2Mid) - k * kPio2Lo;  // |r| <= pi/4 (+ a few ulps)
  const double r2 = r * r;
  double s = kSin[8];
  for (int i = 7; i >= 0; --i) s = s * r2 + kSin[i];
  s *= r;
  double c = kCos[9];
  for (int i = 8; i >= 0; --i) c = c * r2 + kCos[i];
  const auto quadrant = static_cast<int>(static_cast<std::int64_t>(k) & 3);  // two's complement: k mod 4
  switch (quadrant) {
    case 0:
      return {s, c};
    case 1:
      return {c, -s};
    case 2:
      return {-s, -c};
    default:
      return {-c, s};
  }
}

// ---------------------------------------------------------------------------------------------------
RandomProfileIrregularity::RandomProfileIrregularity(const RandomProfileSpec& spec, const std::string& name)
    : spec_(spec) {
  if (!std::isfinite(spec.start)) throw_bad_value(name, "start", spec.start, "must be finite (m)");
  if (!std::isfinite(spec.end) || !(spec.end > spec.start)) {
    throw_bad_value(name, "end", spec.end,
                    "must be finite and > start = " + format_double(spec.start) + " (m)");
  }
  if (!(spec.band.shortest > 0.0) || !std::isfinite(spec.band.shortest)) {
    throw_bad_value(name, "wavelength_min", spec.band.shortest, "must be > 0 and finite (m)");
  }
  if (!(spec.band.longest > spec.band.shortest) || !std::isfinite(spec.band.longest)) {
    throw_bad_value(name, "wavelength_max", spec.band.longest,
                    "must be finite and > wavelength_min = " + format_double(spec.band.shortest) + " (m)");
  }
  if (spec.harmonics < 1 || spec.harmonics > 1000000) {
    throw_bad_value(name, "harmonics", spec.harmonics, "must be an integer in 1 .. 1000000");
  }
  const double length = spec.end - spec.start;
  if (!(spec.taper > 0.0 && spec.taper <= 0.5 * length)) {
    throw_bad_value(name, "taper", spec.taper,
                    "must be > 0 and <= (end - start)/2 = " + format_double(0.5 * length) + " (m)");
  }
  if (spec.samples_per_wavelength < 8 || spec.samples_per_wavelength > 1024) {
    throw_bad_value(name, "samples_per_wavelength", spec.samples_per_wavelength,
                    "must be an integer in 8 .. 1024");
  }
  const double omega_lo = kTwoPi / spec.band.longest;
  const double omega_hi = kTwoPi / spec.band.shortest;
  if (!(omega_hi * length + kTwoPi <= kPortableSinCosLimit)) {
    throw_bad_value(
        name, "end", spec.end,
        "the profile is too long for its shortest wavelength: (end - start) / wavelength_min must "
        "stay below " +
            format_double(kPortableSinCosLimit / kTwoPi - 1.0));
  }

  // Harmonics: midpoints of N equal bins, amplitudes from the spectrum there, phases from the seed.
  const auto n = static_cast<std::size_t>(spec.harmonics);
  wavenumber_step_ = (omega_hi - omega_lo) / static_cast<double>(n);
  wavenumbers_.resize(n);
  amplitudes_.resize(n);
  phases_.resize(n);
  SplitMix64 generator(spec.seed);
  for (std::size_t k = 0; k < n; ++k) {
    wavenumbers_[k] = omega_lo + (static_cast<double>(k) + 0.5) * wavenumber_step_;
    amplitudes_[k] = std::sqrt(2.0 * spectral_density(spec.spectrum, wavenumbers_[k]) * wavenumber_step_);
    phases_[k] = kTwoPi * generator.next_unit();
  }

  // Grid: intervals of dx <= shortest / samples_per_wavelength covering [start, end] exactly.
  const double dx_max = spec.band.shortest / spec.samples_per_wavelength;
  const auto intervals = static_cast<std::size_t>(std::ceil(length / dx_max));
  dx_ = length / static_cast<double>(intervals);
  const std::size_t points = intervals + 1;
  nodes_.assign(2 * points, 0.0);

  // r_j = sum_k a_k cos(theta_kj), (dr/dx)_j = -sum_k a_k Omega_k sin(theta_kj), theta_kj = Omega_k j dx +
  // phi_k, by blocks of kBlock grid points: with the block's first point b, theta = theta_kb + Omega_k m dx
  // (m = j - b), so cos and sin follow from the angle-addition formulas with the phasor of theta_kb
  // (portable_sincos, once per block and harmonic) and a table of cos, sin(Omega_k m dx) per harmonic
  // (portable_sincos, once). No recurrence: no drift, and the loop over m has no dependency chain.
  // Each r_j is summed over k in increasing order.
  // Harmonics go in groups of kGroup so that the offset tables stay small (256 KB) whatever N; within
  // and across groups every r_j still receives its harmonics in increasing k.
  constexpr std::size_t kBlock = 64;
  constexpr std::size_t kGroup = 256;
  std::vector<double> offset_cos(kGroup * kBlock), offset_sin(kGroup * kBlock);
  std::vector<double> r(points, 0.0), dr(points, 0.0);
  for (std::size_t first = 0; first < n; first += kGroup) {
    const std::size_t last = std::min(n, first + kGroup);
    for (std::size_t k = first; k < last; ++k) {
      for (std::size_t m = 0; m < kBlock; ++m) {
        const SinCos e = portable_sincos(wavenumbers_[k] * (static_cast<double>(m) * dx_));
        offset_cos[(k - first) * kBlock + m] = e.cos;
        offset_sin[(k - first) * kBlock + m] = e.sin;
      }
    }
    for (std::size_t block = 0; block < points; block += kBlock) {
      const std::size_t count = std::min(kBlock, points - block);
      const double block_x = static_cast<double>(block) * dx_;
      double* rb = &r[block];
      double* drb = &dr[block];
      for (std::size_t k = first; k < last; ++k) {
        const SinCos p = portable_sincos(wavenumbers_[k] * block_x + phases_[k]);
        const double a = amplitudes_[k];
        const double a_omega = a * wavenumbers_[k];
        const double* ec = &offset_cos[(k - first) * kBlock];
        const double* es = &offset_sin[(k - first) * kBlock];
        for (std::size_t m = 0; m < count; ++m) {
          rb[m] += a * (p.cos * ec[m] - p.sin * es[m]);
          drb[m] -= a_omega * (p.sin * ec[m] + p.cos * es[m]);
        }
      }
    }
  }
  for (std::size_t j = 0; j < points; ++j) {
    nodes_[2 * j] = r[j];
    nodes_[2 * j + 1] = dr[j];
  }

  // Cosine taper w(d) = (1 - cos(pi d / taper)) / 2 at distance d from the nearer end.
  const double pi_over_taper = 0.5 * kTwoPi / spec.taper;
  for (std::size_t j = 0; j < points; ++j) {
    const double from_start = static_cast<double>(j) * dx_;
    const double from_end = static_cast<double>(points - 1 - j) * dx_;
    const bool near_start = from_start <= from_end;
    const double d = near_start ? from_start : from_end;
    if (d >= spec.taper) continue;
    const SinCos t = portable_sincos(pi_over_taper * d);
    const double w = 0.5 * (1.0 - t.cos);
    const double dw = (near_start ? 0.5 : -0.5) * pi_over_taper * t.sin;  // dw/dx
    const double g = nodes_[2 * j];
    const double dg = nodes_[2 * j + 1];
    nodes_[2 * j] = w * g;
    nodes_[2 * j + 1] = dw * g + w * dg;
  }
}

double RandomProfileIrregularity::harmonic_variance() const {
  double sum = 0.0;
  for (const double a : amplitudes_) sum += 0.5 * a * a;
  return sum;
}

double RandomProfileIrregularity::elevation(double x) const {
  if (!(x >= spec_.start && x <= spec_.end)) return 0.0;
  const double u = (x - spec_.start) / dx_;
  const std::size_t last_interval = grid_points() - 2;
  const std::size_t i = std::min(static_cast<std::size_t>(u), last_interval);
  const double t = u - static_cast<double>(i);
  const double* p = &nodes_[2 * i];  // r_i, r'_i, r_i+1, r'_i+1
  const double one_minus_t = 1.0 - t;
  const double h00 = (1.0 + 2.0 * t) * one_minus_t * one_minus_t;
  const double h10 = t * one_minus_t * one_minus_t;
  const double h01 = t * t * (3.0 - 2.0 * t);
  const double h11 = t * t * (t - 1.0);
  return h00 * p[0] + h10 * dx_ * p[1] + h01 * p[2] + h11 * dx_ * p[3];
}

std::optional<double> RandomProfileIrregularity::slope(double x) const {
  if (!(x >= spec_.start && x <= spec_.end)) return 0.0;
  const double u = (x - spec_.start) / dx_;
  const std::size_t last_interval = grid_points() - 2;
  const std::size_t i = std::min(static_cast<std::size_t>(u), last_interval);
  const double t = u - static_cast<double>(i);
  const double* p = &nodes_[2 * i];
  const double d00 = 6.0 * t * (t - 1.0);
  const double d10 = (3.0 * t - 4.0) * t + 1.0;
  const double d01 = -d00;
  const double d11 = (3.0 * t - 2.0) * t;
  return (d00 * p[0] + d01 * p[2]) / dx_ + d10 * p[1] + d11 * p[3];
}

// ---------------------------------------------------------------------------------------------------
std::unique_ptr<RandomProfileIrregularity> make_random_profile(
    const std::string& name, const std::string& spectrum, double start, std::optional<double> end,
    std::optional<double> wavelength_min, std::optional<double> wavelength_max, int harmonics,
    std::uint64_t seed, std::optional<double> taper) {
  RandomProfileSpec spec;
  spec.spectrum = parse_track_spectrum(spectrum, name);
  spec.start = start;
  if (!end)
    throw InputError(name + ".end", "", "not given; a random profile needs the x where it ends (m, > start)",
                     name + ".end: not given; a random profile needs the x where it ends (m, > start)");
  spec.end = *end;
  const WavelengthBand band = default_band(spec.spectrum);
  spec.band.shortest = wavelength_min.value_or(band.shortest);
  spec.band.longest = wavelength_max.value_or(band.longest);
  spec.harmonics = harmonics;
  spec.seed = seed;
  const double length = spec.end - spec.start;
  spec.taper = taper ? *taper : (std::isfinite(length) && length > 0.0 ? std::min(5.0, 0.25 * length) : 5.0);
  return std::make_unique<RandomProfileIrregularity>(spec, name);
}

}  // namespace dati::model
