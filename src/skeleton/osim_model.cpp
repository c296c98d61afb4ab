#include "kinema/skeleton/osim_model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <set>

#include "kinema/core/assert.hpp"

namespace kinema::skeleton {
namespace {

bool finite(const math::Vec3& v) { return v.allFinite(); }

bool finite_function(const OsimFunction& f) {
  if (!std::isfinite(f.scale)) return false;
  struct Visitor {
    bool operator()(const OsimConstant& c) const { return std::isfinite(c.value); }
    bool operator()(const OsimLinear& l) const {
      return std::isfinite(l.slope) && std::isfinite(l.intercept);
    }
    bool operator()(const OsimSpline& s) const {
      return s.x.size() >= 2 && s.y.size() == s.x.size() && s.b.size() == s.x.size() &&
             s.c.size() == s.x.size() && s.d.size() == s.x.size();
    }
    bool operator()(const OsimPiecewiseLinear& p) const {
      return p.x.size() >= 2 && p.y.size() == p.x.size();
    }
    bool operator()(const OsimPolynomial& p) const {
      return !p.coefficients.empty() && std::all_of(p.coefficients.begin(), p.coefficients.end(),
                                                    [](double c) { return std::isfinite(c); });
    }
  };
  return std::visit(Visitor{}, f.shape);
}

core::Error bad(std::string message) { return core::invalid_argument(std::move(message)); }

template <class T>
core::Result<void> unique_names(const std::vector<T>& items, std::string_view what) {
  std::set<std::string_view> seen;
  for (const T& item : items) {
    if (item.name.empty()) return bad(fmt::format("a {} has no name", what));
    if (!seen.insert(item.name).second)
      return bad(fmt::format("two {}s are called '{}'", what, item.name));
  }
  return core::ok();
}

core::Result<void> check_joint(const OsimModelDesc& d, const OsimJoint& j) {
  for (OsimFrameId f : {j.parent_frame, j.child_frame}) {
    if (!f.valid() || f.index() >= d.frames.size())
      return bad(fmt::format("joint '{}' names a frame that does not exist", j.name));
  }
  if (d.frames[j.parent_frame.index()].body == d.frames[j.child_frame.index()].body) {
    return bad(fmt::format("joint '{}' joins body '{}' to itself", j.name,
                           d.bodies[d.frames[j.child_frame.index()].body.index()].name));
  }
  for (std::size_t a = 0; a < 6; ++a) {
    const OsimTransformAxis& axis = j.transform[a];
    if (!finite(axis.axis) || std::abs(axis.axis.norm() - 1.0) > 1e-9) {
      return bad(fmt::format("joint '{}': transform axis {} is not a unit vector", j.name, a + 1));
    }
    if (!finite_function(axis.function)) {
      return bad(
          fmt::format("joint '{}': the function of transform axis {} is not usable "
                      "(non-finite value or missing knots)",
                      j.name, a + 1));
    }
    if (axis.coordinate.valid()) {
      if (axis.coordinate.index() >= d.coordinates.size())
        return bad(fmt::format("joint '{}': transform axis {} names no coordinate", j.name, a + 1));
      if (std::find(j.coordinates.begin(), j.coordinates.end(), axis.coordinate) ==
          j.coordinates.end()) {
        return bad(
            fmt::format("joint '{}': transform axis {} is driven by '{}', which is not "
                        "one of the joint's coordinates",
                        j.name, a + 1, d.coordinates[axis.coordinate.index()].name));
      }
    }
  }
  // Simbody needs three independent rotation and translation directions (OpenSim refuses
  // collinear axes with a tolerance of 1e-5 on the cross product).
  for (std::size_t start : {std::size_t{0}, std::size_t{3}}) {
    for (std::size_t p = 0; p < 3; ++p) {
      for (std::size_t q = p + 1; q < 3; ++q) {
        if (j.transform[start + p].axis.cross(j.transform[start + q].axis).norm() < 1e-5) {
          return bad(fmt::format("joint '{}': {} axes {} and {} are collinear", j.name,
                                 start == 0 ? "rotation" : "translation", p + 1, q + 1));
        }
      }
    }
  }
  for (OsimCoordinateId c : j.coordinates) {
    if (!c.valid() || c.index() >= d.coordinates.size())
      return bad(fmt::format("joint '{}' lists a coordinate that does not exist", j.name));
    const bool drives = std::any_of(j.transform.begin(), j.transform.end(),
                                    [c](const OsimTransformAxis& a) { return a.coordinate == c; });
    if (!drives) {
      return bad(fmt::format("coordinate '{}' of joint '{}' drives none of its axes",
                             d.coordinates[c.index()].name, j.name));
    }
  }
  return core::ok();
}

}  // namespace

core::Result<OsimModel> OsimModel::build(OsimModelDesc desc) {
  if (desc.bodies.empty()) return bad("an OpenSim model needs a ground body (body 0)");
  KINEMA_TRY(unique_names(desc.bodies, "body"));
  KINEMA_TRY(unique_names(desc.joints, "joint"));
  KINEMA_TRY(unique_names(desc.coordinates, "coordinate"));
  KINEMA_TRY(unique_names(desc.markers, "marker"));
  if (!finite(desc.gravity)) return bad("the model's gravity is not finite");
  for (const OsimBody& b : desc.bodies) {
    if (!std::isfinite(b.mass) || b.mass < 0 || !finite(b.mass_center) || !b.inertia.allFinite())
      return bad(fmt::format("body '{}' has a negative or non-finite mass property", b.name));
  }
  for (const OsimFrame& f : desc.frames) {
    if (!f.body.valid() || f.body.index() >= desc.bodies.size())
      return bad(fmt::format("frame '{}' is on a body that does not exist", f.name));
    if (!finite(f.body_from_frame.translation) ||
        !f.body_from_frame.rotation.coeffs().allFinite() ||
        std::abs(f.body_from_frame.rotation.norm() - 1.0) > 1e-9)
      return bad(fmt::format("frame '{}' has a non-finite or non-unit offset", f.name));
  }
  for (const OsimCoordinate& c : desc.coordinates) {
    if (!std::isfinite(c.default_value) || std::isnan(c.range.lower) || std::isnan(c.range.upper))
      return bad(fmt::format("coordinate '{}' has a value that is not finite", c.name));
    if (c.range.lower > c.range.upper) {
      return bad(fmt::format("coordinate '{}' has its range's lower end {} above its upper end {}",
                             c.name, c.range.lower, c.range.upper));
    }
  }
  std::vector<int> owner(desc.coordinates.size(), -1);
  for (std::size_t j = 0; j < desc.joints.size(); ++j) {
    KINEMA_TRY(check_joint(desc, desc.joints[j]));
    for (OsimCoordinateId c : desc.joints[j].coordinates) {
      if (owner[c.index()] >= 0) {
        return bad(fmt::format(
            "coordinate '{}' belongs to both '{}' and '{}'", desc.coordinates[c.index()].name,
            desc.joints[static_cast<std::size_t>(owner[c.index()])].name, desc.joints[j].name));
      }
      owner[c.index()] = static_cast<int>(j);
    }
  }
  for (std::size_t c = 0; c < owner.size(); ++c) {
    if (owner[c] < 0)
      return bad(fmt::format("coordinate '{}' belongs to no joint", desc.coordinates[c].name));
  }
  // Each body but the ground is the child of exactly one joint; order joints parent first.
  std::vector<int> child_of(desc.bodies.size(), -1);
  for (std::size_t j = 0; j < desc.joints.size(); ++j) {
    const OsimBodyId child = desc.frames[desc.joints[j].child_frame.index()].body;
    if (child.index() == 0)
      return bad(fmt::format("joint '{}' has the ground as its child", desc.joints[j].name));
    if (child_of[child.index()] >= 0) {
      return bad(fmt::format("body '{}' is the child of both '{}' and '{}'",
                             desc.bodies[child.index()].name,
                             desc.joints[static_cast<std::size_t>(child_of[child.index()])].name,
                             desc.joints[j].name));
    }
    child_of[child.index()] = static_cast<int>(j);
  }
  for (std::size_t b = 1; b < desc.bodies.size(); ++b) {
    if (child_of[b] < 0)
      return bad(fmt::format("body '{}' is attached to nothing (no joint has it as child)",
                             desc.bodies[b].name));
  }
  std::vector<OsimJoint> ordered;
  ordered.reserve(desc.joints.size());
  std::vector<bool> placed(desc.bodies.size(), false);
  placed[0] = true;
  std::vector<bool> taken(desc.joints.size(), false);
  while (ordered.size() < desc.joints.size()) {
    bool progress = false;
    for (std::size_t j = 0; j < desc.joints.size(); ++j) {
      if (taken[j]) continue;
      const OsimBodyId parent = desc.frames[desc.joints[j].parent_frame.index()].body;
      if (!placed[parent.index()]) continue;
      taken[j] = true;
      placed[desc.frames[desc.joints[j].child_frame.index()].body.index()] = true;
      ordered.push_back(std::move(desc.joints[j]));
      progress = true;
    }
    if (!progress) {
      for (std::size_t j = 0; j < desc.joints.size(); ++j) {
        if (!taken[j])
          return bad(fmt::format("joint '{}' is part of a loop of joints", desc.joints[j].name));
      }
    }
  }
  desc.joints = std::move(ordered);
  for (std::size_t j = 0; j < desc.joints.size(); ++j) {
    for (OsimCoordinateId c : desc.joints[j].coordinates) desc.coordinates[c.index()].joint = j;
  }
  for (const OsimCoupler& k : desc.couplers) {
    if (!k.independent.valid() || !k.dependent.valid() ||
        k.independent.index() >= desc.coordinates.size() ||
        k.dependent.index() >= desc.coordinates.size())
      return bad(fmt::format("coupler '{}' names a coordinate that does not exist", k.name));
    if (k.independent == k.dependent)
      return bad(fmt::format("coupler '{}' couples coordinate '{}' to itself", k.name,
                             desc.coordinates[k.dependent.index()].name));
    if (!finite_function(k.function) || !std::isfinite(k.scale_factor))
      return bad(fmt::format("coupler '{}' has a function that is not usable", k.name));
  }
  for (const OsimMarker& m : desc.markers) {
    if (!m.frame.valid() || m.frame.index() >= desc.frames.size())
      return bad(fmt::format("marker '{}' is on a frame that does not exist", m.name));
    if (!finite(m.location))
      return bad(fmt::format("marker '{}' has a location that is not finite", m.name));
  }
  OsimModel model;
  model.parent_joint_.assign(desc.bodies.size(), desc.joints.size());
  for (std::size_t j = 0; j < desc.joints.size(); ++j)
    model.parent_joint_[desc.frames[desc.joints[j].child_frame.index()].body.index()] = j;
  model.desc_ = std::move(desc);
  return model;
}

OsimBodyId OsimModel::find_body(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < desc_.bodies.size(); ++i) {
    if (desc_.bodies[i].name == name) return OsimBodyId{static_cast<std::int32_t>(i)};
  }
  return {};
}

OsimCoordinateId OsimModel::find_coordinate(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < desc_.coordinates.size(); ++i) {
    if (desc_.coordinates[i].name == name) return OsimCoordinateId{static_cast<std::int32_t>(i)};
  }
  return {};
}

std::size_t OsimModel::find_joint(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < desc_.joints.size(); ++i) {
    if (desc_.joints[i].name == name) return i;
  }
  return desc_.joints.size();
}

std::size_t OsimModel::find_marker(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < desc_.markers.size(); ++i) {
    if (desc_.markers[i].name == name) return i;
  }
  return desc_.markers.size();
}

std::vector<double> OsimModel::default_coordinates() const {
  std::vector<double> q(desc_.coordinates.size());
  for (std::size_t i = 0; i < q.size(); ++i) q[i] = desc_.coordinates[i].default_value;
  apply_osim_couplers(*this, q);
  return q;
}

math::RigidTransform osim_joint_transform(const OsimJoint& joint,
                                          std::span<const double> q) noexcept {
  double s[6];
  for (std::size_t a = 0; a < 6; ++a) {
    const OsimTransformAxis& axis = joint.transform[a];
    const double x = axis.coordinate.valid() ? q[axis.coordinate.index()] : 0.0;
    s[a] = value(axis.function, x);
  }
  math::RigidTransform x_fm;
  x_fm.rotation = math::Quat(Eigen::AngleAxisd(s[0], joint.transform[0].axis)) *
                  math::Quat(Eigen::AngleAxisd(s[1], joint.transform[1].axis)) *
                  math::Quat(Eigen::AngleAxisd(s[2], joint.transform[2].axis));
  x_fm.translation = s[3] * joint.transform[3].axis + s[4] * joint.transform[4].axis +
                     s[5] * joint.transform[5].axis;
  return x_fm;
}

void osim_forward_kinematics(const OsimModel& model, std::span<const double> q,
                             std::span<math::RigidTransform> ground_from_body) {
  KINEMA_ASSERT(q.size() == model.coordinates().size(),
                "osim_forward_kinematics: q needs one value per coordinate");
  KINEMA_ASSERT(ground_from_body.size() == model.bodies().size(),
                "osim_forward_kinematics: one transform per body");
  ground_from_body[0] = math::RigidTransform{};
  const auto frames = model.frames();
  for (const OsimJoint& j : model.joints()) {
    const OsimFrame& parent = frames[j.parent_frame.index()];
    const OsimFrame& child = frames[j.child_frame.index()];
    const math::RigidTransform ground_from_f =
        ground_from_body[parent.body.index()] * parent.body_from_frame;
    ground_from_body[child.body.index()] =
        ground_from_f * osim_joint_transform(j, q) * child.body_from_frame.inverse();
  }
}

math::RigidTransform osim_ground_from_frame(const OsimModel& model,
                                            std::span<const math::RigidTransform> ground_from_body,
                                            OsimFrameId f) {
  const OsimFrame& frame = model.frames()[f.index()];
  return ground_from_body[frame.body.index()] * frame.body_from_frame;
}

void osim_marker_positions(const OsimModel& model,
                           std::span<const math::RigidTransform> ground_from_body,
                           std::span<math::Vec3> marker_in_ground) {
  KINEMA_ASSERT(marker_in_ground.size() == model.markers().size(),
                "osim_marker_positions: one position per marker");
  const auto markers = model.markers();
  for (std::size_t i = 0; i < markers.size(); ++i) {
    marker_in_ground[i] = osim_ground_from_frame(model, ground_from_body, markers[i].frame)
                              .apply(markers[i].location);
  }
}

namespace {

// Joint j's coordinates' motions at q (see OsimCoordinateMotion), written through `write`.
template <class Write>
void joint_motions(const OsimModel& model, std::size_t j, std::span<const double> q,
                   std::span<const math::RigidTransform> ground_from_body, Write&& write) {
  const OsimJoint& joint = model.joints()[j];
  const OsimFrame& parent = model.frames()[joint.parent_frame.index()];
  const math::RigidTransform ground_from_f =
      ground_from_body[parent.body.index()] * parent.body_from_frame;
  double s[6];
  double slope[6];
  for (std::size_t a = 0; a < 6; ++a) {
    const OsimTransformAxis& axis = joint.transform[a];
    const double x = axis.coordinate.valid() ? q[axis.coordinate.index()] : 0.0;
    s[a] = value(axis.function, x);
    slope[a] = axis.coordinate.valid() ? derivative(axis.function, x) : 0.0;
  }
  const math::Vec3 origin_m_in_f = s[3] * joint.transform[3].axis + s[4] * joint.transform[4].axis +
                                   s[5] * joint.transform[5].axis;
  // The rotation axes as the rotations before them have turned them: a1, R1 a2, R1 R2 a3.
  const math::Quat r1(Eigen::AngleAxisd(s[0], joint.transform[0].axis));
  const math::Quat r12 = r1 * math::Quat(Eigen::AngleAxisd(s[1], joint.transform[1].axis));
  const std::array<math::Vec3, 3> moved = {joint.transform[0].axis, r1 * joint.transform[1].axis,
                                           r12 * joint.transform[2].axis};
  const math::Vec3 origin = ground_from_f.apply(origin_m_in_f);
  for (OsimCoordinateId c : joint.coordinates) {
    math::Vec3 omega = math::Vec3::Zero();
    math::Vec3 velocity = math::Vec3::Zero();
    for (std::size_t a = 0; a < 3; ++a) {
      if (joint.transform[a].coordinate == c) omega += slope[a] * moved[a];
      if (joint.transform[a + 3].coordinate == c)
        velocity += slope[a + 3] * joint.transform[a + 3].axis;
    }
    write(c, OsimCoordinateMotion{ground_from_f.rotation * omega, origin,
                                  ground_from_f.rotation * velocity});
  }
}

// The Jacobian of a point of `body` from the motions of the coordinates on its path to the
// ground: `motions_of(j, add)` calls add(c, motion) for each coordinate c of joint j.
template <class MotionsOf>
void point_jacobian_along_path(const OsimModel& model,
                               std::span<const math::RigidTransform> ground_from_body,
                               OsimBodyId body, const math::Vec3& point_in_body,
                               Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> jacobian,
                               MotionsOf&& motions_of) {
  jacobian.setZero();
  const math::Vec3 p = ground_from_body[body.index()].apply(point_in_body);
  const auto add = [&](OsimCoordinateId c, const OsimCoordinateMotion& m) {
    jacobian.col(static_cast<Eigen::Index>(c.index())) += m.omega.cross(p - m.origin) + m.velocity;
  };
  for (std::size_t j = model.parent_joint(body); j < model.joints().size();) {
    motions_of(j, add);
    j = model.parent_joint(model.frames()[model.joints()[j].parent_frame.index()].body);
  }
}

// A marker as a point of its body: (body, location in the body frame).
std::pair<OsimBodyId, math::Vec3> marker_in_body(const OsimModel& model, std::size_t m) {
  const OsimMarker& marker = model.markers()[m];
  const OsimFrame& frame = model.frames()[marker.frame.index()];
  return {frame.body, frame.body_from_frame.apply(marker.location)};
}

}  // namespace

void osim_coordinate_motions(const OsimModel& model, std::span<const double> q,
                             std::span<const math::RigidTransform> ground_from_body,
                             std::span<OsimCoordinateMotion> motions) {
  KINEMA_ASSERT(q.size() == model.coordinates().size() &&
                    ground_from_body.size() == model.bodies().size() &&
                    motions.size() == model.coordinates().size(),
                "osim_coordinate_motions: spans sized to the model");
  for (std::size_t j = 0; j < model.joints().size(); ++j) {
    joint_motions(
        model, j, q, ground_from_body,
        [&](OsimCoordinateId c, const OsimCoordinateMotion& m) { motions[c.index()] = m; });
  }
}

void osim_point_jacobian(const OsimModel& model, std::span<const double> q,
                         std::span<const math::RigidTransform> ground_from_body, OsimBodyId body,
                         const math::Vec3& point_in_body,
                         Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> jacobian) {
  KINEMA_ASSERT(q.size() == model.coordinates().size() &&
                    ground_from_body.size() == model.bodies().size() &&
                    static_cast<std::size_t>(jacobian.cols()) == model.coordinates().size(),
                "osim_point_jacobian: spans and matrix sized to the model");
  point_jacobian_along_path(
      model, ground_from_body, body, point_in_body, jacobian,
      [&](std::size_t j, auto&& add) { joint_motions(model, j, q, ground_from_body, add); });
}

void osim_point_jacobian(const OsimModel& model,
                         std::span<const math::RigidTransform> ground_from_body,
                         std::span<const OsimCoordinateMotion> motions, OsimBodyId body,
                         const math::Vec3& point_in_body,
                         Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> jacobian) {
  KINEMA_ASSERT(motions.size() == model.coordinates().size() &&
                    ground_from_body.size() == model.bodies().size() &&
                    static_cast<std::size_t>(jacobian.cols()) == model.coordinates().size(),
                "osim_point_jacobian: spans and matrix sized to the model");
  point_jacobian_along_path(model, ground_from_body, body, point_in_body, jacobian,
                            [&](std::size_t j, auto&& add) {
                              for (OsimCoordinateId c : model.joints()[j].coordinates)
                                add(c, motions[c.index()]);
                            });
}

void osim_marker_jacobian(const OsimModel& model, std::span<const double> q,
                          std::span<const math::RigidTransform> ground_from_body, std::size_t m,
                          Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> jacobian) {
  const auto [body, point] = marker_in_body(model, m);
  osim_point_jacobian(model, q, ground_from_body, body, point, jacobian);
}

void osim_marker_jacobian(const OsimModel& model,
                          std::span<const math::RigidTransform> ground_from_body,
                          std::span<const OsimCoordinateMotion> motions, std::size_t m,
                          Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> jacobian) {
  const auto [body, point] = marker_in_body(model, m);
  osim_point_jacobian(model, ground_from_body, motions, body, point, jacobian);
}

void apply_osim_couplers(const OsimModel& model, std::span<double> q) noexcept {
  for (const OsimCoupler& k : model.couplers()) {
    if (!k.enforced) continue;
    q[k.dependent.index()] = k.scale_factor * value(k.function, q[k.independent.index()]);
  }
}

std::string_view to_string(OsimJointType type) noexcept {
  switch (type) {
    case OsimJointType::kCustom:
      return "CustomJoint";
    case OsimJointType::kPin:
      return "PinJoint";
    case OsimJointType::kSlider:
      return "SliderJoint";
    case OsimJointType::kUniversal:
      return "UniversalJoint";
    case OsimJointType::kPlanar:
      return "PlanarJoint";
    case OsimJointType::kBall:
      return "BallJoint";
    case OsimJointType::kGimbal:
      return "GimbalJoint";
    case OsimJointType::kFree:
      return "FreeJoint";
    case OsimJointType::kWeld:
      return "WeldJoint";
  }
  return "?";
}

std::string_view to_string(OsimMotionType type) noexcept {
  switch (type) {
    case OsimMotionType::kRotational:
      return "rotational";
    case OsimMotionType::kTranslational:
      return "translational";
    case OsimMotionType::kCoupled:
      return "coupled";
  }
  return "?";
}

}  // namespace kinema::skeleton
