#include "model/track_defects.hpp"

#include "model/input_error.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

namespace dati::model {
namespace {

/// "defect.N.key" for messages; a section without a name is numbered from 1 in list order.
std::string key_of(const TrackDefectParams& defect, std::size_t index, const char* key) {
  const std::string section = defect.name.empty() ? "defect." + std::to_string(index + 1) : defect.name;
  return section + "." + key;
}

template <typename T>
[[noreturn]] void fail(const std::string& key, T value, const std::string& allowed) {
  throw InputError(key, shown_default(value), allowed);
}

void require_factor(const std::string& key, double value) {
  if (!(value >= 0.0) || !std::isfinite(value)) fail(key, value, "must be a finite value >= 0");
}

/// The sleepers a support defect applies to: [first, last].
std::pair<std::int64_t, std::int64_t> sleepers_of(const TrackDefectParams& d, std::size_t index,
                                                  std::int64_t sleepers, double spacing,
                                                  std::span<const double> positions) {
  const std::string type = track_defect_type_name(d.type);
  if (d.x) {
    fail(key_of(d, index, "x"), *d.x,
         "only a rail-joint is located by x; a " + type + " defect takes " + key_of(d, index, "sleeper") +
             " or " + key_of(d, index, "start") + " and " + key_of(d, index, "end"));
  }
  const bool range = d.start.has_value() || d.end.has_value();
  if (d.sleeper && range) {
    fail(key_of(d, index, "sleeper"), *d.sleeper,
         "give either the sleeper or a range (" + key_of(d, index, "start") + ", " + key_of(d, index, "end") +
             "), not both");
  }
  if (d.sleeper) {
    const std::int64_t i = *d.sleeper;
    if (i < 0 || i >= sleepers) {
      fail(key_of(d, index, "sleeper"), i,
           "must lie in [0, " + std::to_string(sleepers - 1) +
               "] (track.sleepers = " + std::to_string(sleepers) + ")");
    }
    return {i, i};
  }
  if (!range) {
    std::ostringstream message;
    message << "give " << key_of(d, index, "sleeper") << " or " << key_of(d, index, "start") << " and "
            << key_of(d, index, "end") << " (m)";
    throw InputError(key_of(d, index, "type"), shown_default(type), message.str());
  }
  if (!d.start || !d.end) {
    const char* missing = d.start ? "end" : "start";
    const char* given = d.start ? "start" : "end";
    fail(key_of(d, index, given), d.start ? *d.start : *d.end,
         std::string("needs ") + key_of(d, index, missing) + " too (a range start..end in m)");
  }
  if (!std::isfinite(*d.start)) fail(key_of(d, index, "start"), *d.start, "must be finite");
  if (!(*d.end >= *d.start) || !std::isfinite(*d.end)) {
    std::ostringstream allowed;
    allowed << "must be finite and >= " << key_of(d, index, "start") << " = " << *d.start;
    fail(key_of(d, index, "end"), *d.end, allowed.str());
  }
  // Sleeper i is at x = i spacing; a bound within 1e-9 spacing of a sleeper includes it.
  const double slack = 1e-9;
  double first = 0.0, last = 0.0;
  if (positions.empty()) {
    first = std::max(0.0, std::ceil(*d.start / spacing - slack));
    last = std::min(static_cast<double>(sleepers - 1), std::floor(*d.end / spacing + slack));
  } else {
    // The sleepers at x within [start, end], the same slack in m per m of nominal spacing.
    const auto lo = std::lower_bound(positions.begin(), positions.end(), *d.start - slack * spacing);
    const auto hi = std::upper_bound(positions.begin(), positions.end(), *d.end + slack * spacing);
    first = static_cast<double>(lo - positions.begin());
    last = static_cast<double>(hi - positions.begin()) - 1.0;
  }
  if (first > last) {
    std::ostringstream allowed;
    allowed << "the range [" << *d.start << ", " << *d.end << "] m contains no sleeper (";
    if (positions.empty()) {
      allowed << "sleeper i at x = i * " << spacing << " m, i = 0 .. " << sleepers - 1 << ")";
    } else {
      allowed << "sleepers 0 .. " << sleepers - 1 << " at x = 0 .. " << positions.back()
              << " m, the spacing varying along the track)";
    }
    fail(key_of(d, index, "start"), *d.start, allowed.str());
  }
  return {static_cast<std::int64_t>(first), static_cast<std::int64_t>(last)};
}

}  // namespace

const char* track_defect_type_name(TrackDefectType type) {
  switch (type) {
    case TrackDefectType::HangingSleeper:
      return "hanging-sleeper";
    case TrackDefectType::Fastening:
      return "fastening";
    case TrackDefectType::Ballast:
      return "ballast";
    case TrackDefectType::Formation:
      return "formation";
    case TrackDefectType::RailJoint:
      return "rail-joint";
  }
  return "unknown";
}

ResolvedTrackDefects resolve_track_defects(const std::vector<TrackDefectParams>& defects,
                                           std::int64_t sleepers, double spacing, int elements_per_bay,
                                           std::span<const double> positions) {
  std::map<std::int64_t, SupportModification> supports;
  std::map<std::int64_t, double> joints;
  const double element_length = spacing / elements_per_bay;
  const std::int64_t last_node = (sleepers - 1) * elements_per_bay;
  for (std::size_t index = 0; index < defects.size(); ++index) {
    const TrackDefectParams& d = defects[index];
    if (d.type == TrackDefectType::RailJoint) {
      if (d.start || d.end) {
        fail(key_of(d, index, d.start ? "start" : "end"), d.start ? *d.start : *d.end,
             "a rail-joint is located by " + key_of(d, index, "x") + " or " + key_of(d, index, "sleeper") +
                 ", not by a range");
      }
      if (d.x && d.sleeper) {
        fail(key_of(d, index, "sleeper"), *d.sleeper, "give either the sleeper or x, not both");
      }
      std::int64_t node = 0;
      if (d.x) {
        const double length =
            positions.empty() ? static_cast<double>(sleepers - 1) * spacing : positions.back();
        if (!(*d.x >= 0.0 && *d.x <= length)) {
          std::ostringstream allowed;
          allowed << "must lie on the track, [0, " << length << "] m";
          fail(key_of(d, index, "x"), *d.x, allowed.str());
        }
        if (positions.empty()) {
          node = std::clamp(static_cast<std::int64_t>(std::llround(*d.x / element_length)), std::int64_t{0},
                            last_node);
        } else {
          // The nearest rail node: in the bay holding x, its nodes divide the bay evenly.
          const auto above = std::upper_bound(positions.begin(), positions.end(), *d.x);
          const std::int64_t bay = std::clamp<std::int64_t>(above - positions.begin() - 1, 0, sleepers - 2);
          const double x0 = positions[static_cast<std::size_t>(bay)];
          const double bay_element =
              (positions[static_cast<std::size_t>(bay + 1)] - x0) / static_cast<double>(elements_per_bay);
          node = std::clamp(
              bay * elements_per_bay + static_cast<std::int64_t>(std::llround((*d.x - x0) / bay_element)),
              std::int64_t{0}, last_node);
        }
      } else if (d.sleeper) {
        if (*d.sleeper < 0 || *d.sleeper >= sleepers) {
          fail(key_of(d, index, "sleeper"), *d.sleeper,
               "must lie in [0, " + std::to_string(sleepers - 1) + "]");
        }
        node = *d.sleeper * elements_per_bay;
      } else {
        std::ostringstream message;
        message << "give " << key_of(d, index, "x") << " (m) or " << key_of(d, index, "sleeper");
        throw InputError(key_of(d, index, "type"), "rail-joint", message.str());
      }
      if (!(d.bending_factor > 0.0 && d.bending_factor <= 1.0)) {
        fail(key_of(d, index, "bending_factor"), d.bending_factor, "must lie in (0, 1]");
      }
      auto [it, inserted] = joints.emplace(node, d.bending_factor);
      if (!inserted) it->second *= d.bending_factor;
      continue;
    }

    const auto [first, last] = sleepers_of(d, index, sleepers, spacing, positions);
    if (d.type == TrackDefectType::HangingSleeper) {
      if (!(d.gap >= 0.0) || !std::isfinite(d.gap))
        fail(key_of(d, index, "gap"), d.gap, "must be a finite value >= 0 m");
    } else {
      require_factor(key_of(d, index, "stiffness_factor"), d.stiffness_factor);
      require_factor(key_of(d, index, "damping_factor"), d.damping_factor);
    }
    for (std::int64_t i = first; i <= last; ++i) {
      SupportModification& m = supports[i];
      switch (d.type) {
        case TrackDefectType::Fastening:
          m.pad_stiffness_factor *= d.stiffness_factor;
          m.pad_damping_factor *= d.damping_factor;
          break;
        case TrackDefectType::Ballast:
          m.ballast_stiffness_factor *= d.stiffness_factor;
          m.ballast_damping_factor *= d.damping_factor;
          break;
        case TrackDefectType::Formation:
          m.formation_stiffness_factor *= d.stiffness_factor;
          m.formation_damping_factor *= d.damping_factor;
          break;
        case TrackDefectType::HangingSleeper:
          if (m.gap) {
            fail(key_of(d, index, "gap"), d.gap,
                 "sleeper " + std::to_string(i) +
                     " already hangs (an earlier hanging-sleeper section); one gap per sleeper");
          }
          m.gap = d.gap;
          break;
        case TrackDefectType::RailJoint:
          break;
      }
    }
  }
  ResolvedTrackDefects resolved;
  resolved.supports.assign(supports.begin(), supports.end());
  resolved.joints.assign(joints.begin(), joints.end());
  return resolved;
}

UnilateralStatics solve_unilateral_statics(const std::vector<UnilateralSupport>& supports,
                                           const Eigen::MatrixXd& compliance,
                                           const Eigen::VectorXd& opening_free) {
  const auto n = static_cast<Eigen::Index>(supports.size());
  if (compliance.rows() != n || compliance.cols() != n || opening_free.size() != n) {
    std::ostringstream message;
    message << "solve_unilateral_statics: " << n << " supports, compliance " << compliance.rows() << " x "
            << compliance.cols() << ", opening_free " << opening_free.size();
    throw std::invalid_argument(message.str());
  }
  UnilateralStatics result;
  result.forces = Eigen::VectorXd::Zero(n);
  auto active_of = [&](const Eigen::VectorXd& opening) {
    std::vector<Eigen::Index> active;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (opening(j) > 0.0 && supports[static_cast<std::size_t>(j)].stiffness > 0.0) active.push_back(j);
    }
    return active;
  };
  std::vector<Eigen::Index> active = active_of(opening_free);
  const int limit = 4 * static_cast<int>(n) + 20;
  for (result.iterations = 1; result.iterations <= limit; ++result.iterations) {
    const auto m = static_cast<Eigen::Index>(active.size());
    result.forces.setZero();
    if (m > 0) {
      Eigen::MatrixXd system(m, m);
      Eigen::VectorXd rhs(m);
      for (Eigen::Index a = 0; a < m; ++a) {
        for (Eigen::Index b = 0; b < m; ++b) system(a, b) = compliance(active[a], active[b]);
        system(a, a) += 1.0 / supports[static_cast<std::size_t>(active[a])].stiffness;
        rhs(a) = opening_free(active[a]);
      }
      const Eigen::VectorXd f = system.ldlt().solve(rhs);
      for (Eigen::Index a = 0; a < m; ++a) result.forces(active[a]) = f(a);
    }
    const Eigen::VectorXd opening = opening_free - compliance * result.forces;
    const std::vector<Eigen::Index> next = active_of(opening);
    if (next == active) {
      result.forces = result.forces.cwiseMax(0.0);
      return result;
    }
    active = next;
  }
  throw std::runtime_error("solve_unilateral_statics: the active set of " + std::to_string(n) +
                           " unilateral supports did not settle in " + std::to_string(limit) + " iterations");
}

}  // namespace dati::model
