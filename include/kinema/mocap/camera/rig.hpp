#pragma once
/// @file
/// A camera rig: the calibrated cameras of one capture, all in one world frame (metres). Read and
/// written by io/rig.hpp (kinema JSON, Pose2Sim/anipose TOML, OpenCV YAML); calibrated by
/// mocap/calibrate; built by mocap/studio's layouts.
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/mocap/camera/camera.hpp"

namespace kinema::mocap {

/// The cameras of one capture, in one world frame (metres). An index into `cameras` is an
/// Observation's camera (mocap/camera/observation.hpp); find_camera looks a name up.
struct Rig {
  std::vector<Camera> cameras{};

  /// Fails with kInvalidArgument when the rig has no camera, a camera has no name, fails
  /// Camera::validate (the message names it) or shares its name with another.
  [[nodiscard]] core::Result<void> validate() const;
};

}  // namespace kinema::mocap
