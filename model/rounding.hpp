#pragma once
// Rounding a coordinate ratio to an index: std::floor and std::ceil of a finite double as an
// integer, computed by truncation and one comparison. Baseline x86-64 has no rounding instruction
// (SSE4.1's roundsd), so std::floor and std::ceil are library calls there; these are exact for
// every finite y with |y| < 2^63, the same integers.

#include <cstdint>

namespace dati::model {

/// floor(y) as an integer (y finite, |y| < 2^63).
inline std::int64_t floor_index(double y) {
  const auto t = static_cast<std::int64_t>(y);  // rounds toward zero
  return static_cast<double>(t) > y ? t - 1 : t;
}

/// ceil(y) as an integer (y finite, |y| < 2^63).
inline std::int64_t ceil_index(double y) {
  const auto t = static_cast<std::int64_t>(y);
  return static_cast<double>(t) < y ? t + 1 : t;
}

}  // namespace dati::model
