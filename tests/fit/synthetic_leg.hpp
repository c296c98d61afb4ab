#pragma once
// The synthetic leg of the marker IK and placement tests: a Y-up free pelvis, a hip with a locked
// rotation, a clamped knee, an ankle and an mtp joint coupled to the ankle, markers on every body;
// a mid-stride pose, and the model's markers at a pose.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "kinema/math/rigid_transform.hpp"
#include "kinema/math/types.hpp"
#include "kinema/skeleton/osim_function.hpp"
#include "kinema/skeleton/osim_model.hpp"

namespace kinema::fit::test_leg {

using skeleton::OsimBodyId;
using skeleton::OsimCoordinateId;
using skeleton::OsimFrameId;

inline skeleton::OsimTransformAxis axis_of(const math::Vec3& axis, int coordinate) {
  skeleton::OsimTransformAxis a;
  a.axis = axis;
  if (coordinate >= 0) {
    a.coordinate = OsimCoordinateId(coordinate);
    a.function.shape = skeleton::OsimLinear{1.0, 0.0};
  }
  return a;
}

// A Y-up leg: ground –(free: 3 rotations, 3 translations)→ pelvis –(hip: 3 rotations, the
// rotation about y locked)→ femur_r –(knee: about z, clamped)→ tibia_r –(ankle: about z)→ calcn_r
// –(mtp: about z, coupled to the ankle: mtp = 0.5 · (1.5 ankle² + 2 ankle + 0.1))→ toes_r,
// markers on every body.
struct Leg {
  skeleton::OsimModel model;
  std::size_t knee = 0, ankle = 0, mtp = 0, hip_rotation = 0;
};

inline Leg make_leg(double mtp_upper = std::numeric_limits<double>::infinity()) {
  skeleton::OsimModelDesc d;
  d.name = "leg";
  for (const char* name : {"ground", "pelvis", "femur_r", "tibia_r", "calcn_r", "toes_r"}) {
    d.bodies.push_back({.name = name, .mass = std::string(name) == "ground" ? 0.0 : 1.0});
  }
  for (std::size_t b = 0; b < d.bodies.size(); ++b) {
    d.frames.push_back({.name = d.bodies[b].name,
                        .path = "/bodyset/" + d.bodies[b].name,
                        .body = OsimBodyId(static_cast<int>(b)),
                        .body_from_frame = {}});
  }
  const auto offset = [&](const char* name, int body, const math::Vec3& t) {
    math::RigidTransform x;
    x.translation = t;
    d.frames.push_back(
        {.name = name, .path = name, .body = OsimBodyId(body), .body_from_frame = x});
    return OsimFrameId(static_cast<int>(d.frames.size() - 1));
  };
  const OsimFrameId hip_parent = offset("hip_parent", 1, {-0.07, -0.07, 0.08});
  const OsimFrameId knee_parent = offset("knee_parent", 2, {0.0, -0.40, 0.0});
  const OsimFrameId ankle_parent = offset("ankle_parent", 3, {0.0, -0.42, 0.0});
  const OsimFrameId mtp_parent = offset("mtp_parent", 4, {0.17, -0.03, 0.0});

  const auto coordinate =
      [&](const char* name, std::size_t joint, double lo, double hi, bool clamped, bool locked,
          double value, skeleton::OsimMotionType type = skeleton::OsimMotionType::kRotational) {
        d.coordinates.push_back({.name = name,
                                 .motion_type = type,
                                 .default_value = value,
                                 .range = {lo, hi},
                                 .clamped = clamped,
                                 .locked = locked,
                                 .prescribed = false,
                                 .joint = joint});
        return static_cast<int>(d.coordinates.size() - 1);
      };
  const auto tr = skeleton::OsimMotionType::kTranslational;
  // Free joint of the pelvis.
  skeleton::OsimJoint ground_pelvis{
      .name = "ground_pelvis", .parent_frame = OsimFrameId(0), .child_frame = OsimFrameId(1)};
  const int tilt = coordinate("pelvis_tilt", 0, -1.5, 1.5, false, false, 0.0);
  const int list = coordinate("pelvis_list", 0, -1.5, 1.5, false, false, 0.0);
  const int rot = coordinate("pelvis_rotation", 0, -1.5, 1.5, false, false, 0.0);
  const int tx = coordinate("pelvis_tx", 0, -5, 5, false, false, 0.0, tr);
  const int ty = coordinate("pelvis_ty", 0, -5, 5, false, false, 0.95, tr);
  const int tz = coordinate("pelvis_tz", 0, -5, 5, false, false, 0.0, tr);
  ground_pelvis.transform = {axis_of(math::Vec3::UnitZ(), tilt), axis_of(math::Vec3::UnitX(), list),
                             axis_of(math::Vec3::UnitY(), rot),  axis_of(math::Vec3::UnitX(), tx),
                             axis_of(math::Vec3::UnitY(), ty),   axis_of(math::Vec3::UnitZ(), tz)};
  ground_pelvis.coordinates = {OsimCoordinateId(tilt), OsimCoordinateId(list),
                               OsimCoordinateId(rot),  OsimCoordinateId(tx),
                               OsimCoordinateId(ty),   OsimCoordinateId(tz)};
  d.joints.push_back(ground_pelvis);
  // Hip.
  skeleton::OsimJoint hip{
      .name = "hip_r", .parent_frame = hip_parent, .child_frame = OsimFrameId(2)};
  const int flexion = coordinate("hip_flexion_r", 1, -2.0, 2.0, false, false, 0.0);
  const int adduction = coordinate("hip_adduction_r", 1, -1.0, 1.0, false, false, 0.0);
  const int rotation = coordinate("hip_rotation_r", 1, -1.0, 1.0, false, true, 0.1);
  hip.transform = {axis_of(math::Vec3::UnitZ(), flexion),  axis_of(math::Vec3::UnitX(), adduction),
                   axis_of(math::Vec3::UnitY(), rotation), axis_of(math::Vec3::UnitX(), -1),
                   axis_of(math::Vec3::UnitY(), -1),       axis_of(math::Vec3::UnitZ(), -1)};
  hip.coordinates = {OsimCoordinateId(flexion), OsimCoordinateId(adduction),
                     OsimCoordinateId(rotation)};
  d.joints.push_back(hip);
  const auto pin = [&](const char* name, OsimFrameId parent, int child, int c) {
    skeleton::OsimJoint j{.name = name, .parent_frame = parent, .child_frame = OsimFrameId(child)};
    j.transform[0] = axis_of(math::Vec3::UnitZ(), c);
    j.transform[1] = axis_of(math::Vec3::UnitX(), -1);
    j.transform[2] = axis_of(math::Vec3::UnitY(), -1);
    j.coordinates = {OsimCoordinateId(c)};
    d.joints.push_back(j);
  };
  const int knee = coordinate("knee_angle_r", 2, -2.0, 0.0, true, false, 0.0);
  pin("knee_r", knee_parent, 3, knee);
  const int ankle = coordinate("ankle_angle_r", 3, -0.7, 0.5, false, false, 0.0);
  pin("ankle_r", ankle_parent, 4, ankle);
  const int mtp = coordinate("mtp_angle_r", 4, -1.0, std::min(1.0, mtp_upper),
                             std::isfinite(mtp_upper), false, 0.05);
  pin("mtp_r", mtp_parent, 5, mtp);
  {
    d.couplers.push_back({.name = "mtp_follows_ankle",
                          .enforced = true,
                          .independent = OsimCoordinateId(ankle),
                          .dependent = OsimCoordinateId(mtp),
                          .function = {.shape = skeleton::OsimPolynomial{{1.5, 2.0, 0.1}}},
                          .scale_factor = 0.5});
  }
  const auto marker = [&](const char* name, int frame, const math::Vec3& p) {
    d.markers.push_back({.name = name, .frame = OsimFrameId(frame), .location = p});
  };
  marker("R.ASIS", 1, {0.02, 0.0, 0.13});
  marker("L.ASIS", 1, {0.02, 0.0, -0.13});
  marker("V.Sacral", 1, {-0.17, 0.02, 0.0});
  marker("Crest", 1, {-0.05, 0.12, 0.1});
  marker("R.Thigh.Upper", 2, {0.02, -0.1, 0.07});
  marker("R.Thigh.Front", 2, {0.08, -0.22, 0.01});
  marker("R.Thigh.Rear", 2, {-0.03, -0.3, 0.06});
  marker("R.Knee", 2, {0.0, -0.40, 0.06});
  marker("R.Shank.Upper", 3, {0.03, -0.12, 0.05});
  marker("R.Shank.Front", 3, {0.06, -0.25, 0.0});
  marker("R.Ankle", 3, {0.0, -0.42, 0.05});
  marker("R.Heel", 4, {-0.03, -0.03, 0.0});
  marker("R.Midfoot.Sup", 4, {0.09, 0.02, 0.0});
  marker("R.Midfoot.Lat", 4, {0.09, -0.02, 0.04});
  marker("R.Toe.Tip", 5, {0.06, -0.01, 0.0});
  marker("R.Toe.Lat", 5, {0.03, 0.0, 0.04});
  auto built = skeleton::OsimModel::build(std::move(d));
  EXPECT_TRUE(built) << built.error().to_string();
  Leg leg{.model = std::move(*built)};
  leg.knee = static_cast<std::size_t>(knee);
  leg.ankle = static_cast<std::size_t>(ankle);
  leg.mtp = static_cast<std::size_t>(mtp);
  leg.hip_rotation = static_cast<std::size_t>(rotation);
  return leg;
}

inline std::vector<math::Vec3> markers_at(const skeleton::OsimModel& model, std::vector<double> q) {
  skeleton::apply_osim_couplers(model, q);
  std::vector<math::RigidTransform> bodies(model.bodies().size());
  skeleton::osim_forward_kinematics(model, q, bodies);
  std::vector<math::Vec3> markers(model.markers().size());
  skeleton::osim_marker_positions(model, bodies, markers);
  return markers;
}

// A pose of the leg mid-stride (couplers and the lock respected).
inline std::vector<double> stride_pose(const Leg& leg) {
  std::vector<double> q = leg.model.default_coordinates();
  const double values[] = {0.1, -0.05, 0.3, 0.4, 0.93, -0.2, 0.35, 0.08};
  for (std::size_t c = 0; c < 8; ++c) {
    if (c == leg.hip_rotation) continue;
    q[c] = values[c];
  }
  q[leg.knee] = -0.6;
  q[leg.ankle] = 0.2;
  skeleton::apply_osim_couplers(leg.model, q);
  return q;
}

}  // namespace kinema::fit::test_leg
