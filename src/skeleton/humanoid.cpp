// The humanoid role map (skeleton/humanoid.hpp): names and structure combined, then overrides.
#include "kinema/skeleton/humanoid.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <limits>

#include "humanoid_detail.hpp"

#include "kinema/core/enum_names.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/pose.hpp"

namespace kinema::skeleton {
namespace {

using detail::NameReading;
using detail::Part;
using detail::Side;
using math::Vec3;

constexpr std::array<HumanoidRole, kHumanoidRoleCount> kRoles = {
    HumanoidRole::kPelvis,        HumanoidRole::kSpine,         HumanoidRole::kChest,
    HumanoidRole::kNeck,          HumanoidRole::kHead,          HumanoidRole::kHeadTop,
    HumanoidRole::kLeftClavicle,  HumanoidRole::kLeftShoulder,  HumanoidRole::kLeftElbow,
    HumanoidRole::kLeftWrist,     HumanoidRole::kLeftFinger,    HumanoidRole::kLeftHip,
    HumanoidRole::kLeftKnee,      HumanoidRole::kLeftAnkle,     HumanoidRole::kLeftToe,
    HumanoidRole::kRightClavicle, HumanoidRole::kRightShoulder, HumanoidRole::kRightElbow,
    HumanoidRole::kRightWrist,    HumanoidRole::kRightFinger,   HumanoidRole::kRightHip,
    HumanoidRole::kRightKnee,     HumanoidRole::kRightAnkle,    HumanoidRole::kRightToe};

constexpr std::array<RoleSource, 4> kSources = {RoleSource::kName, RoleSource::kStructure,
                                                RoleSource::kOverride, RoleSource::kAbsent};

JointId id(int j) { return JointId(static_cast<JointId::rep_type>(j)); }

// What a site's name says comes from its parent: the end above a head is its top, beyond a hand
// a finger, beyond a foot a toe.
std::vector<NameReading> read_names(const Skeleton& sk) {
  std::vector<NameReading> names(sk.joint_count());
  for (std::size_t j = 0; j < sk.joint_count(); ++j) {
    const JointId joint = id(static_cast<int>(j));
    if (!sk.joint(joint).is_site) {
      names[j] = detail::read_name(sk.name(joint));
      continue;
    }
    const JointId parent = sk.parent(joint);
    if (!parent.valid()) continue;
    const NameReading& p = names[parent.index()];
    NameReading& r = names[j];
    r.side = p.side;
    const auto set = [&](Part part) { r.strength[static_cast<std::size_t>(part)] = 1; };
    if (p.of(Part::kHead) > 0) set(Part::kHeadTop);
    if (p.of(Part::kWrist) > 0) set(Part::kFinger);
    if (p.of(Part::kAnkle) > 0) set(Part::kToe);
  }
  return names;
}

// The structural region a role's joint must lie in (0 trunk, 1/2 left/right leg, 3/4 arms).
std::uint8_t region_of(HumanoidRole role) {
  const Part part = detail::part_of(role);
  const Side side = detail::side_of(role);
  if (side == Side::kNone) return 0;
  const bool leg =
      part == Part::kHip || part == Part::kKnee || part == Part::kAnkle || part == Part::kToe;
  const int base = leg ? 1 : 3;
  return static_cast<std::uint8_t>(base + (side == Side::kRight ? 1 : 0));
}

// The joint the names give for a role: the structural joint when its name agrees, else the
// clearest name (nearest the structural joint, else nearest the root). A spine named at the
// pelvis's own place (CMU's LowerBack, an offset bone) is passed over, as structure does.
int choose(HumanoidRole role, int structural, const detail::StructuralMap& s,
           std::span<const NameReading> names, std::span<const Vec3> p, const Skeleton& sk,
           double eps) {
  const Part part = detail::part_of(role);
  const Side side = detail::side_of(role);
  const int pelvis = s.joints[static_cast<std::size_t>(HumanoidRole::kPelvis)];
  int best = -1;
  for (std::size_t j = 0; j < names.size(); ++j) {
    if (names[j].side != side || names[j].of(part) == 0) continue;
    if (s.limbs_found && s.region[j] != region_of(role)) continue;
    if (role == HumanoidRole::kSpine && pelvis >= 0 && (p[j] - p[pelvis]).norm() <= eps) continue;
    // A site speaks only through its parent's name ("the end beyond a hand"): a hint that gives
    // way to a joint structure found (SMPL's L_Hand ends the arm; its site is no finger).
    if (structural >= 0 && static_cast<int>(j) != structural &&
        sk.joint(id(static_cast<int>(j))).is_site)
      continue;
    if (static_cast<int>(j) == structural) return structural;
    if (best < 0) {
      best = static_cast<int>(j);
      continue;
    }
    const int a = names[j].of(part), b = names[best].of(part);
    if (a != b) {
      if (a > b) best = static_cast<int>(j);
      continue;
    }
    const bool nearer = structural >= 0
                            ? (p[j] - p[structural]).norm() < (p[best] - p[structural]).norm()
                            : sk.depth(id(static_cast<int>(j))) < sk.depth(id(best));
    if (nearer) best = static_cast<int>(j);
  }
  return best;
}

}  // namespace

std::span<const HumanoidRole> humanoid_roles() noexcept { return kRoles; }

std::string_view to_string(HumanoidRole role) noexcept {
  static constexpr std::array<std::string_view, kHumanoidRoleCount> names = {
      "pelvis",         "spine",          "chest",         "neck",        "head",
      "head_top",       "left_clavicle",  "left_shoulder", "left_elbow",  "left_wrist",
      "left_finger",    "left_hip",       "left_knee",     "left_ankle",  "left_toe",
      "right_clavicle", "right_shoulder", "right_elbow",   "right_wrist", "right_finger",
      "right_hip",      "right_knee",     "right_ankle",   "right_toe"};
  return names[static_cast<std::size_t>(role)];
}

core::Result<HumanoidRole> parse_humanoid_role(std::string_view name) {
  return core::parse_enum(name, kRoles, "joint role");
}

bool is_required(HumanoidRole role) noexcept {
  switch (detail::part_of(role)) {
    case Part::kPelvis:
    case Part::kHead:
    case Part::kHip:
    case Part::kKnee:
    case Part::kAnkle:
    case Part::kShoulder:
    case Part::kElbow:
    case Part::kWrist:
      return true;
    default:
      return false;
  }
}

std::string_view to_string(RoleSource source) noexcept {
  switch (source) {
    case RoleSource::kName:
      return "name";
    case RoleSource::kStructure:
      return "structure";
    case RoleSource::kOverride:
      return "override";
    case RoleSource::kAbsent:
      break;
  }
  return "absent";
}

core::Result<RoleSource> parse_role_source(std::string_view name) {
  return core::parse_enum(name, kSources, "role source");
}

std::optional<HumanoidRole> HumanoidMap::role_of(JointId joint) const {
  for (HumanoidRole r : kRoles)
    if (joints[static_cast<std::size_t>(r)] == joint) return r;
  return std::nullopt;
}

core::Result<HumanoidMap> map_humanoid(const Skeleton& skeleton,
                                       std::span<const Vec3> joint_positions,
                                       const RoleOverrides& overrides) {
  if (joint_positions.size() != skeleton.joint_count())
    return core::invalid_argument(fmt::format("{} joint positions for a skeleton of {} joints",
                                              joint_positions.size(), skeleton.joint_count()));
  double extent = 0.0;
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Vec3& x : joint_positions) {
    if (!x.allFinite()) return core::invalid_argument("a joint position is not finite");
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  if (!joint_positions.empty()) extent = (hi - lo).norm();
  if (!(extent > 0.0))
    return core::invalid_argument(
        "every joint is at the same place in this pose: no geometry to find the limbs in (a BVH "
        "whose position channels replace its offsets has its figure in the frames, not the rest "
        "pose)");
  const std::vector<NameReading> names = read_names(skeleton);
  const detail::StructuralMap s = detail::map_by_structure(skeleton, joint_positions, names);

  HumanoidMap map;
  for (HumanoidRole r : kRoles) {
    const auto i = static_cast<std::size_t>(r);
    const int structural = s.joints[i];
    const int named = choose(r, structural, s, names, joint_positions, skeleton, 1e-3 * extent);
    map.joints[i] = named >= 0 ? id(named) : (structural >= 0 ? id(structural) : JointId{});
    map.found_by[i] = named >= 0 ? RoleSource::kName
                                 : (structural >= 0 ? RoleSource::kStructure : RoleSource::kAbsent);
  }
  for (const auto& [role, joint] : overrides.roles) {
    const auto i = static_cast<std::size_t>(role);
    if (!joint) {
      map.joints[i] = JointId{};
      map.found_by[i] = RoleSource::kOverride;
      continue;
    }
    const JointId j = skeleton.find(*joint);
    if (!j.valid())
      return core::invalid_argument(
          fmt::format("the role override gives {} the joint '{}', which the skeleton does not have",
                      to_string(role), *joint));
    map.joints[i] = j;
    map.found_by[i] = RoleSource::kOverride;
  }
  std::string missing;
  for (HumanoidRole r : kRoles)
    if (is_required(r) && !map[r].valid())
      missing += (missing.empty() ? "" : ", ") + std::string(to_string(r));
  if (!missing.empty())
    return core::invalid_argument(fmt::format(
        "not a humanoid this map can read: no joint for the required role(s) {} (no joint is "
        "named like one{}); name them in a role file (role → joint name)",
        missing,
        s.failure.empty() ? std::string(" and the structure found none")
                          : fmt::format(", and {}", s.failure)));
  return map;
}

std::vector<Vec3> joint_positions(const Skeleton& skeleton, std::span<const double> q) {
  std::vector<math::RigidTransform> world(skeleton.joint_count());
  forward_kinematics(skeleton, q, world);
  std::vector<Vec3> out(world.size());
  for (std::size_t j = 0; j < world.size(); ++j) out[j] = world[j].translation;
  return out;
}

core::Result<HumanoidMap> map_humanoid(const Motion& motion, const RoleOverrides& overrides) {
  const std::vector<double> rest = rest_pose(motion.skeleton);
  const std::span<const double> q =
      motion.frame_count > 0 ? motion.frame(0) : std::span<const double>(rest);
  return map_humanoid(motion.skeleton, joint_positions(motion.skeleton, q), overrides);
}

bool is_standing(const HumanoidMap& map, std::span<const Vec3> p) {
  using R = HumanoidRole;
  if (!map[R::kPelvis].valid() || !map[R::kHead].valid()) return false;
  double extent = 0.0;
  for (const Vec3& x : p) extent = std::max(extent, (x - p[0]).norm());
  const Vec3 trunk = p[map[R::kHead].index()] - p[map[R::kPelvis].index()];
  if (!(trunk.norm() > 0.1 * extent)) return false;
  const Vec3 up = trunk.normalized();
  for (auto [hip, ankle] :
       {std::pair{R::kLeftHip, R::kLeftAnkle}, std::pair{R::kRightHip, R::kRightAnkle}}) {
    if (!map[hip].valid() || !map[ankle].valid()) return false;
    const Vec3 leg = p[map[hip].index()] - p[map[ankle].index()];
    if (!(leg.dot(up) > 0.7 * leg.norm())) return false;
  }
  return true;
}

std::vector<double> standing_pose(const Motion& motion, const HumanoidMap& map) {
  std::vector<double> rest = rest_pose(motion.skeleton);
  if (motion.frame_count == 0 || is_standing(map, joint_positions(motion.skeleton, rest)))
    return rest;
  const auto first = motion.frame(0);
  return {first.begin(), first.end()};
}

}  // namespace kinema::skeleton
