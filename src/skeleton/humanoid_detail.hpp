#pragma once
// Internals of the humanoid map (skeleton/humanoid.hpp): what a joint's name says, and what the
// tree and a pose's geometry say. humanoid.cpp combines the two.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kinema/math/types.hpp"
#include "kinema/skeleton/humanoid.hpp"
#include "kinema/skeleton/skeleton.hpp"

namespace kinema::skeleton::detail {

enum class Side : std::uint8_t { kNone, kLeft, kRight };

// The body part a name speaks of, without its side.
enum class Part : std::uint8_t {
  kNone,
  kPelvis,
  kSpine,
  kChest,
  kNeck,
  kHead,
  kHeadTop,
  kClavicle,
  kShoulder,
  kElbow,
  kWrist,
  kFinger,
  kHip,
  kKnee,
  kAnkle,
  kToe,
  kCount
};

// What one name says: its side and, per part, how strongly (0 no, 1 ambiguous, 2 clearly).
// "Shoulder" is both a clavicle (cgspeed, Bandai) and an upper arm (Biovision, SMPL): 1 each.
struct NameReading {
  Side side = Side::kNone;
  std::array<std::uint8_t, static_cast<std::size_t>(Part::kCount)> strength{};
  [[nodiscard]] int of(Part p) const { return strength[static_cast<std::size_t>(p)]; }
};

// Lower-case words of a name: namespace (up to the last ':' or '|') dropped, split at separators,
// lower → upper case changes, letter ↔ digit changes and before the last capital of a run
// followed by lower case ("LHipJoint" → l, hip, joint).
[[nodiscard]] std::vector<std::string> name_words(std::string_view name);

// Reads a joint name (sites are read by the caller from their parent).
[[nodiscard]] NameReading read_name(std::string_view name);

// The part and side of a role (kPelvis … kToe; trunk roles have no side).
[[nodiscard]] Part part_of(HumanoidRole role) noexcept;
[[nodiscard]] Side side_of(HumanoidRole role) noexcept;
// The role of a part on a side (Side::kNone for the trunk); nullopt-like: returns false when the
// part has no role on that side.
[[nodiscard]] bool role_for(Part part, Side side, HumanoidRole& role) noexcept;

// What structure alone finds: a joint index per role (−1: not found) and, per side, the joints
// of its leg and arm (for restricting name matches to the limb structure found).
struct StructuralMap {
  std::array<int, kHumanoidRoleCount> joints{};
  std::vector<std::uint8_t> region;  // per joint: 0 trunk, 1 left leg, 2 right leg, 3 left arm,
                                     // 4 right arm
  bool limbs_found = false;          // the two limb pairs were found (regions valid)
  bool sides_by_name = false;        // the limbs' sides came from their names
  std::string failure;               // why something required is missing (empty: all found)
};

[[nodiscard]] StructuralMap map_by_structure(const Skeleton& skeleton,
                                             std::span<const math::Vec3> positions,
                                             std::span<const NameReading> names);

}  // namespace kinema::skeleton::detail
