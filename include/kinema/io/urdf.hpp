#pragma once
/// @file
/// URDF (the ROS robot description) kinematic trees: links, joints of type revolute, continuous,
/// prismatic, fixed and floating, their origins (xyz in metres, rpy in radians: R = Rz(y) Ry(p)
/// Rx(r)), axes and position limits, and each link's inertial mass and centre. Geometry, dynamics,
/// transmissions and Gazebo tags are ignored. <mimic> is read as an independent DOF (as DART does).
///
/// Mapping: every link becomes a skeleton joint named after the link, whose articulation is the
/// URDF joint that has the link as child (`articulation_name` = the URDF joint's name; the root
/// link is fixed at the origin). DOFs follow the depth-first order of links, children in file
/// order.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/skeleton/jacobian.hpp"
#include "kinema/skeleton/skeleton.hpp"

namespace kinema::io {

/// A robot read from URDF.
struct UrdfRobot {
  std::string name;
  skeleton::Skeleton skeleton;
  /// Links with a positive <inertial> mass (kilograms, centre in the link frame).
  std::vector<skeleton::SegmentMass> masses{};
};

/// Parses URDF text. Fails with kParse at file:line for malformed XML, a missing or unknown
/// attribute value, a joint whose parent or child link is undeclared, a link that is the child of
/// two joints, more or fewer than one root link, a zero axis, a revolute joint without limits or
/// lower > upper; kUnsupported for planar joints.
[[nodiscard]] core::Result<UrdfRobot> parse_urdf(std::string_view text,
                                                 std::string_view name = "<urdf>");
/// Reads and parses a URDF file.
[[nodiscard]] core::Result<UrdfRobot> read_urdf(const std::filesystem::path& file);

}  // namespace kinema::io
