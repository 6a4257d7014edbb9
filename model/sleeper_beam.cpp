#include "model/sleeper_beam.hpp"

#include "model/input_error.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace dati::model {
namespace {

void fail(const std::string& key, double value, const std::string& allowed) {
  throw InputError(key, shown_default(value), allowed);
}

void require_positive(const std::string& key, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) fail(key, value, "must be a finite value > 0");
}

void require_non_negative(const std::string& key, double value) {
  if (!(value >= 0.0) || !std::isfinite(value)) fail(key, value, "must be a finite value >= 0");
}

/// Elements per segment: proportional to the segment lengths, at least one each, `total` in all.
/// Deterministic: add to the segment with the longest elements, take from the one with the shortest.
std::vector<int> share_elements(const std::vector<double>& segments, int total) {
  const double length = [&] {
    double sum = 0.0;
    for (const double s : segments) sum += s;
    return sum;
  }();
  std::vector<int> count(segments.size());
  int assigned = 0;
  for (std::size_t j = 0; j < segments.size(); ++j) {
    count[j] = std::max(1, static_cast<int>(std::floor(total * segments[j] / length)));
    assigned += count[j];
  }
  while (assigned < total) {
    std::size_t longest = 0;
    for (std::size_t j = 1; j < segments.size(); ++j) {
      if (segments[j] / count[j] > segments[longest] / count[longest]) longest = j;
    }
    ++count[longest];
    ++assigned;
  }
  while (assigned > total) {
    std::size_t shortest = segments.size();
    for (std::size_t j = 0; j < segments.size(); ++j) {
      if (count[j] > 1 &&
          (shortest == segments.size() || segments[j] / count[j] < segments[shortest] / count[shortest]))
        shortest = j;
    }
    --count[shortest];
    --assigned;
  }
  return count;
}

}  // namespace

double SleeperBeamMesh::total_foundation_stiffness() const {
  double sum = 0.0;
  for (int e = 0; e < elements(); ++e)
    sum += foundation_stiffness[static_cast<std::size_t>(e)] * element_length(e);
  return sum;
}

double SleeperBeamMesh::total_foundation_damping() const {
  double sum = 0.0;
  for (int e = 0; e < elements(); ++e)
    sum += foundation_damping[static_cast<std::size_t>(e)] * element_length(e);
  return sum;
}

double SleeperBeamMesh::mass() const {
  double sum = 0.0;
  for (int e = 0; e < elements(); ++e)
    sum += sections[static_cast<std::size_t>(e)].mass_per_length * element_length(e);
  return sum;
}

BeamSection sleeper_section(const SleeperParams& sleeper, double height, double width) {
  BeamSection section;
  const double area = width * height;
  const double second_moment = width * height * height * height / 12.0;
  section.bending_stiffness = sleeper.youngs_modulus * second_moment;
  section.shear_flexibility =
      section.bending_stiffness / (sleeper.shear_coefficient * sleeper.shear_modulus * area);
  section.mass_per_length = sleeper.density * area;
  section.rotary_inertia = sleeper.density * second_moment;
  return section;
}

SleeperBeamMesh sleeper_beam_mesh(const SleeperParams& sleeper, const BallastParams& ballast) {
  require_positive("sleeper.length", sleeper.length);
  const double length = sleeper.length;
  if (!(sleeper.centre_length >= 0.0 && sleeper.centre_length <= length) ||
      !std::isfinite(sleeper.centre_length)) {
    fail("sleeper.centre_length", sleeper.centre_length,
         "must lie in [0, sleeper.length = " + std::to_string(length) + "] m");
  }
  const double centre_start = length - sleeper.centre_length;
  if (!(sleeper.rail_seat >= 0.0 && sleeper.rail_seat <= centre_start) || !std::isfinite(sleeper.rail_seat)) {
    std::ostringstream allowed;
    allowed << "must lie in [0, sleeper.length - sleeper.centre_length = " << centre_start
            << "] m (the rail seat lies between the sleeper end and the centre part)";
    fail("sleeper.rail_seat", sleeper.rail_seat, allowed.str());
  }
  require_positive("sleeper.youngs_modulus", sleeper.youngs_modulus);
  require_positive("sleeper.shear_modulus", sleeper.shear_modulus);
  require_positive("sleeper.shear_coefficient", sleeper.shear_coefficient);
  require_non_negative("sleeper.density", sleeper.density);
  require_positive("sleeper.height", sleeper.height);
  require_positive("sleeper.width", sleeper.width);
  require_positive("sleeper.centre_height", sleeper.centre_height);
  require_positive("sleeper.centre_width", sleeper.centre_width);
  require_non_negative("sleeper.centre_factor", sleeper.centre_factor);
  if (sleeper.foundation_stiffness)
    require_non_negative("sleeper.foundation_stiffness", *sleeper.foundation_stiffness);
  if (sleeper.foundation_damping)
    require_non_negative("sleeper.foundation_damping", *sleeper.foundation_damping);

  // Segments between the nodes that must exist: the end, the rail seat, the start of the centre
  // part, the centre. Empty segments (rail seat at the end, no centre part, ...) are dropped.
  const double tiny = 1e-12 * length;
  std::vector<double> bounds = {0.0};
  for (const double y : {sleeper.rail_seat, centre_start, length}) {
    if (y - bounds.back() > tiny) bounds.push_back(y);
  }
  std::vector<double> segments;
  for (std::size_t j = 1; j < bounds.size(); ++j) segments.push_back(bounds[j] - bounds[j - 1]);
  const int segment_count = static_cast<int>(segments.size());
  constexpr int kMaxSleeperElements = 200;
  if (sleeper.elements < segment_count || sleeper.elements > kMaxSleeperElements) {
    std::ostringstream allowed;
    allowed
        << "must lie in [" << segment_count << ", " << kMaxSleeperElements
        << "]: the rail seat and the start of the centre part must be nodes, so this sleeper needs at least "
        << segment_count << " elements";
    fail("sleeper.elements", sleeper.elements, allowed.str());
  }
  const auto elements = static_cast<std::size_t>(sleeper.elements);
  for (const auto* list : {&sleeper.heights, &sleeper.widths}) {
    const std::string key = list == &sleeper.heights ? "sleeper.heights" : "sleeper.widths";
    if (!list->empty() && list->size() != elements) {
      std::ostringstream message;
      message << key << " has " << list->size()
              << " values: give none or one per element (sleeper.elements = " << sleeper.elements << ")";
      throw InputError(
          key, std::to_string(list->size()) + " values",
          "give none or one per element (sleeper.elements = " + std::to_string(sleeper.elements) + ")",
          message.str());
    }
    for (std::size_t e = 0; e < list->size(); ++e)
      require_positive(key + "[" + std::to_string(e) + "]", (*list)[e]);
  }

  SleeperBeamMesh mesh;
  const std::vector<int> per_segment = share_elements(segments, sleeper.elements);
  mesh.nodes.push_back(0.0);
  for (std::size_t j = 0; j < segments.size(); ++j) {
    for (int k = 1; k <= per_segment[j]; ++k) {
      // The segment's end node is its bound exactly (so that the rail seat lies on a node).
      mesh.nodes.push_back(k == per_segment[j] ? bounds[j + 1]
                                               : bounds[j] + segments[j] * k / per_segment[j]);
    }
    if (std::abs(bounds[j + 1] - sleeper.rail_seat) <= tiny)
      mesh.rail_seat_node = static_cast<int>(mesh.nodes.size()) - 1;
  }
  if (sleeper.rail_seat <= tiny) mesh.rail_seat_node = 0;

  // Foundation outside / inside the centre part.
  const double foundation_length = centre_start + sleeper.centre_factor * sleeper.centre_length;
  auto derived = [&](const std::optional<double>& given, double total, const char* ballast_key) {
    if (given) return *given;
    if (!(foundation_length > 0.0)) {
      std::ostringstream message;
      message << "sleeper.centre_factor = " << sleeper.centre_factor
              << " with sleeper.centre_length = " << sleeper.centre_length
              << " m = sleeper.length leaves no foundation length to spread " << ballast_key
              << " over; give sleeper.foundation_stiffness and sleeper.foundation_damping";
      throw InputError("sleeper.centre_factor", shown_default(sleeper.centre_factor),
                       "leaves no foundation length; give sleeper.foundation_stiffness and "
                       "sleeper.foundation_damping",
                       message.str());
    }
    return total / foundation_length;
  };
  const double k = derived(sleeper.foundation_stiffness, ballast.stiffness, "ballast.stiffness");
  const double c = derived(sleeper.foundation_damping, ballast.damping, "ballast.damping");
  for (std::size_t e = 0; e < elements; ++e) {
    const double middle = 0.5 * (mesh.nodes[e] + mesh.nodes[e + 1]);
    const bool centre = middle > centre_start;
    const double h = !sleeper.heights.empty() ? sleeper.heights[e]
                     : centre                 ? sleeper.centre_height
                                              : sleeper.height;
    const double b = !sleeper.widths.empty() ? sleeper.widths[e]
                     : centre                ? sleeper.centre_width
                                             : sleeper.width;
    mesh.sections.push_back(sleeper_section(sleeper, h, b));
    mesh.foundation_stiffness.push_back(centre ? sleeper.centre_factor * k : k);
    mesh.foundation_damping.push_back(centre ? sleeper.centre_factor * c : c);
  }
  return mesh;
}

SleeperBeamLayout sleeper_beam_layout(const SleeperBeamMesh& mesh) {
  SleeperBeamLayout layout;
  const std::size_t nodes = mesh.nodes.size();
  layout.deflection.assign(nodes, -1);
  layout.rotation.assign(nodes, -1);
  int next = 0;
  layout.deflection[static_cast<std::size_t>(mesh.rail_seat_node)] = next++;
  for (std::size_t j = 0; j < nodes; ++j) {
    if (static_cast<int>(j) != mesh.rail_seat_node) layout.deflection[j] = next++;
    if (j + 1 < nodes) layout.rotation[j] = next++;  // the centre node's rotation is 0 by symmetry
  }
  layout.dofs = next;
  return layout;
}

std::vector<std::string> sleeper_dof_names(const SleeperBeamMesh& mesh, const SleeperBeamLayout& layout) {
  std::vector<std::string> names(static_cast<std::size_t>(layout.dofs));
  for (std::size_t j = 0; j < mesh.nodes.size(); ++j) {
    std::ostringstream where;
    where << " (y = " << mesh.nodes[j] << " m)";
    const std::string node =
        static_cast<int>(j) == mesh.rail_seat_node ? "rail seat" : "node " + std::to_string(j);
    names[static_cast<std::size_t>(layout.deflection[j])] = node + " deflection" + where.str();
    if (layout.rotation[j] >= 0)
      names[static_cast<std::size_t>(layout.rotation[j])] = node + " rotation" + where.str();
  }
  return names;
}

std::array<double, 16> foundation_matrix(const BeamSection& section, double length,
                                         double foundation_stiffness) {
  // k int N_w^T N_w dy is the translational consistent mass of the element (Friedman & Kosmatka,
  // model/beam_element.cpp) with rho A replaced by k: the same shape functions, the same integral.
  BeamSection foundation = section;
  foundation.mass_per_length = foundation_stiffness;
  foundation.rotary_inertia = 0.0;
  const ElementMatrices e = beam_element(foundation, length);
  std::array<double, 16> matrix{};
  for (int j = 0; j < 4; ++j) {
    for (int i = 0; i < 4; ++i) matrix[static_cast<std::size_t>(i + 4 * j)] = e.M(i, j);
  }
  return matrix;
}

ElementMatrices sleeper_beam_element(const BeamSection& section, double length, double foundation_stiffness,
                                     double foundation_damping, bool centre_end) {
  const ElementMatrices beam = beam_element(section, length);
  const std::array<double, 16> kff = foundation_matrix(section, length, foundation_stiffness);
  const std::array<double, 16> cff = foundation_matrix(section, length, foundation_damping);
  // int N_w dy = l (1/2, l/12, 1/2, -l/12) for every Phi (the Phi terms integrate to zero).
  const double l = length;
  const double shape_integral[4] = {0.5 * l, l * l / 12.0, 0.5 * l, -l * l / 12.0};

  // Full element (w1, theta1, w2, theta2, z_b); the centre element drops theta2 (local index 3).
  constexpr int kBallast = 4;
  const int full_to_local[5] = {0, 1, 2, centre_end ? -1 : 3, centre_end ? 3 : 4};
  ElementMatrices e;
  e.kind = ElementKind::SleeperBeam;
  e.size = centre_end ? 4 : 5;
  for (int a = 0; a < 5; ++a) {
    const int la = full_to_local[a];
    if (la < 0) continue;
    for (int b = 0; b < 5; ++b) {
      const int lb = full_to_local[b];
      if (lb < 0) continue;
      double k = 0.0, c = 0.0, m = 0.0;
      if (a < kBallast && b < kBallast) {
        const auto ab = static_cast<std::size_t>(a + 4 * b);
        k = beam.K(a, b) + kff[ab];
        c = cff[ab];
        m = beam.M(a, b);
      } else if (a == kBallast && b == kBallast) {
        k = foundation_stiffness * l;
        c = foundation_damping * l;
      } else {
        const int beam_dof = a == kBallast ? b : a;
        k = -foundation_stiffness * shape_integral[beam_dof];
        c = -foundation_damping * shape_integral[beam_dof];
      }
      e.K(la, lb) = k;
      e.C(la, lb) = c;
      e.M(la, lb) = m;
    }
  }
  return e;
}

}  // namespace dati::model
