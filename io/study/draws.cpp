#include "io/study/draws.hpp"

#include <cmath>
#include <numbers>

#include "model/random_profile.hpp"

namespace dati::io::study {

std::uint64_t mix(std::uint64_t x) {
  return model::SplitMix64(x).next();
}

std::uint64_t case_seed(std::uint64_t study_seed, std::int64_t number) {
  return mix(mix(study_seed) ^ static_cast<std::uint64_t>(number));
}

namespace {
std::uint64_t key_bits(std::uint64_t case_seed, std::size_t key_index, std::uint64_t n) {
  return mix(mix(case_seed ^ static_cast<std::uint64_t>(key_index)) ^ n);
}
}  // namespace

double uniform_variate(std::uint64_t case_seed, std::size_t key_index, std::uint64_t n) {
  return (static_cast<double>(key_bits(case_seed, key_index, n) >> 11) + 0.5) * 0x1.0p-53;
}

double draw(const RandomAxis& axis, std::size_t key_index, std::uint64_t seed) {
  auto standard_normal = [&]() {
    const double u0 = uniform_variate(seed, key_index, 0), u1 = uniform_variate(seed, key_index, 1);
    return std::sqrt(-2.0 * std::log(u0)) * std::cos(2.0 * std::numbers::pi * u1);
  };
  switch (axis.distribution) {
    case Distribution::Normal:
      return axis.first + axis.second * standard_normal();
    case Distribution::Lognormal: {
      const double variance = std::log1p(axis.second * axis.second);
      return std::exp(std::log(axis.first) - 0.5 * variance + std::sqrt(variance) * standard_normal());
    }
    case Distribution::Uniform:
      return axis.first + (axis.second - axis.first) * uniform_variate(seed, key_index, 0);
    case Distribution::Seed:
      return static_cast<double>(key_bits(seed, key_index, 0) >> 11);
  }
  return 0.0;
}

}  // namespace dati::io::study
