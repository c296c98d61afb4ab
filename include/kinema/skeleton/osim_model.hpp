#pragma once
/// @file
/// OpenSim musculoskeletal models (the kinematic part of a .osim 4.x file): bodies with their mass
/// properties, frames fixed to bodies, joints between two frames whose motion is a function of
/// named coordinates, coordinate coupler constraints and the marker set; forward kinematics from
/// coordinate values to every body's ground_from_body and every marker's position in ground.
///
/// One machinery for every joint type: a joint's motion X_FM (the child frame M in the parent
/// frame F) is OpenSim's CustomJoint SpatialTransform of six TransformAxis — three rotations, then
/// three translations, each an axis (unit, in F) and a function of at most one coordinate:
///   R_FM = R(a1, f1) · R(a2, f2) · R(a3, f3)      (a1, a2, a3 all written in F's coordinates:
///                                                 a body-fixed sequence, as Simbody's
///                                                 FunctionBased mobilizer computes it)
///   p_FM = f4 a4 + f5 a5 + f6 a6                  (in F)
/// The other joint types are written in it (see OsimJointType), so FK and Jacobians see one kind.
/// Then ground_from_child_body = ground_from_parent_body · parent_body_from_F · X_FM ·
/// (child_body_from_M)⁻¹.
///
/// Frame orientations (PhysicalOffsetFrame `orientation`, and the Euler coordinates of ball, free
/// and gimbal joints) are OpenSim's body-fixed X-Y-Z sequence: R = Rx(θ1) Ry(θ2) Rz(θ3).
/// Units: metres, radians, kilograms; the ground is body 0.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/core/strong_id.hpp"
#include "kinema/math/rigid_transform.hpp"
#include "kinema/math/types.hpp"
#include "kinema/skeleton/joint.hpp"
#include "kinema/skeleton/osim_function.hpp"

namespace kinema::skeleton {

/// Index of a body of an OsimModel; body 0 is the ground.
using OsimBodyId = core::StrongId<struct OsimBodyTag>;
/// Index of a frame of an OsimModel (every body's own frame, then the offset frames).
using OsimFrameId = core::StrongId<struct OsimFrameTag>;
/// Index of a coordinate of an OsimModel: also its entry in the coordinate vector q.
using OsimCoordinateId = core::StrongId<struct OsimCoordinateTag>;

/// A rigid body. The ground has mass 0.
struct OsimBody {
  std::string name{};
  double mass = 0.0;                            ///< Kilograms.
  math::Vec3 mass_center = math::Vec3::Zero();  ///< In the body frame, metres.
  math::Mat3 inertia = math::Mat3::Zero();      ///< About the mass centre, body axes, kg·m².
};

/// A frame fixed to a body: the body's own frame (identity) or a PhysicalOffsetFrame (chains of
/// offset frames are composed onto the body they end on).
struct OsimFrame {
  std::string name{};  ///< The body's name, or the offset frame's name.
  std::string path{};  ///< OpenSim's absolute path: "/ground", "/bodyset/femur_r",
                       ///< "/jointset/hip_r/pelvis_offset".
  OsimBodyId body{};
  math::RigidTransform body_from_frame{};
};

/// How a coordinate moves its joint (OpenSim's Coordinate::MotionType).
enum class OsimMotionType : std::uint8_t {
  kRotational,     ///< Radians: the coordinate is a rotation axis' angle (slope-1 linear function).
  kTranslational,  ///< Metres: the coordinate is a translation axis' displacement.
  kCoupled,        ///< Drives axes only through other functions (unit-less for a .mot file).
};

/// A generalised coordinate.
struct OsimCoordinate {
  std::string name{};
  OsimMotionType motion_type = OsimMotionType::kRotational;
  double default_value = 0.0;  ///< Radians or metres.
  DofLimit range{};            ///< OpenSim's <range> (radians or metres).
  bool clamped = false;        ///< The range is enforced (IK keeps q inside it).
  bool locked = false;         ///< Held at its value.
  bool prescribed = false;     ///< Follows a prescribed function (not read: informational).
  std::size_t joint = 0;       ///< Index of its joint in OsimModel::joints().
};

/// One TransformAxis of a SpatialTransform: motion along or about `axis` (unit, parent frame F)
/// by function(q[coordinate]), or by the constant function value when the axis has no coordinate.
struct OsimTransformAxis {
  math::Vec3 axis = math::Vec3::UnitX();
  OsimCoordinateId coordinate{};  ///< Invalid: no coordinate (the function is evaluated at 0).
  OsimFunction function{};
};

/// The joint types of OpenSim 4, each expressed as a SpatialTransform (coordinates in order):
enum class OsimJointType : std::uint8_t {
  kCustom,     ///< As written in the file.
  kPin,        ///< 1: rotation about F's z.
  kSlider,     ///< 1: translation along F's x.
  kUniversal,  ///< 2: rotations about x then the new y (R = Rx Ry).
  kPlanar,     ///< 3: rotation about z, then translations along F's x and y.
  kBall,       ///< 3: body-fixed X-Y-Z angles (R = Rx Ry Rz).
  kGimbal,     ///< 3: body-fixed X-Y-Z angles.
  kFree,       ///< 6: body-fixed X-Y-Z angles, then translations along F's x, y, z.
  kWeld,       ///< 0.
};

/// A joint: the child frame M moves relative to the parent frame F by the spatial transform.
struct OsimJoint {
  std::string name{};
  OsimJointType type = OsimJointType::kCustom;
  OsimFrameId parent_frame{};
  OsimFrameId child_frame{};
  /// rotation1, rotation2, rotation3, translation1, translation2, translation3 (by default about
  /// and along x, y, z with constant functions 0, as OpenSim's SpatialTransform).
  std::array<OsimTransformAxis, 6> transform{{{.axis = math::Vec3::UnitX()},
                                              {.axis = math::Vec3::UnitY()},
                                              {.axis = math::Vec3::UnitZ()},
                                              {.axis = math::Vec3::UnitX()},
                                              {.axis = math::Vec3::UnitY()},
                                              {.axis = math::Vec3::UnitZ()}}};
  std::vector<OsimCoordinateId> coordinates{};  ///< Its coordinates, in the file's order.
};

/// A CoordinateCouplerConstraint: q[dependent] = scale_factor · function(q[independent]).
struct OsimCoupler {
  std::string name{};
  bool enforced = true;
  OsimCoordinateId independent{};
  OsimCoordinateId dependent{};
  OsimFunction function{};
  double scale_factor = 1.0;
};

/// A marker: a point fixed in a frame.
struct OsimMarker {
  std::string name{};
  OsimFrameId frame{};
  math::Vec3 location = math::Vec3::Zero();  ///< In the frame, metres.
  bool fixed = false;  ///< OpenSim's `fixed`: marker placement (scaling) must not move it.
};

/// An editable model description: indices refer into its own vectors.
struct OsimModelDesc {
  std::string name{};
  math::Vec3 gravity = math::Vec3(0.0, -9.80665, 0.0);  ///< In ground, m/s².
  std::vector<OsimBody> bodies{};                       ///< bodies[0] is the ground.
  std::vector<OsimFrame> frames{};
  std::vector<OsimJoint> joints{};
  std::vector<OsimCoordinate> coordinates{};
  std::vector<OsimCoupler> couplers{};
  std::vector<OsimMarker> markers{};
};

/// A validated model: joints ordered so that a joint's parent body is the ground or the child of
/// an earlier joint, so forward kinematics is one forward loop.
class OsimModel {
 public:
  /// Validates `desc` and orders its joints parent first (coordinates keep their indices; their
  /// `joint` fields follow the new order). Fails with kInvalidArgument naming the element when:
  /// there is no ground body, a name is empty or repeated (within bodies, joints, coordinates,
  /// markers), an index is out of range, a body is the child of two joints or of none (the ground
  /// excepted), a joint's frames are on the same body, the joints form a loop, an axis is not unit
  /// (within 1e-9), two rotation (or translation) axes are collinear, a coordinate drives no axis
  /// of its joint or belongs to two joints, a coupler's coordinates coincide, a value is not
  /// finite, or a range has lower > upper.
  [[nodiscard]] static core::Result<OsimModel> build(OsimModelDesc desc);

  [[nodiscard]] const OsimModelDesc& description() const noexcept { return desc_; }
  [[nodiscard]] const std::string& name() const noexcept { return desc_.name; }
  [[nodiscard]] std::span<const OsimBody> bodies() const noexcept { return desc_.bodies; }
  [[nodiscard]] std::span<const OsimFrame> frames() const noexcept { return desc_.frames; }
  [[nodiscard]] std::span<const OsimJoint> joints() const noexcept { return desc_.joints; }
  [[nodiscard]] std::span<const OsimCoordinate> coordinates() const noexcept {
    return desc_.coordinates;
  }
  [[nodiscard]] std::span<const OsimCoupler> couplers() const noexcept { return desc_.couplers; }
  [[nodiscard]] std::span<const OsimMarker> markers() const noexcept { return desc_.markers; }

  /// By name; invalid id (or joint_count() for find_joint) when absent. O(n).
  [[nodiscard]] OsimBodyId find_body(std::string_view name) const noexcept;
  [[nodiscard]] OsimCoordinateId find_coordinate(std::string_view name) const noexcept;
  [[nodiscard]] std::size_t find_joint(std::string_view name) const noexcept;
  [[nodiscard]] std::size_t find_marker(std::string_view name) const noexcept;

  /// Every coordinate's default value (radians, metres), couplers applied.
  [[nodiscard]] std::vector<double> default_coordinates() const;

  /// The index in joints() of the joint whose child is body b, or joints().size() for the ground.
  [[nodiscard]] std::size_t parent_joint(OsimBodyId b) const { return parent_joint_[b.index()]; }

 private:
  OsimModelDesc desc_;
  std::vector<std::size_t> parent_joint_;
};

/// X_FM of `joint` for coordinate values q (the model's coordinate vector): the child frame M in
/// the parent frame F (see the file comment). Precondition: q has every coordinate. No allocation.
[[nodiscard]] math::RigidTransform osim_joint_transform(const OsimJoint& joint,
                                                        std::span<const double> q) noexcept;

/// ground_from_body for every body (entry 0, the ground, is the identity) at coordinates q.
/// Couplers are not applied here (see apply_osim_couplers). Preconditions (KINEMA_ASSERT): q has
/// coordinates().size() entries, ground_from_body bodies().size(). O(joints), no allocation.
void osim_forward_kinematics(const OsimModel& model, std::span<const double> q,
                             std::span<math::RigidTransform> ground_from_body);

/// ground_from_frame of frame f from the bodies' transforms.
[[nodiscard]] math::RigidTransform osim_ground_from_frame(
    const OsimModel& model, std::span<const math::RigidTransform> ground_from_body, OsimFrameId f);

/// Every marker's position in ground (metres) from the bodies' transforms. Preconditions: spans of
/// bodies().size() and markers().size() entries. No allocation.
void osim_marker_positions(const OsimModel& model,
                           std::span<const math::RigidTransform> ground_from_body,
                           std::span<math::Vec3> marker_in_ground);

/// ∂p/∂q of a point fixed in body `body` (point_in_body, metres), p its position in ground, at
/// coordinates q whose body transforms `ground_from_body` osim_forward_kinematics computed: a
/// 3 × coordinates() matrix, column c the partial derivative by q[c] (metres per radian or per
/// metre), zero for coordinates not on the body's path to the ground. Analytic, through the
/// functions' derivatives (a spline-driven knee translation included): for a coordinate of joint j,
/// ∂p/∂q = R_GF (ω × (p_F − p_FM) + v) with ω = Σ fᵢ'(q) R(a₁, f₁)…R(aᵢ₋₁, fᵢ₋₁) aᵢ over the
/// rotation axes it drives and v = Σ fᵢ'(q) aᵢ over the translation axes, all in F. Couplers are
/// not folded in (partial derivatives; a coupled coordinate's column is its own). Preconditions
/// (KINEMA_ASSERT): spans sized to the model, jacobian 3 × coordinates(). No allocation.
void osim_point_jacobian(const OsimModel& model, std::span<const double> q,
                         std::span<const math::RigidTransform> ground_from_body, OsimBodyId body,
                         const math::Vec3& point_in_body,
                         Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> jacobian);

/// osim_point_jacobian of marker m (index into markers()).
void osim_marker_jacobian(const OsimModel& model, std::span<const double> q,
                          std::span<const math::RigidTransform> ground_from_body, std::size_t m,
                          Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> jacobian);

/// How coordinate c moves the points that ride on its joint's child side, in ground, at one q:
/// ∂p/∂q[c] = omega × (p − origin) + velocity for every such point p (omega in rad per unit of
/// q[c], origin the child frame M's origin in ground, metres; velocity per unit of q[c]).
struct OsimCoordinateMotion {
  math::Vec3 omega = math::Vec3::Zero();
  math::Vec3 origin = math::Vec3::Zero();
  math::Vec3 velocity = math::Vec3::Zero();
};

/// Every coordinate's OsimCoordinateMotion at q (bodies from osim_forward_kinematics at the same
/// q): computed once per q, it makes each point's Jacobian a cross product per coordinate on its
/// path (the fast path of marker IK). Preconditions: spans sized to the model (motions: one per
/// coordinate). No allocation.
void osim_coordinate_motions(const OsimModel& model, std::span<const double> q,
                             std::span<const math::RigidTransform> ground_from_body,
                             std::span<OsimCoordinateMotion> motions);

/// osim_point_jacobian from precomputed coordinate motions (the same matrix).
void osim_point_jacobian(const OsimModel& model,
                         std::span<const math::RigidTransform> ground_from_body,
                         std::span<const OsimCoordinateMotion> motions, OsimBodyId body,
                         const math::Vec3& point_in_body,
                         Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> jacobian);
/// osim_marker_jacobian from precomputed coordinate motions.
void osim_marker_jacobian(const OsimModel& model,
                          std::span<const math::RigidTransform> ground_from_body,
                          std::span<const OsimCoordinateMotion> motions, std::size_t m,
                          Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> jacobian);

/// Sets each enforced coupler's dependent coordinate from its independent one, in coupler order.
/// Precondition: q has coordinates().size() entries.
void apply_osim_couplers(const OsimModel& model, std::span<double> q) noexcept;

/// The names OpenSim writes: "CustomJoint", "PinJoint", … and "rotational", "translational",
/// "coupled".
[[nodiscard]] std::string_view to_string(OsimJointType type) noexcept;
[[nodiscard]] std::string_view to_string(OsimMotionType type) noexcept;

}  // namespace kinema::skeleton
