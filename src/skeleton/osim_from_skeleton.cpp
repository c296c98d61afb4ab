#include "kinema/skeleton/osim_from_skeleton.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <variant>

#include "kinema/core/assert.hpp"
#include "kinema/math/euler.hpp"

namespace kinema::skeleton {
namespace {

// OpenSim's ball and free joints: body-fixed X-Y-Z angles.
const math::EulerConvention kXyz{{math::Axis::kX, math::Axis::kY, math::Axis::kZ},
                                 math::EulerFrame::kIntrinsic};

constexpr double kCollinear = 1e-9;

template <class Id>
Id id_of(std::size_t i) {
  return Id{static_cast<std::int32_t>(i)};
}

bool collinear(const math::Vec3& a, const math::Vec3& b) { return a.cross(b).norm() < kCollinear; }

// Completes up to three used unit axes (pairwise non-collinear) with fill axes so that no two of
// the three slots are collinear.
std::array<math::Vec3, 3> complete_axes(std::span<const math::Vec3> used) {
  std::array<math::Vec3, 3> out{math::Vec3::UnitX(), math::Vec3::UnitY(), math::Vec3::UnitZ()};
  for (std::size_t i = 0; i < used.size(); ++i) out[i] = used[i];
  if (used.size() == 1) {
    const math::Vec3& a = used[0];
    int least = 0;  // the coordinate axis least aligned with a
    a.cwiseAbs().minCoeff(&least);
    const math::Vec3 b = a.cross(math::Vec3::Unit(least)).normalized();
    out[1] = b;
    out[2] = a.cross(b).normalized();
  } else if (used.size() == 2) {
    out[2] = used[0].cross(used[1]).normalized();
  }
  return out;
}

const char* axis_suffix(const math::Vec3& axis, bool rotation) {
  static constexpr std::array<const char*, 3> kRot{"rx", "ry", "rz"};
  static constexpr std::array<const char*, 3> kTrans{"tx", "ty", "tz"};
  int largest = 0;
  axis.cwiseAbs().maxCoeff(&largest);
  return rotation ? kRot[static_cast<std::size_t>(largest)]
                  : kTrans[static_cast<std::size_t>(largest)];
}

// One joint's degrees of freedom as spatial-transform slots.
struct Slots {
  std::vector<math::Vec3> rotations{};  // in composition order
  std::vector<math::Vec3> translations{};
  // Per coordinate in pose order: (is rotation, slot index within its kind).
  std::vector<std::pair<bool, std::size_t>> order{};
  OsimJointType type = OsimJointType::kCustom;
};

core::Result<Slots> slots_of(const JointDesc& joint) {
  Slots s;
  const auto add = [&](bool rotation, const math::Vec3& axis) {
    auto& list = rotation ? s.rotations : s.translations;
    s.order.emplace_back(rotation, list.size());
    list.push_back(axis);
  };
  if (joint.is_site || std::holds_alternative<FixedJoint>(joint.articulation)) {
    s.type = OsimJointType::kWeld;
  } else if (const auto* r = std::get_if<RevoluteJoint>(&joint.articulation)) {
    add(true, r->axis);
  } else if (const auto* p = std::get_if<PrismaticJoint>(&joint.articulation)) {
    add(false, p->axis);
  } else if (std::holds_alternative<BallJoint>(joint.articulation)) {
    s.type = OsimJointType::kBall;
    for (int a = 0; a < 3; ++a) add(true, math::Vec3::Unit(a));
  } else if (std::holds_alternative<FreeJoint>(joint.articulation)) {
    s.type = OsimJointType::kFree;
    for (int a = 0; a < 3; ++a) add(true, math::Vec3::Unit(a));
    for (int a = 0; a < 3; ++a) add(false, math::Vec3::Unit(a));
  } else {
    const auto& channels = std::get<ChannelJoint>(joint.articulation).channels;
    for (const Channel& c : channels) add(c.kind == ChannelKind::kRotation, c.axis);
    if (s.rotations.size() > 3 || s.translations.size() > 3) {
      return core::make_error(
          core::ErrorCode::kUnsupported,
          fmt::format("joint '{}' has {} rotation and {} translation channels: a "
                      "spatial transform holds at most three of each",
                      joint.name, s.rotations.size(), s.translations.size()));
    }
    for (const auto* list : {&s.rotations, &s.translations}) {
      for (std::size_t i = 0; i < list->size(); ++i) {
        for (std::size_t k = i + 1; k < list->size(); ++k) {
          if (collinear((*list)[i], (*list)[k])) {
            return core::make_error(
                core::ErrorCode::kUnsupported,
                fmt::format("joint '{}' has two {} channels about one axis: a "
                            "spatial transform cannot hold them",
                            joint.name, list == &s.rotations ? "rotation" : "translation"));
          }
        }
      }
    }
  }
  return s;
}

}  // namespace

core::Result<SkeletonOsimModel> osim_model_of(const Skeleton& skeleton,
                                              std::span<const PlacedMarker> markers,
                                              const math::Vec3& up) {
  OsimModelDesc desc;
  desc.name = "skeleton";
  desc.gravity = -9.80665 * up.normalized();
  const std::size_t n = skeleton.joint_count();
  desc.bodies.push_back({"ground", 0.0, math::Vec3::Zero(), math::Mat3::Zero()});
  desc.frames.push_back({"ground", "/ground", OsimBodyId{0}, {}});
  for (std::size_t j = 0; j < n; ++j) {
    const std::string& name = skeleton.name(id_of<JointId>(j));
    desc.bodies.push_back({name, 0.0, math::Vec3::Zero(), math::Mat3::Zero()});
    desc.frames.push_back({name, "/bodyset/" + name, id_of<OsimBodyId>(j + 1), {}});
  }
  SkeletonOsimModel out{OsimModel{}, {}, {}, {}};
  out.body_of_joint.resize(n);
  out.first_coordinate.resize(n);
  out.coordinate_count.resize(n);
  const OsimFunction driven{OsimLinear{1.0, 0.0}};
  const OsimFunction constant{OsimConstant{0.0}};
  for (std::size_t j = 0; j < n; ++j) {
    const JointDesc& jd = skeleton.joint(id_of<JointId>(j));
    auto slots = slots_of(jd);
    if (!slots) return slots.error();
    const JointId parent = skeleton.parent(id_of<JointId>(j));
    const auto parent_body_frame = id_of<OsimFrameId>(parent.valid() ? parent.index() + 1 : 0);
    const auto child_body_frame = id_of<OsimFrameId>(j + 1);
    OsimJoint joint;
    joint.name = jd.name;
    joint.type = slots->type;
    // The rest offset: the parent frame (articulation after it) or the child frame (before it).
    OsimFrame offset;
    offset.name = jd.name + "_offset";
    offset.path = "/jointset/" + jd.name + "/" + offset.name;
    if (jd.placement == ArticulationPlacement::kAfterOffset) {
      offset.body = desc.frames[parent_body_frame.index()].body;
      offset.body_from_frame = jd.offset;
      joint.parent_frame = id_of<OsimFrameId>(desc.frames.size());
      joint.child_frame = child_body_frame;
    } else {
      offset.body = id_of<OsimBodyId>(j + 1);
      offset.body_from_frame = jd.offset.inverse();
      joint.parent_frame = parent_body_frame;
      joint.child_frame = id_of<OsimFrameId>(desc.frames.size());
    }
    desc.frames.push_back(std::move(offset));
    const auto rotations = complete_axes(slots->rotations);
    const auto translations = complete_axes(slots->translations);
    for (std::size_t a = 0; a < 3; ++a) {
      joint.transform[a] = {rotations[a], OsimCoordinateId{}, constant};
      joint.transform[a + 3] = {translations[a], OsimCoordinateId{}, constant};
    }
    out.body_of_joint[j] = id_of<OsimBodyId>(j + 1);
    out.first_coordinate[j] = desc.coordinates.size();
    out.coordinate_count[j] = slots->order.size();
    const std::size_t joint_index = desc.joints.size();
    for (std::size_t k = 0; k < slots->order.size(); ++k) {
      const auto [rotation, slot] = slots->order[k];
      OsimCoordinate c;
      const math::Vec3& axis = rotation ? rotations[slot] : translations[slot];
      c.name = fmt::format("{}_{}", jd.name, axis_suffix(axis, rotation));
      for (int suffix = 2; std::any_of(desc.coordinates.begin(), desc.coordinates.end(),
                                       [&](const OsimCoordinate& o) { return o.name == c.name; });
           ++suffix) {
        c.name = fmt::format("{}_{}_{}", jd.name, axis_suffix(axis, rotation), suffix);
      }
      c.motion_type = rotation ? OsimMotionType::kRotational : OsimMotionType::kTranslational;
      if (!jd.limits.empty() && k < jd.limits.size()) {
        c.range = jd.limits[k];
        c.clamped = std::isfinite(c.range.lower) || std::isfinite(c.range.upper);
      }
      c.joint = joint_index;
      const auto id = id_of<OsimCoordinateId>(desc.coordinates.size());
      joint.transform[rotation ? slot : slot + 3].coordinate = id;
      joint.transform[rotation ? slot : slot + 3].function = driven;
      joint.coordinates.push_back(id);
      desc.coordinates.push_back(std::move(c));
    }
    desc.joints.push_back(std::move(joint));
  }
  for (const PlacedMarker& m : markers) {
    if (!m.ride.valid() || m.ride.index() >= n) {
      return core::invalid_argument(
          fmt::format("marker '{}' rides on a joint the skeleton does not have", m.name));
    }
    desc.markers.push_back(
        {m.name, id_of<OsimFrameId>(m.ride.index() + 1), m.offset_in_joint, false});
  }
  auto model = OsimModel::build(std::move(desc));
  if (!model) return model.error();
  out.model = std::move(*model);
  return out;
}

namespace {

// Where joint j's values sit in the pose and in the model's coordinates, and whether they hold a
// rotation as a quaternion (ball, free) rather than one value per coordinate.
struct JointValues {
  std::size_t pose = 0;        // first pose value
  std::size_t coordinate = 0;  // first model coordinate
  std::size_t count = 0;       // model coordinates
  bool free = false;
  bool quaternion = false;  // ball or free: a quaternion at pose (+3 for free)
  [[nodiscard]] std::size_t quat() const { return free ? pose + 3 : pose; }
};

JointValues values_of(const SkeletonOsimModel& model, const Skeleton& skeleton, std::size_t j) {
  const JointDesc& jd = skeleton.joint(id_of<JointId>(j));
  JointValues v;
  v.pose = static_cast<std::size_t>(skeleton.position_begin(id_of<JointId>(j)));
  v.coordinate = model.first_coordinate[j];
  v.count = model.coordinate_count[j];
  v.free = std::holds_alternative<FreeJoint>(jd.articulation);
  v.quaternion = v.free || std::holds_alternative<BallJoint>(jd.articulation);
  return v;
}

}  // namespace

void osim_coordinates_of_pose(const SkeletonOsimModel& model, const Skeleton& skeleton,
                              std::span<const double> pose, std::span<const double> previous,
                              std::span<double> coordinates) {
  KINEMA_ASSERT(pose.size() == skeleton.position_count() &&
                    coordinates.size() == model.model.coordinates().size() &&
                    (previous.empty() || previous.size() == coordinates.size()),
                "osim_coordinates_of_pose: sizes match the skeleton and the model");
  for (std::size_t j = 0; j < skeleton.joint_count(); ++j) {
    const JointValues v = values_of(model, skeleton, j);
    const std::size_t p = v.pose;
    const std::size_t c = v.coordinate;
    if (!v.quaternion) {
      for (std::size_t k = 0; k < v.count; ++k) coordinates[c + k] = pose[p + k];
      continue;
    }
    const std::size_t qp = v.quat();
    const math::Quat q(pose[qp], pose[qp + 1], pose[qp + 2], pose[qp + 3]);
    const math::Vec3 angles =
        previous.empty() ? math::euler_from_quat(q, kXyz).angles
                         : math::euler_from_quat_continuous(
                               q, kXyz, math::Vec3(previous[c], previous[c + 1], previous[c + 2]))
                               .angles;
    for (std::size_t k = 0; k < 3; ++k) coordinates[c + k] = angles[static_cast<Eigen::Index>(k)];
    if (v.free) {
      for (std::size_t k = 0; k < 3; ++k) coordinates[c + 3 + k] = pose[p + k];
    }
  }
}

void pose_of_osim_coordinates(const SkeletonOsimModel& model, const Skeleton& skeleton,
                              std::span<const double> coordinates, std::span<double> pose) {
  KINEMA_ASSERT(pose.size() == skeleton.position_count() &&
                    coordinates.size() == model.model.coordinates().size(),
                "pose_of_osim_coordinates: sizes match the skeleton and the model");
  for (std::size_t j = 0; j < skeleton.joint_count(); ++j) {
    const JointValues v = values_of(model, skeleton, j);
    const std::size_t p = v.pose;
    const std::size_t c = v.coordinate;
    if (!v.quaternion) {
      for (std::size_t k = 0; k < v.count; ++k) pose[p + k] = coordinates[c + k];
      continue;
    }
    const math::Quat q = math::quat_from_euler(
        math::Vec3(coordinates[c], coordinates[c + 1], coordinates[c + 2]), kXyz);
    const std::size_t qp = v.quat();
    pose[qp] = q.w();
    pose[qp + 1] = q.x();
    pose[qp + 2] = q.y();
    pose[qp + 3] = q.z();
    if (v.free) {
      for (std::size_t k = 0; k < 3; ++k) pose[p + k] = coordinates[c + 3 + k];
    }
  }
}

}  // namespace kinema::skeleton
