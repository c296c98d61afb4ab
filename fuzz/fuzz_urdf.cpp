// Fuzzes the URDF reader: any bytes either fail with a non-empty error, or give a robot whose rest
// forward kinematics is finite.
#include <cstdint>
#include <string_view>
#include <vector>

#include "kinema/io/urdf.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/pose.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto robot = kinema::io::parse_urdf(text, "fuzz.urdf");
  if (!robot) {
    if (robot.error().message.empty()) __builtin_trap();
    return 0;
  }
  const auto& s = robot->skeleton;
  std::vector<kinema::math::RigidTransform> world(s.joint_count());
  kinema::skeleton::forward_kinematics(s, kinema::skeleton::rest_pose(s), world);
  for (const auto& w : world) {
    if (!w.translation.allFinite() || !w.rotation.coeffs().allFinite()) __builtin_trap();
  }
  return 0;
}
