#include "kinema/mocap/camera/rig.hpp"

#include <fmt/format.h>

#include <span>

#include "kinema/mocap/camera/observation.hpp"

namespace kinema::mocap {

core::Result<void> Rig::validate() const {
  if (cameras.empty()) return core::invalid_argument("a rig needs at least one camera");
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    const Camera& c = cameras[i];
    if (c.name.empty()) return core::invalid_argument("every camera of a rig needs a name");
    KINEMA_TRY(c.validate());
    if (find_camera(std::span(cameras).first(i), c.name))
      return core::invalid_argument(fmt::format("two cameras are named '{}'", c.name));
  }
  return core::ok();
}

}  // namespace kinema::mocap
