// Skeleton model: validation, layout, queries, tree edits.
#include "kinema/skeleton/skeleton.hpp"

#include <gtest/gtest.h>

#include "kinema_test/matchers.hpp"
#include "random_skeleton.hpp"

#include "kinema/skeleton/edit.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/pose.hpp"

namespace kinema::skeleton {
namespace {

JointDesc joint(std::string name, std::string parent, math::Vec3 offset,
                Articulation a = FixedJoint{}) {
  JointDesc j;
  j.name = std::move(name);
  j.parent = std::move(parent);
  j.offset.translation = offset;
  j.articulation = std::move(a);
  return j;
}

ChannelJoint zxy() {
  return ChannelJoint{{Channel::rotation(math::Vec3::UnitZ()),
                       Channel::rotation(math::Vec3::UnitX()),
                       Channel::rotation(math::Vec3::UnitY())}};
}

// A small arm given children before parents: build must lay it out depth-first.
SkeletonDesc scrambled_arm() {
  SkeletonDesc d;
  d.joints.push_back(joint("hand", "elbow", {0, -0.3, 0}, zxy()));
  d.joints.push_back(joint("elbow", "shoulder", {0, -0.3, 0}, RevoluteJoint{math::Vec3::UnitX()}));
  d.joints.push_back(joint("shoulder", "", {0, 1.5, 0}, BallJoint{}));
  d.joints.push_back(joint("tip", "hand", {0, -0.1, 0}));
  d.joints.back().is_site = true;
  d.joints.push_back(joint("other_root", "", {1, 0, 0}, PrismaticJoint{math::Vec3::UnitY()}));
  return d;
}

std::string build_error(const SkeletonDesc& d) {
  auto s = Skeleton::build(d);
  EXPECT_FALSE(s.has_value());
  return s ? std::string() : s.error().message;
}

TEST(Skeleton, BuildsDepthFirstWithLayoutAndQueries) {
  const auto s = Skeleton::build(scrambled_arm());
  ASSERT_TRUE(s.has_value()) << s.error().to_string();
  ASSERT_EQ(s->joint_count(), 5u);
  EXPECT_EQ(s->name(JointId{0}), "shoulder");
  EXPECT_EQ(s->name(JointId{1}), "elbow");
  EXPECT_EQ(s->name(JointId{2}), "hand");
  EXPECT_EQ(s->name(JointId{3}), "tip");
  EXPECT_EQ(s->name(JointId{4}), "other_root");
  EXPECT_EQ(s->parent(JointId{2}), JointId{1});
  EXPECT_FALSE(s->parent(JointId{4}).valid());
  EXPECT_EQ(s->subtree_end(JointId{0}), JointId{4});
  EXPECT_EQ(s->subtree_end(JointId{3}), JointId{4});
  EXPECT_EQ(s->roots(), (std::vector<JointId>{JointId{0}, JointId{4}}));
  EXPECT_EQ(s->children(JointId{0}), std::vector<JointId>{JointId{1}});
  EXPECT_EQ(s->depth(JointId{3}), 3);
  EXPECT_EQ(s->find("hand"), JointId{2});
  EXPECT_FALSE(s->find("nose").valid());
  // q: ball 4 + revolute 1 + channels 3 + prismatic 1; DOFs 3 + 1 + 3 + 1.
  EXPECT_EQ(s->position_count(), 9u);
  EXPECT_EQ(s->dof_count(), 8u);
  EXPECT_EQ(s->position_begin(JointId{2}), 5);
  EXPECT_EQ(s->dof_begin(JointId{2}), 4);
  EXPECT_EQ(s->joint_of_dof(5), JointId{2});
  EXPECT_EQ(s->joint_of_dof(7), JointId{4});
  EXPECT_EQ(s->dof_name(0), "shoulder/wx");
  EXPECT_EQ(s->dof_name(3), "elbow");
  EXPECT_EQ(s->dof_name(5), "hand/Xrotation");
  EXPECT_DOUBLE_EQ(s->bone_length(JointId{1}), 0.3);
  EXPECT_EQ(s->chain(JointId{3}, JointId{0}),
            (std::vector<JointId>{JointId{3}, JointId{2}, JointId{1}, JointId{0}}));
  EXPECT_EQ(s->chain(JointId{1}, JointId{3}),
            (std::vector<JointId>{JointId{1}, JointId{2}, JointId{3}}));
  EXPECT_TRUE(s->chain(JointId{3}, JointId{4}).empty());
  EXPECT_EQ(s->subtree_mask(JointId{1}), (std::vector<bool>{false, true, true, true, false}));
  EXPECT_TRUE(s->is_ancestor(JointId{0}, JointId{3}));
  EXPECT_FALSE(s->is_ancestor(JointId{3}, JointId{0}));
  // Building the built description gives the same order.
  const auto again = Skeleton::build(s->description());
  ASSERT_TRUE(again.has_value());
  for (std::size_t k = 0; k < 5; ++k)
    EXPECT_EQ(again->name(JointId{static_cast<int>(k)}), s->name(JointId{static_cast<int>(k)}));
}

TEST(Skeleton, RejectsBrokenDescriptionsSayingWhy) {
  EXPECT_EQ(build_error({}), "a skeleton needs at least one joint");
  auto d = scrambled_arm();
  d.joints[1].name = "hand";
  EXPECT_EQ(build_error(d), "two joints are called 'hand'");
  d = scrambled_arm();
  d.joints[0].name.clear();
  EXPECT_EQ(build_error(d), "joint 1 has an empty name");
  d = scrambled_arm();
  d.joints[1].parent = "torso";
  EXPECT_EQ(build_error(d), "joint 'elbow' has an unknown parent 'torso'");
  d = scrambled_arm();
  d.joints[2].parent = "hand";  // shoulder → hand → elbow → shoulder
  EXPECT_NE(build_error(d).find("cycle"), std::string::npos);
  d = scrambled_arm();
  d.joints[1].articulation = RevoluteJoint{math::Vec3(1, 1, 0)};
  EXPECT_EQ(build_error(d), "joint 'elbow' has a revolute axis that is not a unit vector");
  d = scrambled_arm();
  d.joints[1].limits = {DofLimit{0, 1}, DofLimit{0, 1}};
  EXPECT_EQ(build_error(d), "joint 'elbow' has 2 limits for 1 degrees of freedom");
  d = scrambled_arm();
  d.joints[1].limits = {DofLimit{1, 0}};
  EXPECT_NE(build_error(d).find("not an interval"), std::string::npos);
  d = scrambled_arm();
  d.joints[1].cone = ConeLimit{};
  EXPECT_EQ(build_error(d), "joint 'elbow' has a cone limit but is not a ball joint");
  d = scrambled_arm();
  d.joints[2].limits = {DofLimit{}, DofLimit{}, DofLimit{}};
  EXPECT_NE(build_error(d).find("ball and free joints"), std::string::npos);
  d = scrambled_arm();
  d.joints[3].articulation = RevoluteJoint{};
  EXPECT_EQ(build_error(d), "joint 'tip' is a site but has an articulation");
  d = scrambled_arm();
  d.joints.push_back(joint("under_tip", "tip", {0, 0, 0}));
  EXPECT_NE(build_error(d).find("sites are leaves"), std::string::npos);
  d = scrambled_arm();
  d.joints[0].offset.translation.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(build_error(d), "joint 'hand' has a non-finite offset translation");
  d = scrambled_arm();
  d.joints[0].offset.rotation = math::Quat(2, 0, 0, 0);
  EXPECT_NE(build_error(d).find("unit quaternion"), std::string::npos);
}

// World shape (every joint relative to `anchor`) of a pose.
std::map<std::string, math::RigidTransform> shape(const Skeleton& s, std::span<const double> q,
                                                  const std::string& anchor) {
  std::vector<math::RigidTransform> world(s.joint_count());
  forward_kinematics(s, q, world);
  const math::RigidTransform anchor_from_world = world[s.find(anchor).index()].inverse();
  std::map<std::string, math::RigidTransform> out;
  for (std::size_t k = 0; k < world.size(); ++k)
    out[s.name(JointId{static_cast<int>(k)})] = anchor_from_world * world[k];
  return out;
}

TEST(Skeleton, RerootKeepsTheShapeOfAnyPose) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    auto desc = test::random_skeleton(seed, {.joints = 10, .balls = false});
    // Re-rooting through a joint mixing translation and rotation channels is refused; use
    // rotations.
    for (auto& j : desc.joints) {
      if (auto* c = std::get_if<ChannelJoint>(&j.articulation))
        c->channels.erase(c->channels.begin());
    }
    const auto s = Skeleton::build(desc);
    ASSERT_TRUE(s.has_value());
    const JointId deep{static_cast<int>(s->joint_count()) - 1};
    const std::string new_root = s->name(deep);
    const auto rerooted = reroot(desc, new_root);
    ASSERT_TRUE(rerooted.has_value()) << rerooted.error().message;
    const auto r = Skeleton::build(*rerooted);
    ASSERT_TRUE(r.has_value()) << r.error().message;
    EXPECT_FALSE(r->parent(r->find(new_root)).valid());
    // Map values: path joints take the reversed values of the joint below them on the old path.
    const std::vector<double> q = test::random_pose(*s, seed);
    std::vector<double> q2(r->position_count(), 0.0);
    const auto path = s->chain(s->roots().front(), deep);
    std::map<std::string, std::vector<double>> values;
    for (std::size_t k = 0; k < s->joint_count(); ++k) {
      const JointId j{static_cast<int>(k)};
      values[s->name(j)] =
          std::vector<double>(q.begin() + s->position_begin(j),
                              q.begin() + s->position_begin(j) + s->position_count(j));
    }
    std::map<std::string, std::vector<double>> moved = values;
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
      auto v = values[s->name(path[i + 1])];
      std::reverse(v.begin(), v.end());
      moved[s->name(path[i])] = v;
    }
    moved[new_root] = values[s->name(path.front())];
    for (std::size_t k = 0; k < r->joint_count(); ++k) {
      const JointId j{static_cast<int>(k)};
      const auto& v = moved[r->name(j)];
      ASSERT_EQ(static_cast<int>(v.size()), r->position_count(j)) << r->name(j);
      std::copy(v.begin(), v.end(), q2.begin() + r->position_begin(j));
    }
    // The old root's articulation now moves the whole figure; compare shapes relative to the new
    // root.
    auto a = shape(*s, q, new_root);
    auto b = shape(*r, q2, new_root);
    for (const auto& [name, t] : a) {
      EXPECT_LT(math::translation_distance(t, b[name]), 1e-9)
          << "seed " << seed << " joint " << name;
      EXPECT_LT(math::rotation_distance(t, b[name]), 1e-9) << "seed " << seed << " joint " << name;
    }
  }
}

TEST(Skeleton, RerootRefusesWhatItCannotInvert) {
  auto d = scrambled_arm();
  EXPECT_TRUE(reroot(d, "hand").has_value());  // the shoulder's ball moves to the new root
  d.joints[1].articulation = BallJoint{};      // but a ball on the reversed path cannot be undone
  auto r = reroot(d, "hand");
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, core::ErrorCode::kUnsupported);
  d = scrambled_arm();
  EXPECT_FALSE(reroot(d, "tip").has_value());
  EXPECT_FALSE(reroot(d, "nose").has_value());
  // A root re-rooted at itself is unchanged.
  auto same = reroot(d, "other_root");
  ASSERT_TRUE(same.has_value());
}

TEST(Skeleton, ExtractSubtreeKeepsRestPlacement) {
  const auto desc = test::random_skeleton(7, {.joints = 14, .before_offset = false});
  const auto s = Skeleton::build(desc);
  ASSERT_TRUE(s.has_value());
  const JointId top = s->children(JointId{0}).front();
  const auto sub = extract_subtree(desc, s->name(top));
  ASSERT_TRUE(sub.has_value()) << sub.error().message;
  const auto t = Skeleton::build(*sub);
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->joint_count(), static_cast<std::size_t>(s->subtree_end(top).value() - top.value()));
  std::vector<math::RigidTransform> w1(s->joint_count()), w2(t->joint_count());
  forward_kinematics(*s, rest_pose(*s), w1);
  forward_kinematics(*t, rest_pose(*t), w2);
  for (std::size_t k = 0; k < t->joint_count(); ++k) {
    const auto& name = t->name(JointId{static_cast<int>(k)});
    EXPECT_LT(math::translation_distance(w1[s->find(name).index()], w2[k]), 1e-12) << name;
    EXPECT_LT(math::rotation_distance(w1[s->find(name).index()], w2[k]), 1e-12) << name;
  }
  EXPECT_FALSE(extract_subtree(desc, "nose").has_value());
}

}  // namespace
}  // namespace kinema::skeleton
