#pragma once
// The random draws of a Monte Carlo study, reproducible bit for bit from two integers.
//
// A case's seed is SplitMix64 of the study's seed and the case number (the sample number with
// [study] common_draws = true, so that sample s draws alike at every grid point):
//   case_seed = h(h(study_seed) xor case),   h(x) = the first output of SplitMix64 seeded with x
// and the n-th uniform variate of the k-th [random] key of that case is
//   u = (top 53 bits of h(h(case_seed xor k) xor n) + 1/2) x 2^-53,  in (0, 1), never 0 or 1.
// So any case can be drawn again alone, on any machine, from the study seed and its number; the
// draws of one key do not depend on the others' order of use.
// Normal variates: Box-Muller from u0, u1 (z = sqrt(-2 ln u0) cos(2 pi u1)); lognormal(mean, cov):
// exp(mu + sigma z) with sigma^2 = ln(1 + cov^2), mu = ln(mean) - sigma^2 / 2, whose mean is `mean`
// and coefficient of variation `cov`; uniform(a, b): a + (b - a) u0; seed: the top 53 bits of
// h(h(case_seed xor k) xor 0), an integer in [0, 2^53) (exact as a double in study.h5).
// ln, sqrt, cos and exp are the C library's: the same build on the same libm gives the same bits.

#include <cstdint>

#include "io/study/study_file.hpp"

namespace dati::io::study {

/// SplitMix64's first output for state `x` (model/random_profile.hpp's generator).
std::uint64_t mix(std::uint64_t x);

/// The seed of case `number` of a study seeded `study_seed`.
std::uint64_t case_seed(std::uint64_t study_seed, std::int64_t number);

/// The n-th uniform variate in (0, 1) of the key at `key_index` of [random], for a case's seed.
double uniform_variate(std::uint64_t case_seed, std::size_t key_index, std::uint64_t n);

/// The value of `axis` (the key at `key_index` of [random]) for the case seeded `case_seed`.
double draw(const RandomAxis& axis, std::size_t key_index, std::uint64_t case_seed);

}  // namespace dati::io::study
