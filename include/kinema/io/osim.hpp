#pragma once
/// @file
/// OpenSim model files (.osim, XML, format 4.x: `<OpenSimDocument Version="40000">` and later,
/// and the 3.x layout, Version 30000–39999) into `skeleton::OsimModel`: the Ground, the BodySet
/// (mass, mass_center, inertia [Ixx Iyy Izz Ixy Ixz Iyz]), the JointSet (CustomJoint with its
/// SpatialTransform; PinJoint, SliderJoint, UniversalJoint, PlanarJoint, BallJoint, GimbalJoint,
/// FreeJoint, WeldJoint), each joint's coordinates (default_value, range, clamped, locked,
/// prescribed) and its frames (PhysicalOffsetFrame: socket_parent, translation, orientation as
/// body-fixed X-Y-Z angles), CoordinateCouplerConstraints of the ConstraintSet, and the MarkerSet
/// (socket_parent_frame, location, fixed). Everything else (forces, muscles, geometry, wrap
/// objects, probes, other constraint types) is ignored.
///
/// The 3.x layout: the ground is a Body of the BodySet; each Body holds the joint to its parent in
/// `<Joint>` (parent_body; location_in_parent and orientation_in_parent for the frame on the
/// parent, location and orientation for the frame on the body, both body-fixed X-Y-Z), its
/// coordinates in a CoordinateSet (with motion_type), functions wrapped in `<function>`,
/// inertia_xx … inertia_yz, markers by `<body>`, couplers with isDisabled. Read into the same
/// model (the joint frames named "<joint>_parent" and "<joint>_child").
///
/// Socket paths are OpenSim component paths, absolute ("/bodyset/pelvis", "/ground",
/// "/jointset/hip_r/pelvis_offset") or relative to the component holding the socket (a joint's
/// "pelvis_offset" is its own frame); ".." steps up.
///
/// Functions: a TransformAxis without a function gets OpenSim's default: the identity line when
/// it names one coordinate, the constant 0 when it names none. A Coordinate's motion type is that
/// of the axis it drives through a LinearFunction of slope ±1 (rotation or translation; the last
/// such axis decides), else coupled (as OpenSim 4's CustomJoint decides it); fixed by the type for
/// the other joints. Coordinates keep the file's order.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/io/sto.hpp"
#include "kinema/skeleton/osim_model.hpp"

namespace kinema::io {

/// Parses .osim text. Fails, at `name`:line naming the element, with kParse for malformed XML, no
/// <Model>, a missing or empty name, a number list of the wrong length or not a number, a boolean
/// that is neither true nor false, a socket path that names no frame (or frames that refer to each
/// other in a loop), a TransformAxis named other than rotation1–3 / translation1–3, a coordinate
/// that an axis or a coupler names but no joint declares, a function with bad knots, and every
/// refusal of skeleton::OsimModel::build (its message, at the <Model> line); kUnsupported for a
/// format before 3.0 (Version < 30000), a joint type outside the list, a reversed joint, a
/// TransformAxis driven by several coordinates, and a function type outside the list (GCVSpline,
/// StepFunction, Sine, …).
[[nodiscard]] core::Result<skeleton::OsimModel> parse_osim(std::string_view text,
                                                           std::string_view name = "<osim>");
/// Reads and parses an .osim file.
[[nodiscard]] core::Result<skeleton::OsimModel> read_osim(const std::filesystem::path& file);

/// Coordinate values per row of a .mot/.sto table, in the model's units.
struct OsimMotion {
  std::vector<double> times{};  ///< Seconds, one per row (0, 1, … when the table has no time).
  /// Row-major: times.size() × model.coordinates().size(); radians and metres.
  std::vector<double> q{};
  /// The model's coordinates that no column names (they keep their default value).
  std::vector<std::string> missing{};
};

/// The model's coordinates from a table whose columns are labelled by coordinate name (OpenSim's
/// IK .mot) or by state path ("/jointset/knee_r/knee_angle_r/value", OpenSim 4 states files).
/// With `inDegrees=yes`, rotational coordinates are converted to radians (translational and
/// coupled ones are not, as OpenSim does). Couplers are applied to every row. Columns that are no
/// coordinate are ignored. Never fails: a table with no coordinate column gives default rows.
[[nodiscard]] OsimMotion osim_motion_from_table(const skeleton::OsimModel& model,
                                                const StoTable& table);

}  // namespace kinema::io
