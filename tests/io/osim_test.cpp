// OpenSim models (.osim) and tables (.sto/.mot): the test model of tests/data/osim read element by
// element, its FK against matrices composed by hand, exact errors for broken files, and (with
// ../shared/data) the gait2354 models: OpenSim's IK coordinates applied to the scaled model put its
// markers on the measured ones to the level OpenSim's IK reaches.
#include "kinema/io/osim.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <string>
#include <variant>
#include <vector>

#include "kinema_test/matchers.hpp"
#include "kinema_test/paths.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/core/file.hpp"
#include "kinema/io/sto.hpp"
#include "kinema/io/trc.hpp"

namespace kinema::io {
namespace {

using skeleton::OsimMotionType;

std::filesystem::path test_model_path() {
  return test::source_dir() / "tests" / "data" / "osim" / "test_leg.osim";
}

std::string test_model_text() { return *core::read_file(test_model_path()); }

// 1-based line of the first occurrence of `needle`.
std::int64_t line_of(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << needle;
  return 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n');
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

math::Mat3 rot(const math::Vec3& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}
math::Mat3 body_xyz(double a, double b, double c) {
  return rot(math::Vec3::UnitX(), a) * rot(math::Vec3::UnitY(), b) * rot(math::Vec3::UnitZ(), c);
}

TEST(Osim, TestModelReadsEveryElement) {
  auto model = read_osim(test_model_path());
  ASSERT_TRUE(model) << model.error().to_string();
  EXPECT_EQ(model->name(), "test_leg");
  EXPECT_VECTOR_NEAR(model->description().gravity, math::Vec3(0, -9.81, 0), 0.0);
  ASSERT_EQ(model->bodies().size(), 11U);
  EXPECT_EQ(model->bodies()[0].name, "ground");
  const auto& pelvis = model->bodies()[model->find_body("pelvis").index()];
  EXPECT_DOUBLE_EQ(pelvis.mass, 10.0);
  EXPECT_VECTOR_NEAR(pelvis.mass_center, math::Vec3(0, 0.1, 0), 0.0);
  math::Mat3 inertia;
  inertia << 0.1, 0.01, 0.02, 0.01, 0.2, 0.03, 0.02, 0.03, 0.3;
  EXPECT_VECTOR_NEAR(pelvis.inertia, inertia, 0.0);
  ASSERT_EQ(model->joints().size(), 10U);
  ASSERT_EQ(model->coordinates().size(), 21U);
  ASSERT_EQ(model->markers().size(), 6U);
  ASSERT_EQ(model->couplers().size(), 1U);

  const auto coordinate = [&](const char* n) -> const skeleton::OsimCoordinate& {
    const auto id = model->find_coordinate(n);
    EXPECT_TRUE(id.valid()) << n;
    return model->coordinates()[id.index()];
  };
  EXPECT_TRUE(coordinate("hip_flexion").clamped);
  EXPECT_TRUE(coordinate("hip_rotation").locked);
  EXPECT_DOUBLE_EQ(coordinate("pelvis_ty").default_value, 1.0);
  EXPECT_DOUBLE_EQ(coordinate("knee_angle").range.lower, -2.0);
  EXPECT_DOUBLE_EQ(coordinate("knee_angle").range.upper, 0.2);
  // An axis without a function but with a coordinate gets the identity line: rotational.
  EXPECT_EQ(coordinate("hip_rotation").motion_type, OsimMotionType::kRotational);
  EXPECT_EQ(coordinate("knee_angle").motion_type, OsimMotionType::kRotational);
  EXPECT_EQ(coordinate("pelvis_ty").motion_type, OsimMotionType::kTranslational);
  EXPECT_EQ(coordinate("wrist_tx").motion_type, OsimMotionType::kTranslational);
  EXPECT_EQ(coordinate("tray_rz").motion_type, OsimMotionType::kRotational);
  EXPECT_EQ(coordinate("tray_ty").motion_type, OsimMotionType::kTranslational);

  const auto& knee = model->joints()[model->find_joint("knee")];
  EXPECT_EQ(knee.type, skeleton::OsimJointType::kCustom);
  EXPECT_EQ(skeleton::osim_function_name(knee.transform[3].function), "SimmSpline");
  EXPECT_TRUE(knee.transform[3].function.multiplier);
  EXPECT_DOUBLE_EQ(knee.transform[3].function.scale, 1.1);
  EXPECT_EQ(skeleton::osim_function_name(knee.transform[4].function), "NaturalCubicSpline");
  EXPECT_EQ(skeleton::osim_function_name(knee.transform[5].function), "Constant");
  EXPECT_FALSE(knee.transform[5].coordinate.valid());
  const auto& hip = model->joints()[model->find_joint("hip")];
  EXPECT_VECTOR_NEAR(hip.transform[2].axis, math::Vec3::UnitY(), 0.0);  // "0 2 0", normalised
  EXPECT_EQ(model->joints()[model->find_joint("toe_weld")].type, skeleton::OsimJointType::kWeld);
  EXPECT_EQ(model->joints()[model->find_joint("tray_plane")].type,
            skeleton::OsimJointType::kPlanar);

  // The marker on an offset frame, and the weld's frame found through a relative path.
  const auto& ankle = model->markers()[model->find_marker("ANKLE")];
  const auto& frame = model->frames()[ankle.frame.index()];
  EXPECT_EQ(frame.path, "/jointset/ankle/shank_offset");
  EXPECT_EQ(frame.body, model->find_body("shank"));
  EXPECT_TRUE(model->markers()[model->find_marker("PELV")].fixed);
  const auto& weld = model->joints()[model->find_joint("toe_weld")];
  EXPECT_EQ(model->frames()[weld.parent_frame.index()].body, model->find_body("foot"));
}

TEST(Osim, TestModelForwardKinematicsMatchesMatricesComposedByHand) {
  auto model = read_osim(test_model_path());
  ASSERT_TRUE(model) << model.error().to_string();
  std::vector<double> q = model->default_coordinates();
  const auto set = [&](const char* n, double v) { q[model->find_coordinate(n).index()] = v; };
  set("pelvis_rx", 0.1);
  set("pelvis_ry", -0.2);
  set("pelvis_rz", 0.3);
  set("pelvis_tx", 0.5);
  set("pelvis_ty", 0.9);
  set("pelvis_tz", -0.2);
  set("hip_flexion", 0.6);
  set("hip_adduction", -0.1);
  set("hip_rotation", 0.2);
  set("knee_angle", -1.0);  // a knot of both knee splines: tx = 1.1 · 0.004, ty = −0.41
  set("ankle_angle", 0.25);
  set("shoulder_x", 0.3);
  set("shoulder_y", -0.4);
  set("shoulder_z", 0.5);
  set("elbow_x", 0.7);
  set("elbow_y", -0.3);
  set("wrist_tx", 0.05);
  set("tray_rz", 0.9);
  set("tray_tx", 0.02);
  set("tray_ty", -0.01);
  skeleton::apply_osim_couplers(*model, q);
  EXPECT_DOUBLE_EQ(q[model->find_coordinate("patella_angle").index()],
                   0.5 * (0.1 * 1.0 - 0.8 * 1.0));
  std::vector<math::RigidTransform> bodies(model->bodies().size());
  skeleton::osim_forward_kinematics(*model, q, bodies);
  std::vector<math::Vec3> markers(model->markers().size());
  skeleton::osim_marker_positions(*model, bodies, markers);

  // Pelvis: free joint, body-fixed XYZ then translation in ground.
  const math::Mat3 r_pelvis = body_xyz(0.1, -0.2, 0.3);
  const math::Vec3 p_pelvis(0.5, 0.9, -0.2);
  // Hip: pelvis_offset · [Rz Rx Ry, 0.01 z] · thigh_offset⁻¹.
  const math::Mat3 r_offset = body_xyz(0.1, 0.2, 0.3);
  const math::Mat3 r_hip = rot(math::Vec3::UnitZ(), 0.6) * rot(math::Vec3::UnitX(), -0.1) *
                           rot(math::Vec3::UnitY(), 0.2);
  const math::Mat3 r_thigh = r_pelvis * r_offset * r_hip;
  const math::Vec3 p_thigh =
      p_pelvis + r_pelvis * (math::Vec3(-0.05, -0.1, 0.08) + r_offset * math::Vec3(0, 0, 0.01)) -
      r_thigh * math::Vec3(0, 0.02, 0);
  EXPECT_VECTOR_NEAR(markers[1], p_thigh + r_thigh * math::Vec3(0.04, -0.2, 0.05), 1e-14);
  // Knee: [Rz(k), (1.1 · 0.004, −0.41, 0)].
  const math::Mat3 r_shank = r_thigh * rot(math::Vec3::UnitZ(), -1.0);
  const math::Vec3 p_shank = p_thigh + r_thigh * math::Vec3(1.1 * 0.004, -0.41, 0.0);
  EXPECT_VECTOR_NEAR(markers[2], p_shank + r_shank * math::Vec3(0.03, -0.25, 0.04), 1e-14);
  // The marker on the ankle's offset frame (0, −0.4, 0), Rz(0.2).
  const math::Mat3 r_ankle_frame = r_shank * rot(math::Vec3::UnitZ(), 0.2);
  const math::Vec3 p_ankle_frame = p_shank + r_shank * math::Vec3(0, -0.4, 0);
  EXPECT_VECTOR_NEAR(markers[3], p_ankle_frame + r_ankle_frame * math::Vec3(0, 0, 0.05), 1e-14);
  // Foot on the pin, toes welded at (0.15, −0.02, 0) with Ry(0.3).
  const math::Mat3 r_foot = r_ankle_frame * rot(math::Vec3::UnitZ(), 0.25);
  const math::Mat3 r_toes = r_foot * rot(math::Vec3::UnitY(), 0.3);
  const math::Vec3 p_toes = p_ankle_frame + r_foot * math::Vec3(0.15, -0.02, 0);
  EXPECT_VECTOR_NEAR(markers[4], p_toes + r_toes * math::Vec3(0.03, 0, 0), 1e-14);
  // Arm: ball (XYZ), arm_end, universal (Rx Ry), slider (x), planar (Rz, x, y).
  const math::Mat3 r_arm = r_pelvis * body_xyz(0.3, -0.4, 0.5);
  const math::Mat3 r_forearm =
      r_arm * rot(math::Vec3::UnitX(), 0.7) * rot(math::Vec3::UnitY(), -0.3);
  const math::Vec3 p_forearm = p_pelvis + r_arm * math::Vec3(0, -0.3, 0);
  const math::Vec3 p_hand = p_forearm + r_forearm * math::Vec3(0.05, 0, 0);
  const math::Mat3 r_tray = r_forearm * rot(math::Vec3::UnitZ(), 0.9);
  const math::Vec3 p_tray = p_hand + r_forearm * math::Vec3(0.02, -0.01, 0);
  EXPECT_VECTOR_NEAR(markers[5], p_tray + r_tray * math::Vec3(0.01, 0.02, 0.03), 1e-14);
  EXPECT_VECTOR_NEAR(markers[0], p_pelvis + r_pelvis * math::Vec3(0.02, 0.05, 0.12), 1e-14);
}

// Every marker's analytic Jacobian against central differences of FK at coordinates q.
void expect_marker_jacobians_match_differences(const skeleton::OsimModel& model,
                                               std::vector<double> q, double tolerance) {
  const std::size_t n = model.coordinates().size();
  std::vector<math::RigidTransform> bodies(model.bodies().size());
  std::vector<math::Vec3> plus(model.markers().size());
  std::vector<math::Vec3> minus(model.markers().size());
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> numeric(
      model.markers().size(),
      Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, static_cast<Eigen::Index>(n)));
  const double h = 1e-6;
  for (std::size_t c = 0; c < n; ++c) {
    const double keep = q[c];
    q[c] = keep + h;
    skeleton::osim_forward_kinematics(model, q, bodies);
    skeleton::osim_marker_positions(model, bodies, plus);
    q[c] = keep - h;
    skeleton::osim_forward_kinematics(model, q, bodies);
    skeleton::osim_marker_positions(model, bodies, minus);
    q[c] = keep;
    for (std::size_t m = 0; m < plus.size(); ++m)
      numeric[m].col(static_cast<Eigen::Index>(c)) = (plus[m] - minus[m]) / (2 * h);
  }
  skeleton::osim_forward_kinematics(model, q, bodies);
  Eigen::Matrix<double, 3, Eigen::Dynamic> analytic(3, static_cast<Eigen::Index>(n));
  Eigen::Matrix<double, 3, Eigen::Dynamic> fast(3, static_cast<Eigen::Index>(n));
  std::vector<skeleton::OsimCoordinateMotion> motions(n);
  skeleton::osim_coordinate_motions(model, q, bodies, motions);
  for (std::size_t m = 0; m < model.markers().size(); ++m) {
    skeleton::osim_marker_jacobian(model, q, bodies, m, analytic);
    EXPECT_VECTOR_NEAR(analytic, numeric[m], tolerance) << model.markers()[m].name;
    // From the coordinate motions computed once: the same matrix.
    skeleton::osim_marker_jacobian(model, bodies, motions, m, fast);
    EXPECT_VECTOR_NEAR(fast, analytic, 1e-15) << model.markers()[m].name;
  }
}

TEST(Osim, MarkerJacobiansMatchFiniteDifferences) {
  auto model = read_osim(test_model_path());
  ASSERT_TRUE(model);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.9, 0.9);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<double> q(model->coordinates().size());
    for (double& v : q) v = u(rng);
    q[model->find_coordinate("knee_angle").index()] = -1.9 + 2.0 * (u(rng) + 0.9) / 1.8;
    expect_marker_jacobians_match_differences(*model, q, 2e-9);
  }
}

// Each broken variant of the test model fails with this message at this line.
struct Broken {
  const char* from;
  const char* to;
  const char* line_of;  // text whose line the error names (after the edit)
  core::ErrorCode code;
  const char* message;
};

TEST(Osim, BrokenFilesFailWithTheLineAndTheElement) {
  const std::string good = test_model_text();
  const std::vector<Broken> cases = {
      {"Version=\"40000\"", "Version=\"20302\"", "<OpenSimDocument", core::ErrorCode::kUnsupported,
       "<OpenSimDocument Version=\"20302\"> is an OpenSim format before 3.0; kinema reads 3.x "
       "and 4.x models (Version 30000 and later): open and save the model in OpenSim 4 to "
       "convert it"},
      {"<PinJoint name=\"patella_pin\">", "<EllipsoidJoint name=\"patella_pin\">",
       "<EllipsoidJoint", core::ErrorCode::kParse, ""},  // malformed: end tag no longer matches
      {"<socket_child_frame>/bodyset/forearm</socket_child_frame>",
       "<socket_child_frame>/bodyset/fore_arm</socket_child_frame>", "/bodyset/fore_arm",
       core::ErrorCode::kParse,
       "<socket_child_frame> of <UniversalJoint name=\"elbow\"> is '/bodyset/fore_arm', which "
       "names no frame of the model"},
      {"<TransformAxis name=\"rotation3\">\n              <coordinates>hip_rotation",
       "<TransformAxis name=\"rotation4\">\n              <coordinates>hip_rotation", "rotation4",
       core::ErrorCode::kParse,
       "<TransformAxis name=\"rotation4\"> of joint 'hip': a TransformAxis is named rotation1, "
       "rotation2, rotation3, translation1, translation2 or translation3"},
      {"<x>-2 -1.5 -1 -0.5 0 0.2</x>", "<x>-2 -1.5 -1 -1 0 0.2</x>", "<SimmSpline>",
       core::ErrorCode::kParse,
       "<SimmSpline> of <TransformAxis name=\"translation1\"> of joint 'knee': a SimmSpline needs "
       "strictly increasing x; x[4] = -1 follows x[3] = -1"},
      {"<NaturalCubicSpline name=\"function\">\n                <x>-2 -1 -0.3 0 0.2</x>\n         "
       "       <y>-0.42 -0.41 -0.40 -0.396 -0.395</y>\n              </NaturalCubicSpline>",
       "<GCVSpline name=\"function\" />", "<GCVSpline", core::ErrorCode::kUnsupported,
       "<GCVSpline> of <TransformAxis name=\"translation2\"> of joint 'knee': kinema reads "
       "Constant, LinearFunction, MultiplierFunction, SimmSpline, NaturalCubicSpline, "
       "PiecewiseLinearFunction and PolynomialFunction, not GCVSpline"},
      {"<range>-2 0.2</range>", "<range>-2</range>", "<range>-2</range>", core::ErrorCode::kParse,
       "<range> of <Coordinate name=\"knee_angle\"> needs 2 numbers, found 1"},
      {"<clamped>true</clamped>", "<clamped>yes</clamped>", "<clamped>yes", core::ErrorCode::kParse,
       "<clamped> of <Coordinate name=\"hip_flexion\"> is 'yes'; it must be true or false"},
      {"<location>0.03 -0.25 0.04</location>", "<location>0.03 -0.25 O.04</location>", "O.04",
       core::ErrorCode::kParse,
       "<location> of <Marker name=\"SHANK\">: 'O.04' is not a finite number"},
      {"<axis>1 0 0</axis><Constant name=\"function\"><value>0</value></Constant></TransformAxis>",
       "<axis>0 0 1</axis><Constant name=\"function\"><value>0</value></Constant></TransformAxis>",
       "<Model name", core::ErrorCode::kParse,
       "joint 'hip': translation axes 1 and 3 are collinear"},
      {"<independent_coordinate_names>knee_angle</independent_coordinate_names>",
       "<independent_coordinate_names>knee_angle hip_flexion</independent_coordinate_names>",
       "<independent_coordinate_names>", core::ErrorCode::kUnsupported,
       "<CoordinateCouplerConstraint name=\"patella_follows_knee\"> couples 2 independent "
       "coordinates; kinema reads one"},
  };
  for (const Broken& c : cases) {
    const std::string text = replaced(good, c.from, c.to);
    auto m = parse_osim(text, "leg.osim");
    ASSERT_FALSE(m) << c.to;
    EXPECT_EQ(m.error().code, c.code) << c.to;
    EXPECT_EQ(m.error().location.file, "leg.osim");
    if (std::string(c.message).empty()) {
      EXPECT_TRUE(m.error().message.starts_with("malformed XML: ")) << m.error().message;
      continue;
    }
    EXPECT_EQ(m.error().message, c.message) << c.to;
    EXPECT_EQ(m.error().location.line, line_of(text, c.line_of)) << c.to;
  }
  // A reversed joint and a multi-coordinate axis are refused as unsupported.
  const std::string reversed =
      replaced(good, "<socket_parent_frame>/bodyset/hand</socket_parent_frame>",
               "<reverse>true</reverse><socket_parent_frame>/bodyset/hand"
               "</socket_parent_frame>");
  auto r = parse_osim(reversed, "leg.osim");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, core::ErrorCode::kUnsupported);
  EXPECT_EQ(r.error().message,
            "<PlanarJoint name=\"tray_plane\"> is reversed (<reverse>true</reverse>), which kinema "
            "does not model");
  EXPECT_EQ(r.error().to_string(),
            fmt::format("leg.osim:{}: {}", line_of(reversed, "<PlanarJoint"), r.error().message));
  const std::string loop = replaced(good, "<socket_parent>/bodyset/shank</socket_parent>",
                                    "<socket_parent>/jointset/ankle/shank_offset</socket_parent>");
  auto l = parse_osim(loop, "leg.osim");
  ASSERT_FALSE(l);
  EXPECT_EQ(l.error().message,
            "frame '/jointset/ankle/shank_offset' is its own parent through a "
            "loop of offset frames");
}

TEST(Osim, LongChainsOfOffsetFramesCompose) {
  // 5000 offset frames, each 1 mm along x of the one before, declared last first.
  std::string frames;
  for (int k = 4999; k >= 0; --k) {
    frames += fmt::format(
        "<PhysicalOffsetFrame name=\"f{}\"><socket_parent>{}</socket_parent><translation>0.001 0 "
        "0</translation></PhysicalOffsetFrame>\n",
        k, k == 0 ? std::string("/ground") : fmt::format("../f{}", k - 1));
  }
  const std::string text = fmt::format(
      "<OpenSimDocument Version=\"40000\"><Model name=\"chain\"><BodySet><objects><Body "
      "name=\"b\"><mass>1</mass></Body></objects></BodySet><JointSet><objects><WeldJoint "
      "name=\"w\"><socket_parent_frame>f4999</socket_parent_frame><socket_child_frame>/bodyset/b"
      "</socket_child_frame><frames>\n{}</frames></WeldJoint></objects></"
      "JointSet><MarkerSet><objects>"
      "<Marker name=\"m\"><socket_parent_frame>/bodyset/b</socket_parent_frame><location>0 1 0"
      "</location></Marker></objects></MarkerSet></Model></OpenSimDocument>",
      frames);
  auto m = parse_osim(text, "chain.osim");
  ASSERT_TRUE(m) << m.error().to_string();
  std::vector<math::RigidTransform> bodies(m->bodies().size());
  skeleton::osim_forward_kinematics(*m, m->default_coordinates(), bodies);
  std::vector<math::Vec3> markers(1);
  skeleton::osim_marker_positions(*m, bodies, markers);
  EXPECT_VECTOR_NEAR(markers[0], math::Vec3(5.0, 1.0, 0.0), 1e-9);
}

TEST(Osim, TheSameLegInTheVersion3LayoutGivesTheSameKinematics) {
  auto v4 = read_osim(test_model_path());
  auto v3 = read_osim(test::source_dir() / "tests" / "data" / "osim" / "test_leg_v3.osim");
  ASSERT_TRUE(v4);
  ASSERT_TRUE(v3) << v3.error().to_string();
  EXPECT_EQ(v3->bodies().size(), 7U);
  EXPECT_EQ(v3->joints().size(), 6U);
  ASSERT_EQ(v3->couplers().size(), 1U);
  EXPECT_TRUE(v3->couplers()[0].enforced);
  const auto& pelvis = v3->bodies()[v3->find_body("pelvis").index()];
  EXPECT_DOUBLE_EQ(pelvis.inertia(0, 1), 0.01);
  EXPECT_DOUBLE_EQ(pelvis.inertia(2, 1), 0.03);
  EXPECT_EQ(
      skeleton::osim_function_name(v3->joints()[v3->find_joint("knee")].transform[3].function),
      "SimmSpline");
  // The same coordinates by name, the same markers.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<double> q4 = v4->default_coordinates();
    for (double& v : q4) v = u(rng);
    skeleton::apply_osim_couplers(*v4, q4);
    std::vector<double> q3(v3->coordinates().size());
    for (std::size_t c = 0; c < q3.size(); ++c)
      q3[c] = q4[v4->find_coordinate(v3->coordinates()[c].name).index()];
    std::vector<math::RigidTransform> b4(v4->bodies().size());
    std::vector<math::RigidTransform> b3(v3->bodies().size());
    skeleton::osim_forward_kinematics(*v4, q4, b4);
    skeleton::osim_forward_kinematics(*v3, q3, b3);
    std::vector<math::Vec3> m4(v4->markers().size());
    std::vector<math::Vec3> m3(v3->markers().size());
    skeleton::osim_marker_positions(*v4, b4, m4);
    skeleton::osim_marker_positions(*v3, b3, m3);
    for (std::size_t m = 0; m < m3.size(); ++m) {
      EXPECT_VECTOR_NEAR(m3[m], m4[v4->find_marker(v3->markers()[m].name)], 1e-14)
          << v3->markers()[m].name;
    }
  }
}

TEST(Osim, EveryTruncationOfTheTestModelFailsCleanlyOrReads) {
  const std::string good = test_model_text();
  for (std::size_t n = 0; n < good.size(); n += 97) {
    auto m = parse_osim(std::string_view(good).substr(0, n), "cut.osim");
    if (!m) {
      EXPECT_FALSE(m.error().message.empty());
    }
  }
}

TEST(Osim, RandomEditsOfTheTestModelFailCleanlyOrGiveFiniteKinematics) {
  // A small in-process fuzz: bytes replaced, inserted or deleted at seeded random places.
  const std::string good = test_model_text();
  std::mt19937 rng(2024);
  const std::string alphabet = "<>/=\" 0123456789.-+eE_abcxyzXYZ\n";
  int read = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string text = good;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = rng() % text.size();
      const char c = alphabet[rng() % alphabet.size()];
      switch (rng() % 3) {
        case 0:
          text[at] = c;
          break;
        case 1:
          text.insert(text.begin() + static_cast<std::ptrdiff_t>(at), c);
          break;
        default:
          text.erase(at, 1 + rng() % 8);
          break;
      }
    }
    auto m = parse_osim(text, "edit.osim");
    if (!m) {
      EXPECT_FALSE(m.error().message.empty());
      continue;
    }
    ++read;
    const std::vector<double> q = m->default_coordinates();
    std::vector<math::RigidTransform> bodies(m->bodies().size());
    skeleton::osim_forward_kinematics(*m, q, bodies);
    std::vector<math::Vec3> markers(m->markers().size());
    skeleton::osim_marker_positions(*m, bodies, markers);
    for (const math::Vec3& p : markers) EXPECT_TRUE(p.allFinite());
  }
  EXPECT_GT(read, 100);  // many edits land in comments, names or numbers and still read
}

TEST(Sto, ReadsHeaderLabelsAndRows) {
  auto t = read_sto(test::source_dir() / "tests" / "data" / "osim" / "coordinates.mot");
  ASSERT_TRUE(t) << t.error().to_string();
  EXPECT_EQ(t->name, "Coordinates");
  EXPECT_TRUE(t->in_degrees);
  EXPECT_EQ(t->header_value("nRows"), "3");
  ASSERT_EQ(t->labels.size(), 4U);
  EXPECT_EQ(t->labels[1], "knee_angle");
  ASSERT_EQ(t->rows(), 3U);
  EXPECT_DOUBLE_EQ(t->at(1, 1), -45.5);
  EXPECT_DOUBLE_EQ(t->at(2, 0), 1.0);
  EXPECT_EQ(t->column("hip_flexion"), 3U);
  EXPECT_FALSE(t->column("nope"));
}

TEST(Sto, WrittenTablesReadBack) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  auto t = read_sto(data / "opensim" / "gait2354_subject01_walk" / "reference" /
                    "subject01_walk1_ik.mot");
  ASSERT_TRUE(t) << t.error().to_string();
  auto text = format_sto(*t);
  ASSERT_TRUE(text) << text.error().message;
  auto back = parse_sto(*text, "back.mot");
  ASSERT_TRUE(back) << back.error().to_string();
  EXPECT_EQ(back->name, t->name);
  EXPECT_EQ(back->in_degrees, t->in_degrees);
  EXPECT_EQ(back->labels, t->labels);
  ASSERT_EQ(back->values.size(), t->values.size());
  // The file prints 8 decimals; so does the writer: the numbers come back exactly.
  for (std::size_t i = 0; i < t->values.size(); ++i) EXPECT_EQ(back->values[i], t->values[i]) << i;
  EXPECT_EQ(back->header_value("nRows"), "73");
  // NaN survives; bad tables are refused.
  StoTable small{"x", {}, false, {"time", "a"}, {0.0, NAN}};
  auto nan_text = format_sto(small, {.decimals = 3});
  ASSERT_TRUE(nan_text);
  EXPECT_EQ(*nan_text,
            "x\nversion=1\nnRows=1\nnColumns=2\ninDegrees=no\nendheader\ntime\ta\n"
            "0.000\tNaN\n");
  EXPECT_TRUE(std::isnan(parse_sto(*nan_text)->at(0, 1)));
  small.values.push_back(1.0);
  auto ragged = format_sto(small);
  ASSERT_FALSE(ragged);
  EXPECT_EQ(ragged.error().message, "3 values do not fill rows of 2 columns");
}

TEST(Sto, BrokenTablesFailWithTheLine) {
  const auto error = [](const std::string& text) {
    auto t = parse_sto(text, "t.mot");
    return t ? std::string("(read)") : t.error().to_string();
  };
  EXPECT_EQ(error("Coordinates\nnRows=1\ntime\ta\n0\t1\n"),
            "t.mot:4: the header has no 'endheader' line (an OpenSim .sto/.mot table starts with "
            "a header that ends with one)");
  EXPECT_EQ(error("x\nendheader\ntime a\n0 1\n0.1 2 3\n"),
            "t.mot:5: this row has 3 fields; the labels name 2 columns");
  EXPECT_EQ(error("x\nendheader\ntime a\n0 1\n0.1 abc\n"), "t.mot:5:5: 'abc' is not a number");
  EXPECT_EQ(error("x\nnRows=3\nendheader\ntime a\n0 1\n"),
            "t.mot:2: the header announces 3 rows; the table has 1");
  EXPECT_EQ(error("x\nnColumns=3\nendheader\ntime a\n0 1\n"),
            "t.mot:2: the header announces 3 columns; line 4 labels 2");
  EXPECT_EQ(error("x\ninDegrees=maybe\nendheader\ntime a\n"),
            "t.mot:2: the header's inDegrees is 'maybe'; it must be yes or no");
  EXPECT_EQ(error("x\nendheader\ntime a a\n"), "t.mot:3:8: two columns are labelled 'a'");
  EXPECT_EQ(error("x\nendheader\n\n"),
            "t.mot:3: the table has no line of column labels after 'endheader'");
  // Old headers: datacolumns / datarows are checked too.
  EXPECT_EQ(error("x\ndatacolumns 2\ndatarows 2\nendheader\ntime a\n0 1\n"),
            "t.mot:3: the header announces 2 rows; the table has 1");
}

TEST(Osim, MotionFromATableConvertsDegreesOfRotationalCoordinates) {
  auto model = read_osim(test_model_path());
  ASSERT_TRUE(model);
  auto t = read_sto(test::source_dir() / "tests" / "data" / "osim" / "coordinates.mot");
  ASSERT_TRUE(t);
  const OsimMotion m = osim_motion_from_table(*model, *t);
  const std::size_t n = model->coordinates().size();
  ASSERT_EQ(m.times.size(), 3U);
  EXPECT_DOUBLE_EQ(m.times[1], 0.5);
  const auto at = [&](std::size_t row, const char* c) {
    return m.q[row * n + model->find_coordinate(c).index()];
  };
  EXPECT_DOUBLE_EQ(at(1, "knee_angle"), math::radians(-45.5));
  EXPECT_DOUBLE_EQ(at(1, "pelvis_ty"), 1.01);  // translational: metres as written
  EXPECT_DOUBLE_EQ(at(0, "hip_flexion"), math::radians(20.0));
  EXPECT_DOUBLE_EQ(at(2, "ankle_angle"), 0.1);  // absent: its default
  const double k = math::radians(-45.5);
  EXPECT_NEAR(at(1, "patella_angle"), 0.5 * (0.1 * k * k + 0.8 * k), 1e-15);  // coupled
  EXPECT_EQ(m.missing.size(), n - 3);
  EXPECT_NE(std::find(m.missing.begin(), m.missing.end(), "ankle_angle"), m.missing.end());
}

// ---- ../shared/data/opensim/gait2354_subject01_walk ----

std::filesystem::path gait_dir(const std::filesystem::path& data) {
  return data / "opensim" / "gait2354_subject01_walk";
}

TEST(OsimSharedData, BothGait2354ModelsRead) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  for (const char* file : {"gait2354_simbody.osim", "reference/subject01_simbody.osim"}) {
    auto model = read_osim(gait_dir(data) / file);
    ASSERT_TRUE(model) << model.error().to_string();
    EXPECT_EQ(model->bodies().size(), 13U) << file;  // ground + 12
    EXPECT_EQ(model->joints().size(), 12U) << file;
    EXPECT_EQ(model->coordinates().size(), 23U) << file;
    EXPECT_EQ(model->couplers().size(), 0U) << file;
    for (const auto& c : model->coordinates()) {
      const bool translation =
          c.name == "pelvis_tx" || c.name == "pelvis_ty" || c.name == "pelvis_tz";
      EXPECT_EQ(c.motion_type,
                translation ? OsimMotionType::kTranslational : OsimMotionType::kRotational)
          << c.name;
    }
  }
  auto generic = read_osim(gait_dir(data) / "gait2354_simbody.osim");
  auto scaled = read_osim(gait_dir(data) / "reference" / "subject01_simbody.osim");
  ASSERT_TRUE(generic && scaled);
  EXPECT_EQ(generic->markers().size(), 0U);
  EXPECT_EQ(scaled->markers().size(), 39U);
}

TEST(OsimSharedData, KneeTranslationsFollowTheirSplinesWithExactDerivatives) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  auto model = read_osim(gait_dir(data) / "reference" / "subject01_simbody.osim");
  ASSERT_TRUE(model) << model.error().to_string();
  for (const char* name : {"knee_r", "knee_l"}) {
    const auto& knee = model->joints()[model->find_joint(name)];
    const auto knee_angle = knee.coordinates.at(0);
    for (std::size_t a : {std::size_t{3}, std::size_t{4}}) {
      const auto& axis = knee.transform[a];
      ASSERT_EQ(axis.coordinate, knee_angle);
      ASSERT_EQ(skeleton::osim_function_name(axis.function), "SimmSpline");
      const auto& spline = std::get<skeleton::OsimSpline>(axis.function.shape);
      EXPECT_DOUBLE_EQ(axis.function.scale, 1.14724);  // the scaled model's multiplier
      for (std::size_t i = 0; i < spline.x.size(); ++i) {
        EXPECT_NEAR(skeleton::value(axis.function, spline.x[i]), 1.14724 * spline.y[i], 1e-15);
      }
      for (double t = -2.0; t <= 0.17; t += 0.01) {
        const double h = 1e-6;
        const double fd =
            (skeleton::value(axis.function, t + h) - skeleton::value(axis.function, t - h)) /
            (2 * h);
        EXPECT_NEAR(skeleton::derivative(axis.function, t), fd, 1e-9) << name << " " << t;
      }
    }
    // The tibia's origin in the femur frame moves with flexion by the splines (ty ≈ −0.45 m).
    std::vector<double> q = model->default_coordinates();
    q[knee_angle.index()] = math::radians(-60.0);
    const math::RigidTransform x_fm = skeleton::osim_joint_transform(knee, q);
    EXPECT_NEAR(x_fm.translation.y(),
                skeleton::value(knee.transform[4].function, math::radians(-60.0)), 1e-15);
    EXPECT_NEAR(x_fm.translation.y(), -0.4082 * 1.14724, 0.01);
  }
}

// Marker errors of kinema's FK of OpenSim's IK coordinates against the walking trial's markers.
struct MarkerErrors {
  double mean_rms = 0.0;  // metres
  double max_rms = 0.0;
  double max = 0.0;
  std::size_t frames = 0;
  std::vector<double> marker_sum{};  // per model marker: Σ d², and the frames counted
  std::vector<int> marker_count{};

  [[nodiscard]] double marker_rms(std::size_t m) const {
    return marker_count[m] > 0 ? std::sqrt(marker_sum[m] / marker_count[m]) : NAN;
  }
};

MarkerErrors marker_errors(const skeleton::OsimModel& model, const OsimMotion& motion,
                           const TrcData& trc) {
  const auto& traj = trc.trajectories;
  std::vector<std::ptrdiff_t> trc_index(model.markers().size(), -1);
  for (std::size_t m = 0; m < model.markers().size(); ++m) {
    const auto it = std::find(traj.markers.begin(), traj.markers.end(), model.markers()[m].name);
    if (it != traj.markers.end()) trc_index[m] = it - traj.markers.begin();
  }
  MarkerErrors e;
  e.marker_sum.assign(model.markers().size(), 0.0);
  e.marker_count.assign(model.markers().size(), 0);
  const std::size_t n = model.coordinates().size();
  std::vector<math::RigidTransform> bodies(model.bodies().size());
  std::vector<math::Vec3> markers(model.markers().size());
  for (std::size_t row = 0; row < motion.times.size(); ++row) {
    // The TRC's frame at this time (60 Hz; its own time column is rounded to milliseconds).
    const auto frame = static_cast<std::size_t>(
        std::lround((motion.times[row] - traj.times.front()) * traj.frame_rate));
    if (frame >= traj.frame_count()) continue;
    skeleton::osim_forward_kinematics(model, std::span<const double>(motion.q.data() + row * n, n),
                                      bodies);
    skeleton::osim_marker_positions(model, bodies, markers);
    double sum = 0.0;
    int count = 0;
    for (std::size_t m = 0; m < markers.size(); ++m) {
      if (trc_index[m] < 0) continue;
      const math::Vec3& measured = traj.at(frame, static_cast<std::size_t>(trc_index[m]));
      if (!measured.allFinite()) continue;
      const double d = (markers[m] - measured).norm();
      sum += d * d;
      ++count;
      e.max = std::max(e.max, d);
      e.marker_sum[m] += d * d;
      ++e.marker_count[m];
    }
    if (count == 0) continue;
    const double rms = std::sqrt(sum / count);
    e.mean_rms += rms;
    e.max_rms = std::max(e.max_rms, rms);
    ++e.frames;
  }
  if (e.frames > 0) e.mean_rms /= static_cast<double>(e.frames);
  return e;
}

TEST(OsimSharedData, OpenSimIkCoordinatesPutTheModelMarkersOnTheMeasuredOnes) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  auto model = read_osim(gait_dir(data) / "reference" / "subject01_simbody.osim");
  ASSERT_TRUE(model) << model.error().to_string();
  auto table = read_sto(gait_dir(data) / "reference" / "subject01_walk1_ik.mot");
  ASSERT_TRUE(table) << table.error().to_string();
  EXPECT_TRUE(table->in_degrees);
  auto trc = read_trc(gait_dir(data) / "subject01_walk1.trc");
  ASSERT_TRUE(trc) << trc.error().to_string();
  const OsimMotion motion = osim_motion_from_table(*model, *table);
  EXPECT_TRUE(motion.missing.empty());
  ASSERT_EQ(motion.times.size(), 73U);
  const MarkerErrors e = marker_errors(*model, motion, *trc);
  std::printf(
      "[ osim ] gait2354 walk, %zu frames: marker RMS mean %.2f mm, worst frame %.2f mm, "
      "largest marker error %.2f mm\n",
      e.frames, 1e3 * e.mean_rms, 1e3 * e.max_rms, 1e3 * e.max);
  EXPECT_EQ(e.frames, 73U);
  // What OpenSim's IK reaches on this trial (its marker errors are of this size; the data holds no
  // file of OpenSim's own marker locations to compare with exactly): 2.2 cm RMS on average, the
  // acromion markers (weight 0.5, on the single torso body) 6–8 cm off throughout.
  EXPECT_LT(e.mean_rms, 0.025);
  EXPECT_LT(e.max_rms, 0.03);
  EXPECT_LT(e.max, 0.09);
  // The markers Setup_IK.xml weighs 10 (pelvis, heels, toe tips: the ends of both legs' chains of
  // hip, spline-driven knee, ankle, subtalar and toe joints) sit within 1 cm RMS of the measured
  // (5–9 mm). Composing each joint's three rotations in the reverse order (R3 R2 R1) puts the
  // heels and toe tips 25–30 mm off: this bound tells the conventions apart.
  for (const char* name :
       {"R.ASIS", "L.ASIS", "V.Sacral", "R.Heel", "L.Heel", "R.Toe.Tip", "L.Toe.Tip"}) {
    const std::size_t m = model->find_marker(name);
    ASSERT_LT(m, model->markers().size()) << name;
    std::printf("[ osim ] %-10s RMS %.1f mm\n", name, 1e3 * e.marker_rms(m));
    EXPECT_LT(e.marker_rms(m), 0.01) << name;
  }

  // The markers' Jacobians (knee splines included) against differences at three frames of the walk.
  for (std::size_t row : {std::size_t{0}, std::size_t{36}, std::size_t{72}}) {
    const std::size_t n = model->coordinates().size();
    expect_marker_jacobians_match_differences(
        *model,
        std::vector<double>(motion.q.begin() + static_cast<std::ptrdiff_t>(row * n),
                            motion.q.begin() + static_cast<std::ptrdiff_t>((row + 1) * n)),
        2e-9);
  }

  // The test can fail: the same coordinates left in degrees, or the generic (unscaled) model's
  // markers, are far off.
  StoTable radians_as_degrees = *table;
  radians_as_degrees.in_degrees = false;
  const MarkerErrors wrong_units =
      marker_errors(*model, osim_motion_from_table(*model, radians_as_degrees), *trc);
  EXPECT_GT(wrong_units.mean_rms, 0.2);
}

}  // namespace
}  // namespace kinema::io

namespace kinema::io {
namespace {

// Pose2Sim's demo (../shared/data/multicam/pose2sim_demo): a 4.x full-body model of OpenPose
// keypoints with 20 coordinate couplers, pin, universal and weld joints, and OpenSim's IK of a
// balancing trial from triangulated keypoints.
TEST(OsimSharedData, Pose2SimModelAndItsIkResult) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto dir = data / "multicam" / "pose2sim_demo";
  const auto ik = dir / "reference_extra" / "opensim_ik_df99cfc";
  auto generic = read_osim(ik / "Model_Pose2Sim_Body25b.osim");
  ASSERT_TRUE(generic) << generic.error().to_string();
  auto model = read_osim(ik / "Model_Pose2Sim_body25b_scaled.osim");
  ASSERT_TRUE(model) << model.error().to_string();
  EXPECT_EQ(model->bodies().size(), 31U);
  EXPECT_EQ(model->joints().size(), 30U);
  EXPECT_EQ(model->coordinates().size(), 62U);
  EXPECT_EQ(model->couplers().size(), 20U);
  EXPECT_EQ(model->markers().size(), 21U);
  // OpenSim 4's motion types: the left hip's axes driven by slope −1 lines are rotational, the
  // knees' "beta" coordinates (they drive only splines) coupled — and OpenSim's .mot writes those
  // in radians although inDegrees=yes: knee_angle_r_beta equals knee_angle_r in radians.
  const auto type = [&](const char* n) {
    return model->coordinates()[model->find_coordinate(n).index()].motion_type;
  };
  EXPECT_EQ(type("hip_adduction_l"), OsimMotionType::kRotational);
  EXPECT_EQ(type("knee_angle_r_beta"), OsimMotionType::kCoupled);
  auto table = read_sto(ik / "S00_P00_T01_BalancingTrial_filt_butterworth_0-100_body25b.mot");
  ASSERT_TRUE(table) << table.error().to_string();
  const auto knee = *table->column("knee_angle_r");
  const auto beta = *table->column("knee_angle_r_beta");
  for (std::size_t row = 0; row < table->rows(); row += 9)
    EXPECT_NEAR(math::radians(table->at(row, knee)), table->at(row, beta), 1e-6) << row;

  auto trc = read_trc(dir / "S00_P00_SingleParticipant" / "S00_P00_T01_BalancingTrial" / "pose-3d" /
                      "S00_P00_T01_BalancingTrial_0-100_filt_butterworth.trc");
  ASSERT_TRUE(trc) << trc.error().to_string();
  const OsimMotion motion = osim_motion_from_table(*model, *table);
  EXPECT_TRUE(motion.missing.empty());
  const MarkerErrors e = marker_errors(*model, motion, *trc);
  std::printf(
      "[ osim ] Pose2Sim balancing, %zu frames: keypoint RMS mean %.2f mm, worst frame "
      "%.2f mm, largest %.2f mm\n",
      e.frames, 1e3 * e.mean_rms, 1e3 * e.max_rms, 1e3 * e.max);
  EXPECT_EQ(e.frames, 100U);
  // Triangulated OpenPose keypoints fit loosely (47 mm RMS; hips and heels 2–3 cm, the head's
  // keypoints, weighted 0.1, 8–9 cm): the README warns to check these residuals before trusting
  // the reference strictly. Its body-kinematics CSV is not used: its pelvis differs from the .mot's
  // own pelvis translation by (6, 4, 17) mm, so it comes from another solve or frame.
  EXPECT_LT(e.mean_rms, 0.06);
  EXPECT_LT(e.max, 0.15);
  expect_marker_jacobians_match_differences(
      *model,
      std::vector<double>(motion.q.begin(), motion.q.begin() + static_cast<std::ptrdiff_t>(
                                                                   model->coordinates().size())),
      2e-9);
}

}  // namespace
}  // namespace kinema::io
