#pragma once
// The track's support along the line: per sleeper, the values of the support keys that vary
// ([zone.N], [field.N], [track] supports_file), and the sleepers' positions when the spacing varies.
//
// Composition, for each key at sleeper i (x_i its position): the uniform value; replaced by the
// measured table where it covers x_i; replaced by each zone that sets the key (ramps from the value
// so far); multiplied by every field on the key, F(x_i) / u (u the key's uniform value: over the
// uniform track the values are F itself, with the field's mean and cov; a zone's value is scaled by
// the same relative deviation). Track defects ([defect.N]) act on
// the result. A key that no zone, field or table names costs nothing: only varied keys are stored,
// one double per sleeper.
//
// Positions: x_0 = 0, x_{i+1} = x_i + s(x_i), s the spacing (track.sleeper_spacing, changed by the
// zones that set sleeper_spacing, sampled at the sleeper that starts the bay).
//
// A field is a standard Gaussian process g with correlation exp(-|dx| / L) sampled at the sleepers
// as the exact AR(1) (Ornstein-Uhlenbeck) sequence g_i = r_i g_{i-1} + sqrt(1 - r_i^2) e_i,
// r_i = exp(-(x_i - x_{i-1}) / L), e_i independent standard normals (SplitMix64 + Box-Muller);
// exact for any spacing. Normal: F = mean (1 + cov g); lognormal: F = exp(mu + sigma g) with
// sigma^2 = ln(1 + cov^2), mu = ln(mean) - sigma^2 / 2 (mean and cov as asked, positive always).

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "model/parameters.hpp"

namespace dati::model {

/// "pad.stiffness", ..., "sleeper_spacing": the key as the input writes it in [zone.N] and as the
/// output names it.
const char* support_key_name(SupportKey key);
/// "N/m", "N s/m", "kg", "m".
const char* support_key_unit(SupportKey key);
/// The key named `name` (support_key_name's text; also "track.sleeper_spacing"); false if none.
bool support_key_from_name(const std::string& name, SupportKey& key);
/// The key's uniform value in `config` (track.sleeper_spacing for SleeperSpacing).
double uniform_support_value(const Config& config, SupportKey key);

/// Every sleeper's x (m): i * track.sleeper_spacing, or, when a [zone.N] sets sleeper_spacing,
/// x_0 = 0, x_{i+1} = x_i + s(x_i) (the positions a SupportProfile holds). Throws InputError for
/// zones that cannot be resolved or a spacing that comes out <= 0.
std::vector<double> sleeper_positions(const Config& config);
/// The track's length, the last sleeper's x (m): (sleepers - 1) * track.sleeper_spacing unless a zone
/// sets sleeper_spacing.
double track_length(const Config& config);
/// Sleeper i's x (m), as sleeper_positions(config)[i] (O(1) unless the spacing varies).
double sleeper_position(const Config& config, std::int64_t i);
/// The sleepers a track needs for its last sleeper to reach x >= 0 (m), the spacing as the zones give
/// it (beyond the configured sleepers too).
std::int64_t sleepers_to_reach(const Config& config, double x);

/// The per-sleeper values of one standard Gaussian field (mean 0, variance 1, correlation
/// exp(-|dx| / correlation_length)) at positions x (increasing), from `seed`.
std::vector<double> standard_gaussian_field(std::span<const double> x, double correlation_length,
                                            std::uint64_t seed);

class SupportProfile {
 public:
  /// The uniform profile of `config`'s keys on `sleepers` sleepers (nothing varies).
  SupportProfile() = default;
  /// Resolves config.zones, config.fields and config.support_table onto config.track.sleepers
  /// sleepers. Throws InputError naming the key for what cannot be resolved: zones that overlap
  /// and set the same key (naming both), ramps longer than their zone, a zone or field beyond the
  /// track, a field's mean on a key whose uniform value is 0, a value that comes out negative (or
  /// non-positive for the spacing).
  explicit SupportProfile(const Config& config);

  /// True when no key varies (the positions are i * spacing).
  bool uniform() const { return varied_.empty() && checkpoints_.empty(); }
  bool varies(SupportKey key) const { return slot_[index(key)] >= 0; }
  /// The keys that vary, in SupportKey order.
  const std::vector<SupportKey>& varied_keys() const { return varied_; }
  /// The value of `key` at sleeper i (the uniform value when the key does not vary). SleeperSpacing,
  /// when it varies: the length of the bay after sleeper i (the last sleeper: the bay before it).
  double value(SupportKey key, std::int64_t i) const {
    const int slot = slot_[index(key)];
    return slot < 0 ? uniform_[index(key)]
                    : columns_[static_cast<std::size_t>(slot)][static_cast<std::size_t>(i)];
  }
  /// Every sleeper's value of a varied key; empty when it does not vary.
  std::span<const double> values(SupportKey key) const;
  double uniform_value(SupportKey key) const { return uniform_[index(key)]; }

  /// True when the sleeper spacing varies (position(i) is then sleeper i's x).
  bool spaced() const { return !checkpoints_.empty(); }
  /// Sleeper i's x (m), precondition spaced(): x_{i+1} = x_i + s_i rounded (s_i the SleeperSpacing
  /// column), summed from the nearest stored x at or before i (one every kCheckpointInterval
  /// sleepers), so the same bits as the whole sequence.
  double position(std::int64_t i) const {
    const auto k = static_cast<std::size_t>(i) / kCheckpointInterval;
    double x = checkpoints_[k];
    const double* s = columns_[static_cast<std::size_t>(slot_[index(SupportKey::SleeperSpacing)])].data();
    for (std::size_t j = k * kCheckpointInterval; j < static_cast<std::size_t>(i); ++j) x += s[j];
    return x;
  }
  /// The bay holding x when spaced(): the last sleeper at or before x, within [0, sleepers - 2].
  std::int64_t bay_holding(double x) const;
  /// x of every sleeper (m) when spaced() (computed, O(sleepers)); empty otherwise.
  std::vector<double> positions() const;

  /// Bytes held for the per-sleeper values (the varied keys' columns, the spacing's among them, and
  /// one x per kCheckpointInterval sleepers when the spacing varies).
  std::size_t bytes() const;
  static constexpr std::size_t kCheckpointInterval = 64;

 private:
  static std::size_t index(SupportKey key) { return static_cast<std::size_t>(key); }

  std::array<double, kSupportKeyCount> uniform_{};
  std::array<int, kSupportKeyCount> slot_{-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1};
  std::vector<SupportKey> varied_;
  std::vector<std::vector<double>> columns_;
  std::vector<double> checkpoints_;  ///< x of sleepers 0, 64, 128, ... when the spacing varies
};

}  // namespace dati::model
