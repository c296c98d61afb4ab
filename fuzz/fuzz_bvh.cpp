// Fuzzes the BVH reader: any bytes either fail with a located, non-empty error, or give a motion
// whose forward kinematics is finite and that writes and reads back losslessly.
#include <cmath>
#include <cstdint>
#include <string_view>
#include <vector>

#include "kinema/io/bvh.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto motion = kinema::io::parse_bvh(text, "fuzz.bvh");
  if (!motion) {
    if (motion.error().message.empty() || motion.error().location.line < 1) __builtin_trap();
    return 0;
  }
  std::vector<kinema::math::RigidTransform> world(motion->skeleton.joint_count());
  for (std::size_t f = 0; f < motion->frame_count && f < 4; ++f) {
    kinema::skeleton::forward_kinematics(motion->skeleton, motion->frame(f), world);
    for (const auto& w : world) {
      if (!w.rotation.coeffs().allFinite()) __builtin_trap();
    }
  }
  const auto text_out = kinema::io::format_bvh(*motion, {.lossless = true});
  if (!text_out) __builtin_trap();
  const auto back = kinema::io::parse_bvh(*text_out);
  if (!back || back->positions != motion->positions ||
      back->skeleton.joint_count() != motion->skeleton.joint_count()) {
    __builtin_trap();
  }
  return 0;
}
