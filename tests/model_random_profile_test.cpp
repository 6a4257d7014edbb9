// Random rail profiles from a spectrum (model/random_profile.hpp, docs/irregularities.md): the
// generator and the portable sine/cosine it relies on, the spectra and their band integrals, the
// generated profile's PSD (by a Welch estimate written here) and variance against the target,
// reproducibility (same seed -> the same bits, another seed -> another profile), the sampling and
// interpolation against the direct harmonic sum, the tapers, and every constructor error.
#include "model/random_profile.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <complex>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

namespace dati::model {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kPi = std::numbers::pi;

// --------------------------------------------------------------------------------------------------
// Known-answer values of the reference splitmix64.c (Vigna), seed 1234567, computed independently
// (a Python transcription of the reference); any conforming implementation yields exactly these.
TEST(SplitMix64, MatchesTheReferenceSequence) {
  SplitMix64 generator(1234567);
  const std::uint64_t expected[] = {6457827717110365317ULL, 3203168211198807973ULL, 9817491932198370423ULL,
                                    4593380528125082431ULL, 16408922859458223821ULL};
  for (std::uint64_t value : expected) EXPECT_EQ(generator.next(), value);
  SplitMix64 zero(0);
  EXPECT_EQ(zero.next(), 16294208416658607535ULL);
}

TEST(SplitMix64, UnitValuesAreTheTop53BitsTimesTwoToTheMinus53) {
  SplitMix64 a(42), b(42);
  for (int i = 0; i < 1000; ++i) {
    const std::uint64_t z = a.next();
    const double u = b.next_unit();
    EXPECT_EQ(u, std::ldexp(static_cast<double>(z >> 11), -53));  // exact: 53-bit integer times a power of 2
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
}

// portable_sincos against the C library's sin/cos (glibc's are accurate to < 1 ulp): Taylor truncation
// < 1e-19, Horner rounding ~ 2 ulp(1) = 4.4e-16, the reduction exact up to 1e-37 k; 5e-16 absolute
// (results are <= 1 in magnitude) allows a few ulps on both sides.
TEST(PortableSinCos, AgreesWithTheLibraryWithinAFewUlps) {
  SplitMix64 generator(7);
  double worst = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const double scale = (i % 4 == 0) ? 1e6 : (i % 4 == 1) ? 1e3 : (i % 4 == 2) ? 10.0 : 1.0;
    const double angle = (2.0 * generator.next_unit() - 1.0) * scale;
    const SinCos sc = portable_sincos(angle);
    worst = std::max({worst, std::abs(sc.sin - std::sin(angle)), std::abs(sc.cos - std::cos(angle))});
  }
  EXPECT_LT(worst, 5e-16);
  for (double angle : {0.0, kPi / 4, kPi / 2, kPi, -kPi / 2, 3 * kPi / 4}) {
    EXPECT_NEAR(portable_sincos(angle).sin, std::sin(angle), 5e-16) << angle;
    EXPECT_NEAR(portable_sincos(angle).cos, std::cos(angle), 5e-16) << angle;
  }
  EXPECT_EQ(portable_sincos(0.0).sin, 0.0);
  EXPECT_EQ(portable_sincos(0.0).cos, 1.0);
  EXPECT_THROW(portable_sincos(2e6), std::domain_error);
}

// --------------------------------------------------------------------------------------------------
// S(Omega) in SI from docs/irregularities.md, evaluated by hand (Python, double precision) from the formulas
// with their stated units: FRA class 4 at Omega = 1 rad/m,
//   0.25 * 0.5376 cm^2 rad/m * 0.8245^2 / (1 * (1 + 0.8245^2)) = 0.054390 cm^2/(rad/m) = 5.4390e-6
//   m^2/(rad/m);
// German low interference at 0.5 rad/m: 4.032e-7 * 0.8246^2 / ((0.25 + 0.0206^2)(0.25 + 0.8246^2)).
// 1e-12 relative: a handful of roundings in either evaluation.
TEST(Spectra, DensitiesInSiUnits) {
  EXPECT_NEAR(spectral_density(TrackSpectrum::Fra4, 1.0), 5.4390486964e-06, 1e-12 * 5.44e-6 + 1e-16);
  EXPECT_NEAR(spectral_density(TrackSpectrum::GermanLow, 0.5), 1.1772370812e-06, 1e-12 * 1.18e-6 + 1e-16);
  // S is linear in A_v: the classes scale by their A_v ratios, the German spectra by 1.080 / 0.4032.
  EXPECT_NEAR(spectral_density(TrackSpectrum::Fra1, 0.3) / spectral_density(TrackSpectrum::Fra6, 0.3),
              1.2107 / 0.0339, 1e-12);
  EXPECT_NEAR(
      spectral_density(TrackSpectrum::GermanHigh, 2.0) / spectral_density(TrackSpectrum::GermanLow, 2.0),
      1.080e-6 / 4.032e-7, 1e-12);
  EXPECT_EQ(default_band(TrackSpectrum::Fra2).shortest, 1.524);
  EXPECT_EQ(default_band(TrackSpectrum::Fra2).longest, 304.8);
  EXPECT_EQ(default_band(TrackSpectrum::GermanHigh).shortest, 1.0);
  EXPECT_EQ(default_band(TrackSpectrum::GermanHigh).longest, 80.0);
  EXPECT_EQ(parse_track_spectrum("german-high", "x"), TrackSpectrum::GermanHigh);
  EXPECT_EQ(track_spectrum_name(TrackSpectrum::Fra3), "fra-3");
}

/// integral of S over [lo, hi] by composite Simpson in u = ln Omega (S Omega is smooth in u).
double simpson_variance(TrackSpectrum spectrum, double lo, double hi, int intervals) {
  const double a = std::log(lo), b = std::log(hi), h = (b - a) / intervals;
  double sum = 0.0;
  for (int i = 0; i <= intervals; ++i) {
    const double omega = std::exp(a + i * h);
    const double weight = (i == 0 || i == intervals) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    sum += weight * spectral_density(spectrum, omega) * omega;
  }
  return sum * h / 3.0;
}

// The closed-form band integrals against Simpson with 20000 intervals in ln Omega over ~8 e-folds: the
// Simpson error h^4/180 max|f''''| with h = 4e-4 is ~1e-16 relative; 1e-10 leaves room for round-off.
TEST(Spectra, BandIntegralsInClosedFormMatchQuadrature) {
  for (TrackSpectrum s :
       {TrackSpectrum::Fra1, TrackSpectrum::Fra4, TrackSpectrum::GermanLow, TrackSpectrum::GermanHigh}) {
    const WavelengthBand band = default_band(s);
    const double lo = 2 * kPi / band.longest, hi = 2 * kPi / band.shortest;
    const double closed = spectral_variance(s, lo, hi);
    EXPECT_NEAR(closed, simpson_variance(s, lo, hi, 20000), 1e-10 * closed) << track_spectrum_name(s);
    // and over a sub-band, where the partial fractions nearly cancel
    EXPECT_NEAR(spectral_variance(s, 1.0, 1.001), simpson_variance(s, 1.0, 1.001, 200),
                1e-10 * spectral_variance(s, 1.0, 1.001));
  }
  // FRA class 4 over 1.524-304.8 m: sigma = 25.03 mm (Python quadrature, 2e5 intervals).
  EXPECT_NEAR(std::sqrt(spectral_variance(TrackSpectrum::Fra4, 2 * kPi / 304.8, 2 * kPi / 1.524)), 25.0348e-3,
              1e-7);
}

// --------------------------------------------------------------------------------------------------
RandomProfileSpec spec(TrackSpectrum spectrum, double start, double end, std::uint64_t seed = 1) {
  RandomProfileSpec s;
  s.spectrum = spectrum;
  s.start = start;
  s.end = end;
  s.band = default_band(spectrum);
  s.seed = seed;
  return s;
}

/// In-place radix-2 Cooley-Tukey FFT, X_j = sum_n x_n exp(-2 pi i j n / M), M a power of 2.
void fft(std::vector<std::complex<double>>& a) {
  const std::size_t n = a.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const double angle = -2.0 * kPi / static_cast<double>(len);
    for (std::size_t i = 0; i < n; i += len) {
      for (std::size_t k = 0; k < len / 2; ++k) {
        const std::complex<double> w = std::polar(1.0, angle * static_cast<double>(k));
        const std::complex<double> u = a[i + k], v = a[i + k + len / 2] * w;
        a[i + k] = u + v;
        a[i + k + len / 2] = u - v;
      }
    }
  }
}

/// Welch's one-sided PSD estimate in the wavenumber Omega (rad/m), m^2/(rad/m): Hann-windowed segments
/// of `segment` samples (a power of 2) overlapping by half, S_j = 2 dx |X_j|^2 / (2 pi sum w^2) averaged
/// over the segments, at Omega_j = 2 pi j / (segment dx), j = 1 .. segment/2 - 1. Normalised so that
/// sum_j S_j dOmega = mean of (w r)^2 / mean of w^2, the variance.
struct Welch {
  double d_omega = 0.0;
  std::vector<double> psd;  ///< index j
  int segments = 0;
};
Welch welch(const std::vector<double>& r, double dx, std::size_t segment) {
  Welch out;
  out.d_omega = 2 * kPi / (static_cast<double>(segment) * dx);
  out.psd.assign(segment / 2, 0.0);
  std::vector<double> window(segment);
  double window_power = 0.0;
  for (std::size_t n = 0; n < segment; ++n) {
    window[n] = 0.5 * (1.0 - std::cos(2 * kPi * static_cast<double>(n) / static_cast<double>(segment)));
    window_power += window[n] * window[n];
  }
  std::vector<std::complex<double>> buffer(segment);
  for (std::size_t begin = 0; begin + segment <= r.size(); begin += segment / 2) {
    for (std::size_t n = 0; n < segment; ++n) buffer[n] = window[n] * r[begin + n];
    fft(buffer);
    for (std::size_t j = 1; j < segment / 2; ++j)
      out.psd[j] += 2 * dx * std::norm(buffer[j]) / (2 * kPi * window_power);
    ++out.segments;
  }
  for (double& value : out.psd) value /= out.segments;
  return out;
}

/// Generates a long record of `spectrum`, estimates its PSD and compares, octave by octave over the
/// band, the estimated power sum_j S_j dOmega with the target integral of S; and the record's variance
/// with the band integral.
void check_psd_and_variance(TrackSpectrum spectrum, double dx, std::size_t segment, int half_segments) {
  const double record = dx * static_cast<double>(segment / 2) * half_segments;  // sampled length, m
  // The profile extends 10 m beyond the record at both ends so that the 5 m tapers stay outside it.
  // 8 grid points per shortest wavelength (the minimum) keeps the test fast; the Hermite error there,
  // (2 pi / 8)^4 / 384 = 1e-3 of the shortest waves' amplitude, is far below the PSD tolerance.
  RandomProfileSpec s = spec(spectrum, -10.0, record + 10.0, 2024);
  s.samples_per_wavelength = 8;
  const RandomProfileIrregularity profile(s);
  std::vector<double> r(static_cast<std::size_t>(record / dx));
  for (std::size_t n = 0; n < r.size(); ++n) r[n] = profile.elevation(static_cast<double>(n) * dx);
  const Welch estimate = welch(r, dx, segment);
  ASSERT_EQ(estimate.segments, half_segments - 1);

  const WavelengthBand band = default_band(spectrum);
  const double lo = 2 * kPi / band.longest, hi = 2 * kPi / band.shortest;
  // Octave by octave, the Welch bins j whose cells [Omega_j - dOmega/2, Omega_j + dOmega/2) lie in the
  // octave are summed and compared with the target integral over the same cells, so that estimate and
  // target cover the same wavenumbers. The two cells next to each band edge are left out: Hann's main
  // lobe spreads a line over +-2 cells, so lines near an edge leak power out of the band there (up to
  // half of it); inside the band, leakage in and out balances up to the spectrum's curvature over the
  // lobe, (P_j-1 + P_j+1 - 2 P_j) / 6 per cell: <= 1.6 % for S ~ 1/Omega^2 two cells above the edge,
  // whence a bias allowance of 2 %.
  // Statistical tolerance: Welch's estimate of Gaussian noise has per cell a relative variance
  // 1.056 / K for K half-overlapping Hann segments (Welch 1967: 1 + 2 rho^2, rho = 0.167), and a sum
  // over m adjacent cells 1.944 m times a cell's variance (Hann correlates neighbouring periodogram
  // values by 4/9 and next-neighbours by 1/36): relative standard deviation sqrt(2.05 / (m K)). The
  // profile (deterministic amplitudes, random phases) fluctuates less than Gaussian noise; 3 standard
  // deviations is the bound.
  const double cell = estimate.d_omega;
  const double first_cell = std::ceil(lo / cell + 2.5);  // lowest Omega_j / cell used
  const double last_cell = std::floor(hi / cell - 2.5);  // highest
  // Bins are octaves, except that the lowest octaves are merged until a bin holds >= 16 cells (the
  // tolerance then stays near 20 %).
  double worst = 0.0;
  double a = lo;
  while (a < hi * (1 - 1e-12)) {
    double b = std::min(2 * a, hi);
    while (b < hi && (std::floor(b / cell + 0.5) - std::max(std::ceil(a / cell + 0.5), first_cell)) < 16) {
      b = std::min(2 * b, hi);
    }
    double estimated = 0.0;
    int bins = 0;
    double cells_lo = 0.0, cells_hi = 0.0;
    for (std::size_t j = 1; j < estimate.psd.size(); ++j) {
      const auto jj = static_cast<double>(j);
      if (jj < first_cell || jj > last_cell) continue;
      if (!((jj - 0.5) * cell >= a && (jj - 0.5) * cell < b)) continue;  // the cell starts in the octave
      if (bins == 0) cells_lo = (jj - 0.5) * cell;
      cells_hi = (jj + 0.5) * cell;
      estimated += estimate.psd[j] * cell;
      ++bins;
    }
    ASSERT_GE(bins, 16) << "bin " << a << " .. " << b;
    const double target = spectral_variance(spectrum, cells_lo, cells_hi);
    const double tolerance = 3.0 * std::sqrt(2.05 / (bins * estimate.segments)) + 0.02;
    const double ratio = estimated / target;
    worst = std::max(worst, std::abs(ratio - 1));
    std::printf("[ info ]   %.4f-%.4f rad/m: %3d cells, estimate / target = %.3f (tolerance %.3f)\n",
                cells_lo, cells_hi, bins, ratio, tolerance);
    EXPECT_NEAR(ratio, 1.0, tolerance) << track_spectrum_name(spectrum) << " cells " << cells_lo << " .. "
                                       << cells_hi << " rad/m, " << bins << " cells";
    a = b;
  }
  std::printf("[ info ] %s: %d Welch segments of %.0f m; worst octave deviation %.1f %%\n",
              track_spectrum_name(spectrum).c_str(), estimate.segments, static_cast<double>(segment) * dx,
              100 * worst);

  // Variance: the harmonics carry sum S(Omega_k) dOmega, the midpoint rule for the band integral
  // (|error| 0.34 % for FRA and 0.05 % for German with N = 1000: S'' dOmega^2 / 24 summed, computed),
  // and the record's mean square differs from it by the cross terms a_k a_l <cos cos> over the record
  // length L, each bounded by 1 / (|Omega_k - Omega_l| L) ~ 1 / 70 for neighbours: ~1 % of the
  // variance for the strongest (lowest) pair. 2 % covers both.
  double mean_square = 0.0;
  for (double value : r) mean_square += value * value;
  mean_square /= static_cast<double>(r.size());
  const double target = spectral_variance(spectrum, lo, hi);
  EXPECT_NEAR(mean_square / target, 1.0, 0.02) << track_spectrum_name(spectrum);
  EXPECT_NEAR(profile.harmonic_variance() / target, 1.0, 0.004);
  std::printf("[ info ] %s: record variance / target = %.4f, harmonics / target = %.4f\n",
              track_spectrum_name(spectrum).c_str(), mean_square / target,
              profile.harmonic_variance() / target);
}

// FRA band 0.0206-4.12 rad/m: 2048 m segments (dOmega 0.0031 rad/m, 6.7 bins in the lowest octave),
// sampled at 0.25 m (Nyquist 12.6 rad/m, 3x the band's top), 31 segments over 32.8 km.
TEST(RandomProfile, FraPsdAndVarianceMatchTheSpectrum) {
  check_psd_and_variance(TrackSpectrum::Fra4, 0.25, 8192, 32);
}

// German band 0.0785-6.28 rad/m: 512 m segments (dOmega 0.0123, 6.4 bins in the lowest octave), 0.125 m
// sampling (Nyquist 25 rad/m), 31 segments over 8.2 km.
TEST(RandomProfile, GermanPsdAndVarianceMatchTheSpectrum) {
  check_psd_and_variance(TrackSpectrum::GermanHigh, 0.125, 4096, 32);
}

// --------------------------------------------------------------------------------------------------
TEST(RandomProfile, SameSeedSameBitsOtherSeedOtherProfile) {
  const RandomProfileIrregularity a(spec(TrackSpectrum::Fra5, 0.0, 300.0, 99));
  const RandomProfileIrregularity b(spec(TrackSpectrum::Fra5, 0.0, 300.0, 99));
  const RandomProfileIrregularity c(spec(TrackSpectrum::Fra5, 0.0, 300.0, 100));
  ASSERT_EQ(a.grid_points(), b.grid_points());
  bool identical = true;
  double difference = 0.0, power = 0.0;
  for (std::size_t j = 0; j < a.grid_points(); ++j) {
    identical = identical && std::bit_cast<std::uint64_t>(a.grid_value(j)) ==
                                 std::bit_cast<std::uint64_t>(b.grid_value(j));
    difference += (a.grid_value(j) - c.grid_value(j)) * (a.grid_value(j) - c.grid_value(j));
    power += a.grid_value(j) * a.grid_value(j);
  }
  EXPECT_TRUE(identical);
  for (double x : {0.3, 17.77, 150.0, 299.9}) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a.elevation(x)), std::bit_cast<std::uint64_t>(b.elevation(x)));
    EXPECT_EQ(std::bit_cast<std::uint64_t>(*a.slope(x)), std::bit_cast<std::uint64_t>(*b.slope(x)));
  }
  // Independent phases: E|a - c|^2 = 2 E|a|^2; over 300 m (a few of the longest waves) the ratio is
  // far from 0 whatever the draw; 0.5 is a loose floor that an accidental seed-independence would fail.
  EXPECT_GT(difference / power, 0.5);
  // The phases are the SplitMix64 stream of the seed times 2 pi.
  SplitMix64 generator(99);
  for (std::size_t k = 0; k < 5; ++k) EXPECT_EQ(a.phase(k), 6.283185307179586 * generator.next_unit());
}

// The grid + Hermite interpolation against the direct sum w(x) sum a_k cos(Omega_k (x - start) + phi_k)
// (std::cos) at off-grid points. Cubic Hermite interpolation with exact nodal values and slopes errs by
// at most h^4/384 max|f''''| in value and (sqrt 3 / 216) h^3 max|f''''| in slope (Birkhoff & Priver
// 1967); for the harmonic sum, max|f''''| <= sum_k a_k Omega_k^4 (triangle inequality; the taper's
// own curvature over 5 m adds < 1e-3 of that), so the bounds below are computed from the harmonics,
// plus 1e-14 for rounding (~100 ulps of the 1e-2 m profile).
TEST(RandomProfile, InterpolationMatchesTheHarmonicSum) {
  const RandomProfileIrregularity p(spec(TrackSpectrum::Fra3, 100.0, 180.0, 5));
  const double start = 100.0, taper = 5.0;
  const auto direct = [&](double x, bool slope) {
    double g = 0.0, dg = 0.0;
    for (std::size_t k = 0; k < p.harmonic_count(); ++k) {
      const double theta = p.wavenumber(k) * (x - start) + p.phase(k);
      g += p.amplitude(k) * std::cos(theta);
      dg -= p.amplitude(k) * p.wavenumber(k) * std::sin(theta);
    }
    const double from_start = x - start, from_end = 180.0 - x;
    const double d = std::min(from_start, from_end);
    if (d >= taper) return slope ? dg : g;
    const double w = 0.5 * (1 - std::cos(kPi * d / taper));
    const double dw = (from_start <= from_end ? 1.0 : -1.0) * 0.5 * kPi / taper * std::sin(kPi * d / taper);
    return slope ? dw * g + w * dg : w * g;
  };
  double fourth_derivative = 0.0;  // sum a_k Omega_k^4, m^-3
  for (std::size_t k = 0; k < p.harmonic_count(); ++k)
    fourth_derivative += p.amplitude(k) * std::pow(p.wavenumber(k), 4);
  const double h = p.grid_spacing();
  const double value_bound = std::pow(h, 4) / 384 * fourth_derivative * 1.001 + 1e-14;
  const double slope_bound = std::sqrt(3.0) / 216 * std::pow(h, 3) * fourth_derivative * 1.001 + 1e-14;
  double worst_value = 0.0, worst_slope = 0.0;
  for (double x = 100.013; x < 180.0; x += 0.731) {
    worst_value = std::max(worst_value, std::abs(p.elevation(x) - direct(x, false)));
    worst_slope = std::max(worst_slope, std::abs(*p.slope(x) - direct(x, true)));
  }
  EXPECT_LE(worst_value, value_bound);
  EXPECT_LE(worst_slope, slope_bound);
  std::printf("[ info ] interpolation error %.2e m (bound %.2e), slope %.2e (bound %.2e)\n", worst_value,
              value_bound, worst_slope, slope_bound);
  // Tapered ends: r = 0 with zero slope at start and end, and 0 outside.
  EXPECT_EQ(p.elevation(100.0), 0.0);
  EXPECT_EQ(*p.slope(100.0), 0.0);
  EXPECT_NEAR(p.elevation(180.0), 0.0, 1e-15);
  EXPECT_NEAR(*p.slope(180.0), 0.0, 1e-12);
  EXPECT_EQ(p.elevation(99.0), 0.0);
  EXPECT_EQ(p.elevation(181.0), 0.0);
  EXPECT_EQ(p.support_begin(), 100.0);
  EXPECT_EQ(p.support_end(), 180.0);
  EXPECT_LE(p.grid_spacing(), 1.524 / 16);
}

// The interpolant's slope is continuous at grid points (cubic Hermite with shared nodal slopes): the
// jump over 2e with e = 1e-9 m is <= 2e max|r''| ~ 2e-9 * (4 rad/m)^2 * 1e-3 m.
TEST(RandomProfile, SlopeIsContinuousAtGridPoints) {
  const RandomProfileIrregularity p(spec(TrackSpectrum::GermanLow, 0.0, 60.0, 3));
  for (std::size_t j = 1; j + 1 < p.grid_points(); j += 37) {
    const double x = static_cast<double>(j) * p.grid_spacing();
    EXPECT_NEAR(*p.slope(x - 1e-9), *p.slope(x + 1e-9), 1e-10) << x;
    EXPECT_NEAR(p.elevation(x - 1e-9), p.elevation(x + 1e-9), 1e-11) << x;
  }
}

TEST(RandomProfile, ErrorsNameKeyAndValue) {
  const auto make = [](const std::string& spectrum, double start, std::optional<double> end,
                       std::optional<double> shortest, std::optional<double> longest, int harmonics,
                       std::optional<double> taper) {
    return make_random_profile("irregularity.5", spectrum, start, end, shortest, longest, harmonics, 1,
                               taper);
  };
  EXPECT_THAT(
      [&] { make("fra-7", 0, 100.0, {}, {}, 1000, {}); },
      ThrowsMessage<std::invalid_argument>(AllOf(HasSubstr("irregularity.5.spectrum = fra-7"),
                                                 HasSubstr("fra-1 | fra-2"), HasSubstr("german-high"))));
  EXPECT_THAT(
      [&] { make("fra-4", 0, std::nullopt, {}, {}, 1000, {}); },
      ThrowsMessage<std::invalid_argument>(AllOf(HasSubstr("irregularity.5.end"), HasSubstr("not given"))));
  EXPECT_THAT([&] { make("fra-4", 50, 10.0, {}, {}, 1000, {}); },
              ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr("irregularity.5.end = 10"), HasSubstr("> start = 50"))));
  EXPECT_THAT([&] { make("fra-4", 0, 100.0, 0.0, {}, 1000, {}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("irregularity.5.wavelength_min = 0")));
  EXPECT_THAT([&] { make("fra-4", 0, 100.0, 2.0, 1.0, 1000, {}); },
              ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr("irregularity.5.wavelength_max = 1"), HasSubstr("> wavelength_min = 2"))));
  EXPECT_THAT([&] { make("fra-4", 0, 100.0, {}, {}, 0, {}); },
              ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr("irregularity.5.harmonics = 0"), HasSubstr("1 .. 1000000"))));
  EXPECT_THAT([&] { make("fra-4", 0, 100.0, {}, {}, 1000, 60.0); },
              ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr("irregularity.5.taper = 60"), HasSubstr("(end - start)/2 = 50"))));
  EXPECT_THAT([&] { make("fra-4", 0, 100.0, {}, {}, 1000, 0.0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("irregularity.5.taper = 0")));
  EXPECT_THAT([&] { make("german-low", 0, 2e5, 1.0, {}, 10, {}); },
              ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr("irregularity.5.end = 2e+05"), HasSubstr("too long"))));
  // Defaults: the spectrum's band, and a taper of 5 m or a quarter of a shorter stretch.
  const auto p = make("german-low", 0, 12.0, {}, {}, 50, {});
  EXPECT_EQ(p->spec().band.shortest, 1.0);
  EXPECT_EQ(p->spec().band.longest, 80.0);
  EXPECT_EQ(p->spec().taper, 3.0);
  EXPECT_EQ(make("fra-1", 0, 100.0, {}, {}, 50, {})->spec().taper, 5.0);
}

}  // namespace
}  // namespace dati::model
