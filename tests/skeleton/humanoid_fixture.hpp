#pragma once
// Figures for the humanoid tests: a skeleton description with one position per joint (metres or
// file units), built into a Skeleton on demand, and the variants the tests make of it (joints
// renamed, listed in another order, namespaced, mirrored, scaled, turned).
#include <algorithm>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "kinema/math/rigid_transform.hpp"
#include "kinema/skeleton/humanoid.hpp"
#include "kinema/skeleton/motion.hpp"
#include "kinema/skeleton/skeleton.hpp"

namespace kinema::test {

struct Figure {
  skeleton::SkeletonDesc desc;
  std::map<std::string, math::Vec3> at;  // joint name → position

  [[nodiscard]] skeleton::Skeleton build() const { return *skeleton::Skeleton::build(desc); }
  [[nodiscard]] std::vector<math::Vec3> positions(const skeleton::Skeleton& sk) const {
    std::vector<math::Vec3> p(sk.joint_count());
    for (std::size_t j = 0; j < p.size(); ++j)
      p[j] = at.at(sk.name(skeleton::JointId(static_cast<int>(j))));
    return p;
  }
};

// A motion's figure at its first frame.
inline Figure figure_of(const skeleton::Motion& motion) {
  Figure f{.desc = motion.skeleton.description(), .at = {}};
  const auto p = skeleton::joint_positions(motion.skeleton, motion.frame(0));
  for (std::size_t j = 0; j < p.size(); ++j)
    f.at[motion.skeleton.name(skeleton::JointId(static_cast<int>(j)))] = p[j];
  return f;
}

// Every joint renamed by `rename` (parents follow).
inline Figure renamed(const Figure& f,
                      const std::function<std::string(const std::string&)>& rename) {
  Figure out;
  for (skeleton::JointDesc j : f.desc.joints) {
    out.at[rename(j.name)] = f.at.at(j.name);
    j.name = rename(j.name);
    if (!j.parent.empty()) j.parent = rename(j.parent);
    out.desc.joints.push_back(j);
  }
  return out;
}

// The joints listed in a random order (so every joint's children come in another order).
inline Figure shuffled(Figure f, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::shuffle(f.desc.joints.begin(), f.desc.joints.end(), rng);
  return f;
}

// Every position mapped by `map` (a mirror, a unit change, a turn).
inline Figure moved(Figure f, const std::function<math::Vec3(const math::Vec3&)>& map) {
  for (auto& [name, p] : f.at) p = map(p);
  return f;
}

// One joint of a hand-made figure: its name, its parent's, its position; a site when `site`.
struct Placed {
  std::string name;
  std::string parent;
  math::Vec3 at;
  bool site = false;
};

inline Figure figure_from(const std::vector<Placed>& joints) {
  Figure f;
  for (const Placed& j : joints) {
    skeleton::JointDesc d{.name = j.name, .parent = j.parent};
    d.offset.translation = j.parent.empty() ? j.at : math::Vec3(j.at - f.at.at(j.parent));
    d.is_site = j.site;
    if (!j.site) d.articulation = skeleton::BallJoint{};
    f.desc.joints.push_back(d);
    f.at[j.name] = j.at;
  }
  return f;
}

// A standing adult in metres, Y up, facing +Z (its left at +x), in a naming scheme: `name(role)`
// gives each role's joint name, or "" for a joint the scheme lacks (its children hang from the
// joint above). `extra` joints are added after (twist bones, eyes).
inline Figure standing_figure(const std::function<std::string(skeleton::HumanoidRole)>& name,
                              const std::vector<Placed>& extra = {}) {
  using R = skeleton::HumanoidRole;
  using math::Vec3;
  std::vector<Placed> joints;
  std::map<R, std::string> placed;
  const auto add = [&](R role, R parent, Vec3 at, bool site = false) {
    std::string n = name(role);
    std::string p = placed.count(parent) ? placed[parent] : std::string();
    if (n.empty()) {
      placed[role] = p;
      return;
    }
    joints.push_back({n, role == parent ? std::string() : p, at, site});
    placed[role] = n;
  };
  add(R::kPelvis, R::kPelvis, Vec3(0, 1.0, 0));
  add(R::kSpine, R::kPelvis, Vec3(0, 1.12, -0.01));
  add(R::kChest, R::kSpine, Vec3(0, 1.32, 0));
  add(R::kNeck, R::kChest, Vec3(0, 1.5, 0));
  add(R::kHead, R::kNeck, Vec3(0, 1.6, 0.01));
  add(R::kHeadTop, R::kHead, Vec3(0, 1.78, 0.01), true);
  for (double s : {1.0, -1.0}) {
    const bool left = s > 0;
    const auto r = [&](R l, R rr) { return left ? l : rr; };
    add(r(R::kLeftClavicle, R::kRightClavicle), R::kChest, Vec3(s * 0.03, 1.45, 0.02));
    add(r(R::kLeftShoulder, R::kRightShoulder), r(R::kLeftClavicle, R::kRightClavicle),
        Vec3(s * 0.19, 1.45, 0));
    add(r(R::kLeftElbow, R::kRightElbow), r(R::kLeftShoulder, R::kRightShoulder),
        Vec3(s * 0.47, 1.45, 0));
    add(r(R::kLeftWrist, R::kRightWrist), r(R::kLeftElbow, R::kRightElbow),
        Vec3(s * 0.72, 1.45, 0));
    add(r(R::kLeftFinger, R::kRightFinger), r(R::kLeftWrist, R::kRightWrist),
        Vec3(s * 0.81, 1.45, 0));
    const std::string hand = placed[r(R::kLeftFinger, R::kRightFinger)];
    joints.push_back({hand + "_End", hand, Vec3(s * 0.88, 1.45, 0), true});
    add(r(R::kLeftHip, R::kRightHip), R::kPelvis, Vec3(s * 0.09, 0.93, 0));
    add(r(R::kLeftKnee, R::kRightKnee), r(R::kLeftHip, R::kRightHip), Vec3(s * 0.1, 0.5, 0.01));
    add(r(R::kLeftAnkle, R::kRightAnkle), r(R::kLeftKnee, R::kRightKnee), Vec3(s * 0.1, 0.08, 0));
    add(r(R::kLeftToe, R::kRightToe), r(R::kLeftAnkle, R::kRightAnkle), Vec3(s * 0.11, 0.02, 0.14));
    const std::string foot = placed[r(R::kLeftToe, R::kRightToe)];
    joints.push_back({foot + "_End", foot, Vec3(s * 0.11, 0.02, 0.2), true});
  }
  for (const Placed& e : extra) joints.push_back(e);
  return figure_from(joints);
}

}  // namespace kinema::test
