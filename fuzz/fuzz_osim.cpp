// Fuzzes the .osim reader: any bytes either fail with a non-empty error, or give a model whose
// default pose has finite body transforms and marker positions.
#include <cstdint>
#include <string_view>
#include <vector>

#include "kinema/io/osim.hpp"
#include "kinema/skeleton/osim_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto model = kinema::io::parse_osim(text, "fuzz.osim");
  if (!model) {
    if (model.error().message.empty()) __builtin_trap();
    return 0;
  }
  const std::vector<double> q = model->default_coordinates();
  std::vector<kinema::math::RigidTransform> bodies(model->bodies().size());
  kinema::skeleton::osim_forward_kinematics(*model, q, bodies);
  std::vector<kinema::math::Vec3> markers(model->markers().size());
  kinema::skeleton::osim_marker_positions(*model, bodies, markers);
  for (const auto& b : bodies) {
    if (!b.translation.allFinite() || !b.rotation.coeffs().allFinite()) __builtin_trap();
  }
  for (const auto& m : markers) {
    if (!m.allFinite()) __builtin_trap();
  }
  return 0;
}
