// The studio's marker sets are written against humanoid roles: they place on every humanoid BVH of
// ../shared/data whatever its naming scheme (and on the bundled CMU walk renamed to nonsense,
// namespaced, in other units), and the studio films each; a marker riding a role the skeleton lacks
// is refused, naming both.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "kinema_test/paths.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/io/bvh.hpp"
#include "kinema/mocap/studio/rig_layout.hpp"
#include "kinema/mocap/studio/simulate.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/humanoid.hpp"
#include "kinema/skeleton/marker_set.hpp"

namespace kinema::mocap {
namespace {

using math::Vec3;

const std::string kWalk = kinema::test::source_dir().string() + "/examples/motions/cmu_walk.bvh";

// Films frames [0, 4) of `file` with the full set on an 8-camera ring and checks the take: every
// marker on the body (off every joint, within 30 cm of one) and most views visible, some hidden.
void expect_films(const skeleton::Motion& motion, const std::string& what) {
  auto frames = select_frames(motion, 0, std::min<std::size_t>(4, motion.frame_count));
  ASSERT_TRUE(frames) << what;
  auto staged = stage_motion(*frames);
  ASSERT_TRUE(staged) << what << ": " << staged.error().to_string();
  auto placed = skeleton::place_markers(*skeleton::builtin_marker_set("full"), staged->motion);
  ASSERT_TRUE(placed) << what << ": " << placed.error().to_string();
  ASSERT_EQ(placed->markers.size(), 43u) << what;
  static const auto rig = ring_rig({.cameras = 8}, {}, 3);
  ASSERT_TRUE(rig);
  auto take = simulate_take(staged->motion, *placed, *rig, {.seed = 5});
  ASSERT_TRUE(take) << what << ": " << take.error().to_string();
  const skeleton::Skeleton& sk = staged->motion.skeleton;
  std::vector<math::RigidTransform> world(sk.joint_count());
  double visible = 0.0, total = 0.0;
  for (std::size_t f = 0; f < take->frame_count; ++f) {
    skeleton::forward_kinematics(sk, staged->motion.frame(f), world);
    for (std::size_t m = 0; m < take->marker_names.size(); ++m) {
      double nearest = 1e9;
      for (const auto& w : world)
        nearest = std::min(nearest, (w.translation - take->marker(f, m)).norm());
      EXPECT_GT(nearest, 0.005) << what << ": " << take->marker_names[m] << " on a joint";
      EXPECT_LT(nearest, 0.3) << what << ": " << take->marker_names[m] << " off the body";
      for (std::size_t c = 0; c < rig->size(); ++c) {
        total += 1.0;
        visible += take->view(f, c, m).visibility == Visibility::kVisible;
      }
    }
  }
  EXPECT_GT(visible / total, 0.4) << what;
  EXPECT_LT(visible / total, 0.97) << what << ": the body hides nothing";
}

TEST(StudioRoles, FilmsEveryHumanoidOfTheSharedData) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  int filmed = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(data / "bvh")) {
    if (entry.path().extension() != ".bvh") continue;
    // Bandai Namco's six channels on every joint replace the offsets (as Blender reads them).
    const bool bandai = entry.path().string().find("bandai_namco") != std::string::npos;
    auto motion = io::read_bvh(
        entry.path(), {.position_channels = bandai ? io::BvhPositionChannels::kReplaceOffset
                                                   : io::BvhPositionChannels::kAddToOffset});
    ASSERT_TRUE(motion) << motion.error().to_string();
    expect_films(*motion, entry.path().filename().string());
    ++filmed;
  }
  EXPECT_EQ(filmed, 20);
}

// The bundled walk with its joints renamed by `rename` (same layout, same pose vector).
skeleton::Motion renamed(skeleton::Motion motion,
                         const std::function<std::string(const std::string&)>& rename) {
  skeleton::SkeletonDesc desc = motion.skeleton.description();
  for (auto& j : desc.joints) {
    j.name = rename(j.name);
    if (!j.parent.empty()) j.parent = rename(j.parent);
  }
  auto built = skeleton::Skeleton::build(desc);
  EXPECT_TRUE(built) << built.error().to_string();
  motion.skeleton = *built;
  return motion;
}

TEST(StudioRoles, FilmsTheWalkRenamedNamespacedAndInOtherUnits) {
  auto motion = io::read_bvh(kWalk);
  ASSERT_TRUE(motion);
  expect_films(renamed(*motion,
                       [](const std::string& n) {
                         return "bone" + std::to_string(std::hash<std::string>{}(n) % 100000);
                       }),
               "cmu_walk, renamed to nonsense");
  expect_films(renamed(*motion, [](const std::string& n) { return "mixamorig:" + n; }),
               "cmu_walk, namespaced");
  // The CMU unit is 0.056444 m: the same walk in centimetres, millimetres and inches.
  for (const auto& [unit, metres] : std::vector<std::pair<std::string, double>>{
           {"cm", 0.01}, {"mm", 0.001}, {"inches", 0.0254}}) {
    auto scaled = skeleton::scale_lengths(*motion, 0.056444 / metres);
    ASSERT_TRUE(scaled);
    expect_films(*scaled, "cmu_walk in " + unit);
  }
}

TEST(StudioRoles, AMarkerOnAnAbsentRoleIsRefusedNamingBoth) {
  auto motion = io::read_bvh(kWalk);
  ASSERT_TRUE(motion);
  auto staged = stage_motion(*motion);
  ASSERT_TRUE(staged);
  using R = skeleton::HumanoidRole;
  auto refused = skeleton::place_markers(*skeleton::builtin_marker_set("full"), staged->motion,
                                         {.roles = {{R::kLeftFinger, std::nullopt}}});
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("marker LFIN"), std::string::npos)
      << refused.error().message;
  EXPECT_NE(refused.error().message.find("left_finger"), std::string::npos);
  // The minimal set needs no finger: it places.
  EXPECT_TRUE(skeleton::place_markers(*skeleton::builtin_marker_set("minimal"), staged->motion,
                                      {.roles = {{R::kLeftFinger, std::nullopt}}}));
}

}  // namespace
}  // namespace kinema::mocap
