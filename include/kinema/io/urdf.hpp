#pragma once
/// @file
/// URDF (the ROS robot description) kinematic trees: links, joints of type revolute, continuous,
/// prismatic, fixed and floating, their origins (xyz in metres, rpy in radians: R = Rz(y) Ry(p)
/// Rx(r)), axes and position limits, and each link's inertial mass and centre. Geometry, materials,
/// <dynamics>, <safety_controller>, <calibration>, <transmission> and <gazebo> are ignored; a
/// <mimic> is recorded (UrdfRobot::mimics) and its joint stays an independent DOF (as DART reads
/// it). The <axis> of a fixed or floating joint is ignored, as urdfdom does; a revolute, continuous
/// or prismatic joint needs a non-zero one (absent: x, as urdfdom and the URDF specification say).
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

/// A joint's <mimic joint="…" multiplier="…" offset="…">: URDF's statement that
/// q(joint) = multiplier · q(mimicked) + offset. Recorded, not enforced: the skeleton keeps the
/// mimicking joint as an independent DOF.
struct UrdfMimic {
  std::string joint;        ///< The URDF joint that carries the <mimic> element.
  std::string mimicked;     ///< Its `joint` attribute, as written (urdfdom does not check it).
  double multiplier = 1.0;  ///< Dimensionless (radians per radian, metres per metre, …).
  double offset = 0.0;      ///< In the mimicking joint's unit (radians or metres).
};

/// A robot read from URDF.
struct UrdfRobot {
  std::string name;
  skeleton::Skeleton skeleton;
  /// Links with a positive <inertial> mass (kilograms, centre in the link frame).
  std::vector<skeleton::SegmentMass> masses{};
  /// The <mimic> elements, in the file's joint order.
  std::vector<UrdfMimic> mimics{};
};

/// Parses URDF text. Fails with kParse at file:line for malformed XML, a missing or unknown
/// attribute value, a joint whose parent or child link is undeclared, a link that is the child of
/// two joints, more or fewer than one root link, a revolute, continuous or prismatic joint with a
/// zero axis (or an <axis> without xyz, which urdfdom reads as zero), a revolute joint without
/// limits or lower > upper, a <mimic> without `joint`; kUnsupported for planar joints.
[[nodiscard]] core::Result<UrdfRobot> parse_urdf(std::string_view text,
                                                 std::string_view name = "<urdf>");
/// Reads and parses a URDF file.
[[nodiscard]] core::Result<UrdfRobot> read_urdf(const std::filesystem::path& file);

}  // namespace kinema::io
