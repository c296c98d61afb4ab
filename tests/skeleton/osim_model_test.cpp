// OpenSim model types: the functions against closed forms (a cubic and a parabola reproduced by the
// Forsythe–Malcolm–Moler spline, polynomials, lines) and finite differences, the spatial transform
// against explicit rotation matrices, FK of a two-body chain in closed form, and build's refusals.
#include "kinema/skeleton/osim_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "kinema_test/matchers.hpp"

namespace kinema::skeleton {
namespace {

double cubic(double x) { return 2.0 * x * x * x - x * x + 0.5 * x - 1.0; }
double cubic_slope(double x) { return 6.0 * x * x - 2.0 * x + 0.5; }

TEST(OsimFunction, SplineReproducesACubicExactly) {
  // The FMM end conditions match the third derivative of the cubic through the end knots, so a
  // cubic is reproduced everywhere between the knots (a natural spline would not be: f'' ≠ 0 at
  // the ends). Non-uniform knots.
  std::vector<double> x = {-1.0, -0.7, -0.1, 0.3, 0.35, 1.2, 2.0};
  std::vector<double> y;
  for (double v : x) y.push_back(cubic(v));
  for (OsimSplineKind kind : {OsimSplineKind::kSimmSpline, OsimSplineKind::kNaturalCubicSpline}) {
    auto s = make_osim_spline(x, y, kind);
    ASSERT_TRUE(s) << s.error().message;
    const OsimFunction f{*s};
    for (double t = -1.0; t <= 2.0; t += 0.0137) {
      EXPECT_NEAR(value(f, t), cubic(t), 1e-12) << t;
      EXPECT_NEAR(derivative(f, t), cubic_slope(t), 1e-11) << t;
    }
    // Outside: the tangent line at the end knot.
    EXPECT_NEAR(value(f, -1.5), cubic(-1.0) - 0.5 * cubic_slope(-1.0), 1e-12);
    EXPECT_NEAR(derivative(f, 3.0), cubic_slope(2.0), 1e-11);
    EXPECT_NEAR(value(f, 3.0), cubic(2.0) + cubic_slope(2.0), 1e-11);
  }
}

TEST(OsimFunction, ThreeKnotsGiveTheParabolaAndTwoTheLine) {
  // Three knots: zero end third derivatives make it the parabola through them.
  const auto parabola = [](double t) { return 3.0 * t * t - 2.0 * t + 0.25; };
  auto s3 = make_osim_spline({-1.0, 0.5, 2.0}, {parabola(-1.0), parabola(0.5), parabola(2.0)},
                             OsimSplineKind::kSimmSpline);
  ASSERT_TRUE(s3);
  for (double t = -1.0; t <= 2.0; t += 0.1) {
    EXPECT_NEAR(value(OsimFunction{*s3}, t), parabola(t), 1e-12);
    EXPECT_NEAR(derivative(OsimFunction{*s3}, t), 6.0 * t - 2.0, 1e-12);
  }
  auto s2 = make_osim_spline({1.0, 3.0}, {2.0, 6.0}, OsimSplineKind::kSimmSpline);
  ASSERT_TRUE(s2);
  EXPECT_DOUBLE_EQ(value(OsimFunction{*s2}, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(derivative(OsimFunction{*s2}, 2.5), 2.0);
}

TEST(OsimFunction, SplineInterpolatesIsTwiceContinuousAndItsDerivativeIsExact) {
  // The gait2354 knee's tx spline (knots from its .osim file, y in metres).
  const std::vector<double> x = {-2.0944,   -1.74533, -1.39626, -1.0472,  -0.698132, -0.349066,
                                 -0.174533, 0.197344, 0.337395, 0.490178, 1.52146,   2.0944};
  const std::vector<double> y = {-0.0032, 0.00179,   0.00411,   0.0041,    0.00212,   -0.001,
                                 -0.0031, -0.005227, -0.005435, -0.005574, -0.005435, -0.00525};
  auto s = make_osim_spline(x, y, OsimSplineKind::kSimmSpline);
  ASSERT_TRUE(s);
  const OsimFunction f{*s, 1.14724, true};
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(value(f, x[i]), 1.14724 * y[i], 1e-15);
  for (std::size_t i = 1; i + 1 < x.size(); ++i) {
    // f' and f'' from both sides of an interior knot.
    const double h = 1e-7;
    const double left_slope = derivative(f, x[i] - h);
    const double right_slope = derivative(f, x[i] + h);
    EXPECT_NEAR(left_slope, right_slope, 1e-8) << i;
    const double left_curve = (derivative(f, x[i] - h) - derivative(f, x[i] - 2 * h)) / h;
    const double right_curve = (derivative(f, x[i] + 2 * h) - derivative(f, x[i] + h)) / h;
    EXPECT_NEAR(left_curve, right_curve, 1e-4 * (1.0 + std::abs(left_curve))) << i;
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  for (int k = 0; k < 200; ++k) {
    const double t = u(rng);
    const double h = 1e-6;
    const double fd = (value(f, t + h) - value(f, t - h)) / (2 * h);
    EXPECT_NEAR(derivative(f, t), fd, 1e-8) << t;
  }
}

TEST(OsimFunction, LinesPolynomialsPiecewiseLinesAndMultipliers) {
  const OsimFunction line{OsimLinear{2.5, -1.0}};
  EXPECT_DOUBLE_EQ(value(line, 2.0), 4.0);
  EXPECT_DOUBLE_EQ(derivative(line, 2.0), 2.5);
  // 0.5 x³ − 2 x + 3, times 2.
  const OsimFunction poly{OsimPolynomial{{0.5, 0.0, -2.0, 3.0}}, 2.0, true};
  for (double t : {-1.5, 0.0, 0.7, 2.0}) {
    EXPECT_NEAR(value(poly, t), 2.0 * (0.5 * t * t * t - 2.0 * t + 3.0), 1e-14);
    EXPECT_NEAR(derivative(poly, t), 2.0 * (1.5 * t * t - 2.0), 1e-14);
  }
  auto pieces = make_osim_piecewise_linear({0.0, 1.0, 3.0}, {1.0, 3.0, 2.0});
  ASSERT_TRUE(pieces);
  const OsimFunction p{*pieces};
  EXPECT_DOUBLE_EQ(value(p, 0.5), 2.0);
  EXPECT_DOUBLE_EQ(value(p, 2.0), 2.5);
  EXPECT_DOUBLE_EQ(value(p, -1.0), -1.0);  // the first segment continued
  EXPECT_DOUBLE_EQ(value(p, 5.0), 1.0);    // the last segment continued
  EXPECT_DOUBLE_EQ(derivative(p, 2.0), -0.5);
  EXPECT_DOUBLE_EQ(derivative(OsimFunction{OsimConstant{4.0}}, 1.0), 0.0);
  EXPECT_EQ(osim_function_name(poly), "PolynomialFunction");
  EXPECT_EQ(osim_function_name(p), "PiecewiseLinearFunction");
}

TEST(OsimFunction, BadKnotsAreRefusedWithASentence) {
  auto a = make_osim_spline({0.0, 1.0}, {0.0}, OsimSplineKind::kSimmSpline);
  ASSERT_FALSE(a);
  EXPECT_EQ(a.error().message, "a SimmSpline needs as many y values as x values (x has 2, y 1)");
  auto b = make_osim_spline({0.0}, {0.0}, OsimSplineKind::kNaturalCubicSpline);
  ASSERT_FALSE(b);
  EXPECT_EQ(b.error().message, "a NaturalCubicSpline needs at least 2 points, it has 1");
  auto c = make_osim_piecewise_linear({0.0, 2.0, 1.0}, {0.0, 0.0, 0.0});
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().message,
            "a PiecewiseLinearFunction needs strictly increasing x; x[3] = 1 follows x[2] = 2");
  auto d = make_osim_spline({0.0, NAN}, {0.0, 0.0}, OsimSplineKind::kSimmSpline);
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().message, "a SimmSpline has a value that is not finite at point 2");
}

// A chain ground → a (custom joint: three rotations and a translation) → b (pin about z), with
// offset frames, and a marker on b.
OsimModelDesc two_body_chain() {
  OsimModelDesc d;
  d.name = "chain";
  d.bodies = {{"ground"}, {"a", 2.0}, {"b", 1.0}};
  const math::Quat tilt(Eigen::AngleAxisd(0.3, math::Vec3(1, 2, 3).normalized()));
  d.frames = {{"ground", "/ground", OsimBodyId{0}, {}},
              {"a", "/bodyset/a", OsimBodyId{1}, {}},
              {"b", "/bodyset/b", OsimBodyId{2}, {}},
              {"ground_offset",
               "/jointset/j1/ground_offset",
               OsimBodyId{0},
               {tilt, math::Vec3(0.1, 0.2, 0.3)}},
              {"a_end",
               "/jointset/j2/a_end",
               OsimBodyId{1},
               {math::Quat::Identity(), math::Vec3(0.0, -0.5, 0.0)}},
              {"b_top",
               "/jointset/j2/b_top",
               OsimBodyId{2},
               {math::Quat::Identity(), math::Vec3(0.0, 0.1, 0.0)}}};
  d.coordinates = {{"r1"}, {"r2"}, {"r3"}, {"slide", OsimMotionType::kTranslational}, {"pin"}};
  OsimJoint j1;
  j1.name = "j1";
  j1.parent_frame = OsimFrameId{3};
  j1.child_frame = OsimFrameId{1};
  const math::Vec3 a1 = math::Vec3(0.0, 0.0, 1.0);
  const math::Vec3 a2 = math::Vec3(1.0, 0.2, 0.0).normalized();
  const math::Vec3 a3 = math::Vec3(0.0, 1.0, 0.4).normalized();
  j1.transform[0] = {a1, OsimCoordinateId{0}, {OsimLinear{}}};
  j1.transform[1] = {a2, OsimCoordinateId{1}, {OsimLinear{}}};
  j1.transform[2] = {a3, OsimCoordinateId{2}, {OsimLinear{2.0, 0.1}}};
  j1.transform[4] = {math::Vec3::UnitY(), OsimCoordinateId{3}, {OsimLinear{}}};
  j1.transform[5] = {math::Vec3::UnitZ(), {}, {OsimConstant{0.05}}};
  j1.coordinates = {OsimCoordinateId{0}, OsimCoordinateId{1}, OsimCoordinateId{2},
                    OsimCoordinateId{3}};
  OsimJoint j2;
  j2.name = "j2";
  j2.type = OsimJointType::kPin;
  j2.parent_frame = OsimFrameId{4};
  j2.child_frame = OsimFrameId{5};
  j2.transform[0] = {math::Vec3::UnitZ(), OsimCoordinateId{4}, {OsimLinear{}}};
  j2.transform[1].axis = math::Vec3::UnitX();
  j2.transform[2].axis = math::Vec3::UnitY();
  j2.coordinates = {OsimCoordinateId{4}};
  d.joints = {j2, j1};  // child first: build orders them
  d.markers = {{"tip", OsimFrameId{2}, math::Vec3(0.0, -0.3, 0.02)}};
  return d;
}

math::Mat3 rot(const math::Vec3& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

TEST(OsimModel, ForwardKinematicsMatchesTheClosedForm) {
  auto model = OsimModel::build(two_body_chain());
  ASSERT_TRUE(model) << model.error().message;
  ASSERT_EQ(model->joints()[0].name, "j1");
  EXPECT_EQ(model->coordinates()[4].joint, 1U);
  const std::vector<double> q = {0.4, -0.7, 0.25, 0.12, 1.1};
  std::vector<math::RigidTransform> bodies(3);
  osim_forward_kinematics(*model, q, bodies);
  // By hand with 3 × 3 matrices: X_FM = [R1 R2 R3, 0.12 y + 0.05 z].
  const math::Vec3 a2 = math::Vec3(1.0, 0.2, 0.0).normalized();
  const math::Vec3 a3 = math::Vec3(0.0, 1.0, 0.4).normalized();
  const math::Mat3 r_fm = rot(math::Vec3::UnitZ(), 0.4) * rot(a2, -0.7) * rot(a3, 2.0 * 0.25 + 0.1);
  const math::Vec3 p_fm(0.0, 0.12, 0.05);
  const math::Mat3 r_tilt = rot(math::Vec3(1, 2, 3).normalized(), 0.3);
  const math::Mat3 r_a = r_tilt * r_fm;
  const math::Vec3 p_a = math::Vec3(0.1, 0.2, 0.3) + r_tilt * p_fm;
  EXPECT_VECTOR_NEAR(bodies[1].rotation.toRotationMatrix(), r_a, 1e-14);
  EXPECT_VECTOR_NEAR(bodies[1].translation, p_a, 1e-14);
  // b: a_end · Rz(1.1) · b_top⁻¹.
  const math::Mat3 r_b = r_a * rot(math::Vec3::UnitZ(), 1.1);
  const math::Vec3 p_b = p_a + r_a * math::Vec3(0, -0.5, 0) - r_b * math::Vec3(0, 0.1, 0);
  EXPECT_VECTOR_NEAR(bodies[2].rotation.toRotationMatrix(), r_b, 1e-14);
  EXPECT_VECTOR_NEAR(bodies[2].translation, p_b, 1e-14);
  std::vector<math::Vec3> markers(1);
  osim_marker_positions(*model, bodies, markers);
  EXPECT_VECTOR_NEAR(markers[0], p_b + r_b * math::Vec3(0.0, -0.3, 0.02), 1e-14);
  EXPECT_TRUE(bodies[0].translation.isZero());
}

TEST(OsimModel, PointJacobianIsTheClosedFormForAPin) {
  // Point on b: only the pin and j1's coordinates move it; the pin column is z_G × (p − pin
  // origin).
  auto model = OsimModel::build(two_body_chain());
  ASSERT_TRUE(model);
  const std::vector<double> q = {0.4, -0.7, 0.25, 0.12, 1.1};
  std::vector<math::RigidTransform> bodies(3);
  osim_forward_kinematics(*model, q, bodies);
  Eigen::Matrix<double, 3, Eigen::Dynamic> jacobian(3, 5);
  osim_marker_jacobian(*model, q, bodies, 0, jacobian);
  const math::RigidTransform ground_from_a_end = bodies[1] * model->frames()[4].body_from_frame;
  const math::Vec3 axis = ground_from_a_end.rotation * math::Vec3::UnitZ();
  const math::Vec3 tip = bodies[2].apply(math::Vec3(0.0, -0.3, 0.02));
  EXPECT_VECTOR_NEAR(jacobian.col(4), axis.cross(tip - ground_from_a_end.translation), 1e-14);
  // The slide along F's y (F = the tilted ground offset).
  const math::Vec3 slide = model->frames()[3].body_from_frame.rotation * math::Vec3::UnitY();
  EXPECT_VECTOR_NEAR(jacobian.col(3), slide, 1e-14);
  // A point on a does not move with the pin.
  osim_point_jacobian(*model, q, bodies, OsimBodyId{1}, math::Vec3(0.1, 0.0, 0.0), jacobian);
  EXPECT_TRUE(jacobian.col(4).isZero());
  EXPECT_EQ(model->parent_joint(OsimBodyId{0}), 2U);
  EXPECT_EQ(model->parent_joint(OsimBodyId{2}), 1U);
}

TEST(OsimModel, CouplersDriveTheDependentCoordinate) {
  OsimModelDesc d = two_body_chain();
  d.couplers = {{"pin_follows_r1",
                 true,
                 OsimCoordinateId{0},
                 OsimCoordinateId{4},
                 {OsimPolynomial{{1.0, 0.0, 0.5}}},
                 2.0}};
  d.coordinates[0].default_value = 0.3;
  auto model = OsimModel::build(d);
  ASSERT_TRUE(model) << model.error().message;
  const auto q = model->default_coordinates();
  EXPECT_DOUBLE_EQ(q[4], 2.0 * (0.3 * 0.3 + 0.5));
  std::vector<double> v = {-1.0, 0, 0, 0, 7.0};
  apply_osim_couplers(*model, v);
  EXPECT_DOUBLE_EQ(v[4], 3.0);
}

TEST(OsimModel, BuildRefusesBrokenModelsNamingTheCulprit) {
  const auto message = [](OsimModelDesc d) {
    auto m = OsimModel::build(std::move(d));
    return m ? std::string("(built)") : m.error().message;
  };
  {
    OsimModelDesc d = two_body_chain();
    d.joints[1].transform[2].axis = d.joints[1].transform[0].axis;
    EXPECT_EQ(message(d), "joint 'j1': rotation axes 1 and 3 are collinear");
  }
  {
    OsimModelDesc d = two_body_chain();
    d.joints[0].parent_frame = OsimFrameId{0};
    d.joints[0].child_frame = OsimFrameId{1};
    EXPECT_EQ(message(d), "body 'a' is the child of both 'j2' and 'j1'");
  }
  {
    OsimModelDesc d = two_body_chain();
    d.joints[1].parent_frame = OsimFrameId{5};  // j1: b → a while j2: a → b
    EXPECT_EQ(message(d), "joint 'j2' is part of a loop of joints");
  }
  {
    OsimModelDesc d = two_body_chain();
    d.joints[1].transform[3].axis = math::Vec3(2.0, 0.0, 0.0);
    EXPECT_EQ(message(d), "joint 'j1': transform axis 4 is not a unit vector");
  }
  {
    OsimModelDesc d = two_body_chain();
    d.coordinates[3].range = {1.0, -1.0};
    EXPECT_EQ(message(d), "coordinate 'slide' has its range's lower end 1 above its upper end -1");
  }
  {
    OsimModelDesc d = two_body_chain();
    d.bodies.push_back({"loose"});
    EXPECT_EQ(message(d), "body 'loose' is attached to nothing (no joint has it as child)");
  }
  {
    OsimModelDesc d = two_body_chain();
    d.markers.push_back({"tip", OsimFrameId{1}});
    EXPECT_EQ(message(d), "two markers are called 'tip'");
  }
  {
    OsimModelDesc d = two_body_chain();
    d.joints[0].coordinates.push_back(OsimCoordinateId{0});
    EXPECT_EQ(message(d), "coordinate 'r1' of joint 'j2' drives none of its axes");
  }
}

}  // namespace
}  // namespace kinema::skeleton
