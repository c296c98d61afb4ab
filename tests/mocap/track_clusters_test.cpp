// Rigid clusters: on a synthetic take of rigid bodies every body is found whole and nothing
// else; on a real walk the pelvis markers form one cluster, with the statistics a direct count
// over all frames gives.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "kinema_test/corrupt_markers.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/io/c3d.hpp"
#include "kinema/mocap/track/clusters.hpp"

namespace kinema::mocap {
namespace {

TEST(RigidClusters, OptionsAndInputAreChecked) {
  EXPECT_TRUE(RigidClusterOptions{}.validate());
  const auto bad = RigidClusterOptions{.max_spread_m = 0.0}.validate();
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("max_spread_m"), std::string::npos);
  EXPECT_FALSE((RigidClusterOptions{.min_common = 1}.validate()));
  MarkerTrajectories t = make_trajectories({"A", "B"}, 3, 100.0);
  t.positions.pop_back();
  const auto r = rigid_clusters(t);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, core::ErrorCode::kInvalidArgument);
}

// Five bodies of four markers (C<b>_<k>), each turning on its own path, and a flickering ghost
// column: five clusters of four, exactly the bodies, with their true distances.
TEST(RigidClusters, SyntheticBodiesAreFoundWhole) {
  const MarkerTrajectories bodies = test::rigid_bodies_take(5, 400, 100.0);
  std::vector<std::string> names = bodies.markers;
  names.push_back("ghost");
  MarkerTrajectories t = make_trajectories(names, 400, 100.0);
  for (std::size_t f = 0; f < 400; ++f) {
    for (std::size_t m = 0; m < bodies.markers.size(); ++m) t.at(f, m) = bodies.at(f, m);
    if (f % 50 == 0) t.at(f, 20) = bodies.at(f, 0) + math::Vec3(0.05, 0.0, 0.0);
  }
  const auto r = rigid_clusters(t);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->frames_sampled, 400U);
  ASSERT_EQ(r->clusters.size(), 5U);
  for (std::size_t b = 0; b < 5; ++b) {
    const RigidCluster& c = r->clusters[b];
    ASSERT_EQ(c.markers.size(), 4U) << b;
    ASSERT_EQ(c.pairs.size(), 6U) << b;
    for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(c.markers[k], 4 * b + k);
    for (const RigidPair& p : c.pairs) {
      const double truth = (bodies.at(0, p.a) - bodies.at(0, p.b)).norm();
      EXPECT_NEAR(p.mean_m, truth, 1e-9);
      EXPECT_LT(p.spread_m, 1e-6);
      EXPECT_EQ(p.common, 400U);
    }
  }
  // The rigid pairs are those a direct computation over every frame finds: the bodies' own
  // 5 × 6 and any two markers of different bodies whose distance happens to vary little (the
  // ghost column has too few samples to count).
  std::size_t expected = 0;
  for (std::size_t i = 0; i < 20; ++i) {
    for (std::size_t j = i + 1; j < 20; ++j) {
      double sum = 0.0, sum2 = 0.0;
      for (std::size_t f = 0; f < 400; ++f) {
        const double d = (t.at(f, i) - t.at(f, j)).norm();
        sum += d;
        sum2 += d * d;
      }
      const double mean = sum / 400.0;
      const bool rigid = std::sqrt(std::max(0.0, sum2 / 400.0 - mean * mean)) <= 0.01;
      expected += rigid ? 1 : 0;
      const bool listed = std::any_of(r->pairs.begin(), r->pairs.end(),
                                      [&](const RigidPair& p) { return p.a == i && p.b == j; });
      EXPECT_EQ(listed, rigid) << i << " " << j;
      if (i / 4 == j / 4) {
        EXPECT_TRUE(rigid);
      }
    }
  }
  EXPECT_EQ(r->pairs.size(), expected);
  EXPECT_GE(expected, 30U);
  // A stricter common-frames rule than the take holds: nothing is rigid.
  const auto none = rigid_clusters(t, {.min_common = 401});
  ASSERT_TRUE(none);
  EXPECT_TRUE(none->clusters.empty());
}

// The BTK plug-in-gait walk (16 lower-body markers): the four pelvis markers are one cluster;
// its pairs' statistics match a direct computation over every frame.
TEST(RigidClusters, PelvisOfAPlugInGaitWalk) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  auto c3d = io::read_c3d(data / "c3d/btk_pig/PiG_Motion3_FF.c3d");
  ASSERT_TRUE(c3d) << c3d.error().message;
  const auto all_markers = io::trajectories_of(*c3d);
  ASSERT_TRUE(all_markers) << all_markers.error().message;
  const MarkerTrajectories& all = *all_markers;
  std::vector<std::string> names(all.markers.begin(), all.markers.begin() + 16);
  const MarkerTrajectories t = test::select_markers(all, names);
  const auto r = rigid_clusters(t);
  ASSERT_TRUE(r) << r.error().message;
  auto index = [&](const char* name) {
    return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
  };
  std::vector<std::size_t> pelvis{index("LASI"), index("RASI"), index("LPSI"), index("RPSI")};
  std::sort(pelvis.begin(), pelvis.end());
  ASSERT_LT(pelvis.back(), names.size());
  const RigidCluster* found = nullptr;
  for (const RigidCluster& c : r->clusters)
    if (std::includes(c.markers.begin(), c.markers.end(), pelvis.begin(), pelvis.end())) found = &c;
  ASSERT_NE(found, nullptr);
  // Left and right legs never share a cluster.
  for (const RigidCluster& c : r->clusters) {
    bool left = false, right = false;
    for (const std::size_t m : c.markers) {
      if (std::find(pelvis.begin(), pelvis.end(), m) != pelvis.end()) continue;
      left = left || names[m][0] == 'L';
      right = right || names[m][0] == 'R';
    }
    EXPECT_FALSE(left && right);
  }
  for (const RigidPair& p : found->pairs) {
    double sum = 0.0, sum2 = 0.0;
    std::size_t n = 0;
    for (std::size_t f = 0; f < t.frame_count(); ++f) {
      if (!t.at(f, p.a).allFinite() || !t.at(f, p.b).allFinite()) continue;
      const double d = (t.at(f, p.a) - t.at(f, p.b)).norm();
      sum += d;
      sum2 += d * d;
      ++n;
    }
    const double mean = sum / static_cast<double>(n);
    EXPECT_EQ(p.common, n);
    EXPECT_NEAR(p.mean_m, mean, 1e-12);
    EXPECT_NEAR(p.spread_m, std::sqrt(sum2 / static_cast<double>(n) - mean * mean), 1e-9);
    EXPECT_LT(p.spread_m, 0.01);
  }
}

}  // namespace
}  // namespace kinema::mocap
