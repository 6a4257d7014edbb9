// The DOF numbering along the track, its descriptions, and the element stream's order and front.

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "model/dof_map.hpp"
#include "model/track.hpp"

namespace dati::model {
namespace {

TEST(DofMap, NumbersEveryDofOnceAlongTheTrack) {
  for (const int per_bay : {1, 2, 3}) {
    const std::int64_t sleepers = 7;
    const DofMap map(sleepers, per_bay);
    // Per support: w, theta, z_s, z_b, then 2 per interior rail node of the bay after it.
    EXPECT_EQ(map.size(), (sleepers - 1) * (4 + 2 * (per_bay - 1)) + 4);
    EXPECT_EQ(map.rail_nodes(), (sleepers - 1) * per_bay + 1);
    std::vector<DofIndex> seen;
    DofIndex previous = -1;
    for (std::int64_t i = 0; i < sleepers; ++i) {
      const std::int64_t node = map.rail_node_of_sleeper(i);
      EXPECT_EQ(node, i * per_bay);
      // Along the track: each DOF follows the previous one.
      for (const DofIndex d :
           {map.rail_deflection(node), map.rail_rotation(node), map.sleeper(i), map.ballast(i)}) {
        EXPECT_EQ(d, previous + 1) << "sleeper " << i;
        previous = d;
        seen.push_back(d);
      }
      EXPECT_EQ(map.sleeper_dof(i, 0), map.sleeper(i));
      if (i + 1 < sleepers) {
        for (int k = 1; k < per_bay; ++k) {
          for (const DofIndex d : {map.rail_deflection(node + k), map.rail_rotation(node + k)}) {
            EXPECT_EQ(d, previous + 1);
            previous = d;
            seen.push_back(d);
          }
        }
      }
    }
    EXPECT_EQ(previous, map.size() - 1);
    std::sort(seen.begin(), seen.end());
    EXPECT_EQ(std::adjacent_find(seen.begin(), seen.end()), seen.end()) << "no DOF twice";
    EXPECT_EQ(static_cast<DofIndex>(seen.size()), map.size());
  }
  EXPECT_THROW(DofMap(1, 2), std::invalid_argument);
  EXPECT_THROW(DofMap(5, 0), std::invalid_argument);
}

TEST(DofMap, DescribesDofsForMessages) {
  const DofMap map(100, 2);
  EXPECT_EQ(map.describe(map.rail_deflection(3), 0.55), "rail node 3 deflection (x = 0.825 m)");
  EXPECT_EQ(map.describe(map.rail_rotation(3), 0.55), "rail node 3 rotation (x = 0.825 m)");
  EXPECT_EQ(map.describe(map.rail_deflection(4), 0.55), "rail node 4 deflection (x = 1.1 m)");
  EXPECT_EQ(map.describe(map.rail_rotation(0), 0.55), "rail node 0 rotation (x = 0 m)");
  EXPECT_EQ(map.describe(map.sleeper(7), 0.55), "sleeper 7");
  EXPECT_EQ(map.describe(map.ballast(2), 0.55), "ballast 2");
  EXPECT_EQ(map.describe(map.ballast(99), 0.55), "ballast 99");
  EXPECT_EQ(map.describe(map.size(), 0.55), "DOF 598 (outside the track's 598 DOFs)");
  EXPECT_EQ(map.describe(-1, 0.55), "DOF -1 (outside the track's 598 DOFs)");
  const DofMap flexible(10, 1, 3);
  EXPECT_EQ(flexible.describe(flexible.sleeper_dof(4, 2), 0.6), "sleeper 4 DOF 2");
  EXPECT_EQ(flexible.describe(flexible.ballast(4), 0.6), "ballast 4");
  EXPECT_EQ(flexible.describe(flexible.rail_deflection(5), 0.6), "rail node 5 deflection (x = 3 m)");
  // Every DOF has a description that names what it is (no fall-back text inside the track).
  for (DofIndex d = 0; d < map.size(); ++d)
    EXPECT_EQ(map.describe(d, 0.55).find("DOF"), std::string::npos) << d;
}

/// Scans the stream: first and last appearance of every DOF, and the front (DOFs that have appeared
/// and not yet made their last appearance, including those of the element being assembled).
struct StreamScan {
  std::vector<std::int64_t> first, last;
  std::int64_t elements = 0;
  std::int64_t max_front = 0;
  std::map<ElementKind, std::int64_t> kinds;
};

StreamScan scan(const Track& track) {
  StreamScan s;
  const auto n = static_cast<std::size_t>(track.dofs().size());
  s.first.assign(n, -1);
  s.last.assign(n, -1);
  track.for_each_element([&](const ElementView& view) {
    EXPECT_EQ(view.size, track.prototype(view.prototype).size);
    EXPECT_EQ(view.kind, track.prototype(view.prototype).kind);
    for (int k = 0; k < view.size; ++k) {
      const auto d = static_cast<std::size_t>(view.dofs[static_cast<std::size_t>(k)]);
      if (s.first[d] < 0) s.first[d] = s.elements;
      s.last[d] = s.elements;
    }
    ++s.kinds[view.kind];
    ++s.elements;
  });
  // Front at element e: DOFs with first <= e <= last.
  std::vector<std::int64_t> delta(static_cast<std::size_t>(s.elements) + 1, 0);
  for (std::size_t d = 0; d < n; ++d) {
    ++delta[static_cast<std::size_t>(s.first[d])];
    --delta[static_cast<std::size_t>(s.last[d]) + 1];
  }
  std::int64_t front = 0;
  for (std::int64_t e = 0; e < s.elements; ++e) {
    front += delta[static_cast<std::size_t>(e)];
    s.max_front = std::max(s.max_front, front);
  }
  return s;
}

TEST(ElementStream, CoversEveryDofInTrackOrderWithANarrowFront) {
  for (const TrackEnds ends : {TrackEnds::SemiInfinite, TrackEnds::Clamped, TrackEnds::Free}) {
    for (const double shear : {0.0, 78.4e6}) {
      for (const int per_bay : {1, 2, 4}) {
        Config config;  // the default track: 100 sleepers
        config.track.ends = ends;
        config.track.elements_per_bay = per_bay;
        config.ballast.shear_stiffness = shear;
        const Track track(config);
        const StreamScan s = scan(track);
        EXPECT_EQ(s.elements, track.element_count());
        const std::int64_t sleepers = config.track.sleepers;
        EXPECT_EQ(s.kinds.at(ElementKind::Support), sleepers);
        EXPECT_EQ(s.kinds.at(ElementKind::RailBeam), (sleepers - 1) * per_bay);
        EXPECT_EQ(s.kinds.count(ElementKind::BallastShear) ? s.kinds.at(ElementKind::BallastShear) : 0,
                  shear > 0.0 ? sleepers - 1 : 0);
        EXPECT_EQ(s.kinds.count(ElementKind::SemiInfiniteEnd) ? s.kinds.at(ElementKind::SemiInfiniteEnd) : 0,
                  ends == TrackEnds::Free ? 0 : 2);
        // Every DOF is in some element; first appearances strictly increase with the DOF index.
        for (std::size_t d = 0; d < s.first.size(); ++d) {
          ASSERT_GE(s.first[d], 0) << track.dofs().describe(static_cast<DofIndex>(d),
                                                            track.sleeper_spacing());
          // Free ends (no end element): rail node 0's rotation first appears in the first rail
          // element, after sleeper 0's support element.
          const bool free_start = ends == TrackEnds::Free && d <= 3;
          if (d > 0 && !free_start) {
            EXPECT_LE(s.first[d - 1], s.first[d]) << d;
          }
        }
        // Last appearances increase too, except the two documented cases: a sleeper's z_s closes in
        // its support element, before the rail node above it closes in the bay's first rail element;
        // with ballast shear, z_b closes in the link to the next ballast mass, after the bay's rail.
        const DofIndex stride = 4 + 2 * (per_bay - 1);
        for (std::size_t d = 1; d < s.last.size(); ++d) {
          if (s.last[d - 1] <= s.last[d]) continue;
          const auto dof = static_cast<DofIndex>(d);
          const bool sleeper_before_rail = dof == track.dofs().sleeper(dof / stride);
          const bool ballast_after_bay = shear > 0.0 && dof - 1 == track.dofs().ballast((dof - 1) / stride);
          // Free ends: the last rail node's rotation closes in the last rail element, before the
          // last support element closes its deflection.
          const bool free_end =
              ends == TrackEnds::Free && dof == track.dofs().rail_rotation(track.dofs().rail_nodes() - 1);
          EXPECT_TRUE(sleeper_before_rail || ballast_after_bay || free_end)
              << track.dofs().describe(dof, track.sleeper_spacing());
        }
        // The bound for the default track: at most 10 DOFs in the front. Measured: 4 (5 with
        // ballast shear) whatever the elements per bay and the ends.
        EXPECT_LE(s.max_front, 10) << "ends " << static_cast<int>(ends) << ", shear " << shear << ", "
                                   << per_bay << " per bay";
        EXPECT_EQ(s.max_front, shear > 0.0 ? 5 : 4);
      }
    }
  }
}

// The flexible sleeper (sleeper.model = beam, n elements per half sleeper: 2n + 1 sleeper DOFs):
// the stream still covers every DOF in track order, and the front grows with the sleeper, but not
// with n: the sleeper's elements come end to centre after the support element, so a sleeper node's
// DOFs close as soon as the next element has passed. The front holds the rail node (w, theta), the
// rail seat's w (open from the support element to the last sleeper element at the seat), z_b (open
// to the last sleeper element, or to the shear link) and the element being assembled: 2 + 1 + 1 + 4
// = 8 at the first sleeper element when the rail seat is not one of its nodes, 7 when it is (n = 3:
// the rail seat is node 1). Measured max front for n = 3 / 6 / 12 and 1, 2, 4 rail elements per bay:
// 7 / 8 / 8 (8 / 9 / 9 with ballast shear); the rigid sleeper's is 4 (5).
TEST(ElementStream, FlexibleSleeperCoversEveryDofAndTheFrontGrowsByThreeOrFour) {
  for (const int sleeper_elements : {3, 6, 12}) {
    for (const double shear : {0.0, 78.4e6}) {
      for (const int per_bay : {1, 2, 4}) {
        Config config;
        config.track.sleepers = 30;
        config.track.elements_per_bay = per_bay;
        config.ballast.shear_stiffness = shear;
        config.sleeper.model = SleeperModel::Beam;
        config.sleeper.elements = sleeper_elements;
        const Track track(config);
        const int sleeper_dofs = 2 * sleeper_elements + 1;
        ASSERT_EQ(track.dofs().sleeper_dofs(), sleeper_dofs);
        const DofIndex support = 2 + sleeper_dofs + 1;
        EXPECT_EQ(track.dofs().size(), 29 * (support + 2 * (per_bay - 1)) + support);
        const StreamScan s = scan(track);
        EXPECT_EQ(s.elements, track.element_count());
        EXPECT_EQ(s.kinds.at(ElementKind::SleeperBeam), 30 * sleeper_elements);
        for (std::size_t d = 0; d < s.first.size(); ++d) {
          ASSERT_GE(s.first[d], 0) << track.dofs().describe(static_cast<DofIndex>(d),
                                                            track.sleeper_spacing());
        }
        const std::int64_t expected = (sleeper_elements == 3 ? 7 : 8) + (shear > 0.0 ? 1 : 0);
        EXPECT_EQ(s.max_front, expected)
            << "n = " << sleeper_elements << ", shear " << shear << ", " << per_bay << " per bay";
      }
    }
  }
  Config config;
  config.sleeper.model = SleeperModel::Beam;
  const Track track(config);
  EXPECT_EQ(track.dofs().describe(track.dofs().sleeper(4), 0.55),
            "sleeper 4 rail seat deflection (y = 0.5 m)");
  EXPECT_EQ(track.dofs().describe(track.dofs().sleeper_dof(4, 1), 0.55),
            "sleeper 4 node 0 deflection (y = 0 m)");
  EXPECT_EQ(track.dofs().describe(track.dofs().sleeper_dof(4, 2), 0.55),
            "sleeper 4 node 0 rotation (y = 0 m)");
  EXPECT_EQ(track.dofs().describe(track.dofs().ballast(4), 0.55), "ballast 4");
  for (DofIndex d = 0; d < track.dofs().size(); ++d) {
    EXPECT_EQ(track.dofs().describe(d, 0.55).find("DOF"), std::string::npos) << d;
  }
  EXPECT_THROW(DofMap(5, 1, 3, {"a", "b"}), std::invalid_argument);
}

TEST(ElementStream, DefectsKeepTheStreamOrderAndTheFront) {
  Config config;
  config.track.sleepers = 30;
  TrackDefectParams fastening;
  fastening.type = TrackDefectType::Fastening;
  fastening.sleeper = 10;
  fastening.stiffness_factor = 0.0;
  TrackDefectParams ballast;
  ballast.type = TrackDefectType::Ballast;
  ballast.start = 5.0;
  ballast.end = 8.0;
  ballast.stiffness_factor = 0.5;
  TrackDefectParams hanging;
  hanging.type = TrackDefectType::HangingSleeper;
  hanging.sleeper = 20;
  hanging.gap = 1e-3;
  TrackDefectParams joint;
  joint.type = TrackDefectType::RailJoint;
  joint.x = 12.1;
  joint.bending_factor = 0.3;
  config.defects = {fastening, ballast, hanging, joint};
  Config intact_config = config;
  intact_config.defects.clear();
  const Track intact(intact_config);
  const Track track(config);
  std::vector<ElementKind> kinds_intact, kinds;
  intact.for_each_element([&](const ElementView& v) { kinds_intact.push_back(v.kind); });
  track.for_each_element([&](const ElementView& v) { kinds.push_back(v.kind); });
  EXPECT_EQ(kinds, kinds_intact);
  const StreamScan s = scan(track);
  EXPECT_EQ(s.max_front, 4);
  // Three new support variants (fastening, ballast stretch, hanging) and one joint rail prototype.
  EXPECT_EQ(track.prototypes().size(), intact.prototypes().size() + 4);
}

TEST(ElementStream, ViewsNameTheRightDofs) {
  Config config;
  config.track.sleepers = 4;
  config.ballast.shear_stiffness = 1e6;
  const Track track(config);
  const DofMap& map = track.dofs();
  std::vector<std::string> order;
  track.for_each_element([&](const ElementView& view) {
    switch (view.kind) {
      case ElementKind::SemiInfiniteEnd: {
        const std::int64_t node = view.index == 0 ? 0 : map.rail_nodes() - 1;
        EXPECT_EQ(view.dofs[0], map.rail_deflection(node));
        EXPECT_EQ(view.dofs[1], map.rail_rotation(node));
        order.push_back("end" + std::to_string(view.index));
        break;
      }
      case ElementKind::Support:
        EXPECT_EQ(view.dofs[0], map.rail_deflection(map.rail_node_of_sleeper(view.index)));
        EXPECT_EQ(view.dofs[1], map.sleeper(view.index));
        EXPECT_EQ(view.dofs[2], map.ballast(view.index));
        order.push_back("support" + std::to_string(view.index));
        break;
      case ElementKind::BallastShear:
        order.push_back("shear" + std::to_string(view.index));
        break;
      case ElementKind::RailBeam:
        EXPECT_EQ(view.dofs[0], map.rail_deflection(view.index));
        EXPECT_EQ(view.dofs[3], map.rail_rotation(view.index + 1));
        order.push_back("rail" + std::to_string(view.index));
        break;
      default:
        ADD_FAILURE() << "unexpected element kind";
    }
  });
  const std::vector<std::string> expected = {"end0",   "support0", "rail0",    "rail1",    "support1",
                                             "shear0", "rail2",    "rail3",    "support2", "shear1",
                                             "rail4",  "rail5",    "support3", "shear2",   "end1"};
  EXPECT_EQ(order, expected);
}

}  // namespace
}  // namespace dati::model
