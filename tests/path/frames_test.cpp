// Frames along paths: the lecture's claims about Frenet frames, rotation-minimising frames against
// an independent integration of their ODE, and closed forms.
#include "kinema/path/frames.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "kinema_test/matchers.hpp"

namespace kinema::path {
namespace {

using math::Vec3;

std::vector<double> uniform_s(const ArcLength& a, std::size_t n) {
  std::vector<double> s(n);
  for (std::size_t i = 0; i < n; ++i)
    s[i] = a.total() * static_cast<double>(i) / static_cast<double>(n - 1);
  return s;
}

Vec3 axis(const PathFrame& f, int i) { return f.rotation.toRotationMatrix().col(i); }

TEST(Frenet, CircleHasTheClosedFormFrame) {
  const double r = 2.0;
  const ArcLength a =
      ArcLength::build(Curve::arc(Vec3::Zero(), r, Vec3::UnitX(), Vec3::UnitY(), 3.0).value())
          .value();
  const auto frames = frenet_frames(a, uniform_s(a, 50));
  for (const PathFrame& f : frames) {
    const double angle = f.s / r;
    const Vec3 radial(std::cos(angle), std::sin(angle), 0.0);
    EXPECT_NEAR(f.curvature, 1.0 / r, 1e-12);
    EXPECT_VECTOR_NEAR(axis(f, 2), Vec3(-std::sin(angle), std::cos(angle), 0),
                       1e-12);                             // z: tangent
    EXPECT_VECTOR_NEAR(axis(f, 0), Vec3::UnitZ(), 1e-12);  // x: binormal
    EXPECT_VECTOR_NEAR(axis(f, 1), radial, 1e-12);         // y = z × x = −N
    EXPECT_EQ(f.flags, 0u);
  }
}

TEST(Frenet, HelixHasConstantCurvatureAndItsKnownFrame) {
  // The exact helix (a cos u, a sin u, b u): κ = a / (a² + b²), and the Frenet frame is known in
  // closed form: T = (−a sin u, a cos u, b)/c, N = −(cos u, sin u, 0), B = (b sin u, −b cos u,
  // a)/c.
  const double a = 1.0, b = 0.3, c = std::sqrt(a * a + b * b);
  const Curve helix =
      Curve::helix(Vec3::Zero(), a, Vec3::UnitX(), Vec3::UnitY(), 2 * math::kPi * b, 10.0).value();
  const ArcLength path = ArcLength::build(helix).value();
  EXPECT_NEAR(path.total(), 10.0 * c, 1e-9 * 10.0 * c);
  const auto frames = frenet_frames(path, uniform_s(path, 200));
  for (const PathFrame& f : frames) {
    const double u = f.u;
    EXPECT_NEAR(f.curvature, a / (c * c), 1e-12);
    EXPECT_VECTOR_NEAR(f.position, Vec3(a * std::cos(u), a * std::sin(u), b * u), 1e-12);
    EXPECT_VECTOR_NEAR(axis(f, 2), Vec3(-a * std::sin(u), a * std::cos(u), b) / c, 1e-12);  // T
    EXPECT_VECTOR_NEAR(axis(f, 1), Vec3(std::cos(u), std::sin(u), 0), 1e-12);  // −N, outwards
    EXPECT_VECTOR_NEAR(axis(f, 0), Vec3(b * std::sin(u), -b * std::cos(u), a) / c, 1e-12);  // B
    EXPECT_EQ(f.flags, 0u);
  }
  // Torsion b / c² from the frames: dB/ds = −τ N, so the binormal turns at rate τ (|B₀ × B₁| / h).
  const double h = 1e-4, s0[2] = {3.0, 3.0 + h};
  const auto pair = frenet_frames(path, s0);
  EXPECT_NEAR(axis(pair[0], 0).cross(axis(pair[1], 0)).norm() / h, b / (c * c), 1e-8);
  EXPECT_FALSE(Curve::helix(Vec3::Zero(), 0.0, Vec3::UnitX(), Vec3::UnitY(), 1.0, 1.0).has_value());
  EXPECT_FALSE(Curve::helix(Vec3::Zero(), 1.0, Vec3::UnitX(), Vec3::UnitX(), 1.0, 1.0).has_value());
}

TEST(Frenet, StraightSpansAreUndefinedAndInterpolatedAboutTheTangent) {
  // A quarter circle in the xy-plane, a straight line along +y, and a quarter circle turning up
  // out of that plane: the binormal must turn by 90° about the tangent across the straight span.
  const double w = std::sqrt(0.5);
  const Curve path =
      Curve::nurbs(2, {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {1, 2, 0}, {1, 3, 0}, {1, 4, 0}, {1, 4, 1}},
                   {1, w, 1, 1, 1, w, 1}, {0, 0, 0, 1, 1, 2, 2, 3, 3, 3})
          .value();
  const ArcLength a = ArcLength::build(path).value();
  const auto frames = frenet_frames(a, uniform_s(a, 400));
  std::size_t straight = 0;
  for (const PathFrame& f : frames) {
    if ((f.flags & kFrameStraight) == 0) continue;
    ++straight;
    EXPECT_NEAR(f.curvature, 0.0, 1e-9);
    EXPECT_VECTOR_NEAR(axis(f, 2), Vec3::UnitY(), 1e-9);  // the shared tangent
  }
  EXPECT_GT(straight, 50u);
  const auto first = std::find_if(frames.begin(), frames.end(), [](const PathFrame& f) {
    return (f.flags & kFrameStraight) != 0;
  });
  const auto last = std::find_if(frames.rbegin(), frames.rend(), [](const PathFrame& f) {
    return (f.flags & kFrameStraight) != 0;
  });
  EXPECT_VECTOR_NEAR(axis(*(first - 1), 0), Vec3::UnitZ(),
                     1e-9);  // before the span: the first arc's binormal
  EXPECT_VECTOR_NEAR(axis(*(last - 1), 0), Vec3::UnitX(), 1e-9);  // after it: the second arc's
  // Through the span the frame turns smoothly about the tangent: no sample-to-sample jump.
  const FrameQuality q = measure_frames(frames);
  EXPECT_EQ(q.flips, 0u);
  EXPECT_LT(q.max_angular_step, 0.1);
}

// The lecture's two-circle path: two quarter circles of opposite turn, tangent-continuous at the
// join, where the curvature vector reverses.
Curve two_circles(double r) {
  const double w = std::sqrt(0.5);
  return Curve::nurbs(2, {{0, 0, 0}, {r, 0, 0}, {r, r, 0}, {r, 2 * r, 0}, {2 * r, 2 * r, 0}},
                      {1, w, 1, w, 1}, {0, 0, 0, 1, 1, 2, 2, 2})
      .value();
}

TEST(Frenet, FlipsOnTheTwoCirclePathWhereRmfDoesNot) {
  const ArcLength a = ArcLength::build(two_circles(1.0)).value();
  const auto s = uniform_s(a, 101);
  const auto frenet = frenet_frames(a, s);
  const FrameQuality fq = measure_frames(frenet);
  ASSERT_EQ(fq.flips, 1u);
  EXPECT_NEAR(fq.flip_positions[0], a.total() / 2, a.total() / 100 + 1e-12);  // at the join
  std::size_t jumps = 0;
  for (const PathFrame& f : frenet) jumps += (f.flags & kFrameCurvatureJump) != 0 ? 1 : 0;
  EXPECT_EQ(jumps, 1u);
  const auto rmf = rotation_minimising_frames(a, s);
  const FrameQuality rq = measure_frames(rmf);
  EXPECT_EQ(rq.flips, 0u);
  EXPECT_LT(rq.max_angular_step, 0.05);
  EXPECT_NEAR(rq.twist, 0.0, 1e-9);  // a planar path: no twist at all
}

// dr/du = −(r · dt/du) t, integrated by RK4 on a fine grid that steps onto the curve's breaks
// (where the right-hand side may jump), against double reflection at 500 samples.
double rmf_ode_mismatch(const Curve& c) {
  const ArcLength a = ArcLength::build(c).value();
  const auto s = uniform_s(a, 500);
  const auto frames = rotation_minimising_frames(a, s, {.initial_up = Vec3::UnitZ()});
  const auto derivative = [&](double u, const Vec3& r) {
    const CurvePoint p = c.evaluate(u);
    const double speed = p.d1.norm();
    const Vec3 t = p.d1 / speed;
    const Vec3 dt = (p.d2 - p.d2.dot(t) * t) / speed;
    return Vec3(-r.dot(dt) * t);
  };
  const auto rk4 = [&](double from, double to, Vec3 r) {
    const int steps = std::max(1, static_cast<int>(std::ceil((to - from) / 1e-4)));
    const double h = (to - from) / steps;
    // Evaluate just inside [from, to], so a break at either end belongs to this piece.
    const double inside = 1e-12;
    double u = from;
    for (int k = 0; k < steps; ++k) {
      const double u0 = std::max(u, from + inside), u1 = std::min(u + h, to - inside),
                   um = u + h / 2;
      const Vec3 k1 = derivative(u0, r), k2 = derivative(um, r + h / 2 * k1);
      const Vec3 k3 = derivative(um, r + h / 2 * k2), k4 = derivative(u1, r + h * k3);
      r += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      u += h;
    }
    return r;
  };
  const Vec3 t0 = c.evaluate(0).d1.normalized();
  Vec3 r = (Vec3::UnitZ() - Vec3::UnitZ().dot(t0) * t0).normalized();
  double u = 0.0, worst = 0.0;
  const auto breaks = c.breaks();
  for (std::size_t next = 1; next < frames.size(); ++next) {
    const double target = frames[next].u;
    for (double b : breaks) {
      if (b > u && b < target) {
        r = rk4(u, b, r);
        u = b;
      }
    }
    r = rk4(u, target, r);
    u = target;
    worst = std::max(worst, (axis(frames[next], 1) - r.normalized()).norm());
  }
  for (const PathFrame& f : frames) EXPECT_NEAR(axis(f, 1).dot(axis(f, 2)), 0.0, 1e-12);
  return worst;
}

TEST(Rmf, MatchesAnIndependentIntegrationOfItsOde) {
  const std::vector<Vec3> p{{0, 0, 0}, {1, 1, 0}, {2, 0, 1}, {3, -1, 0}, {4, 0, -1}, {5, 1, 1}};
  // A C² cubic B-spline: fourth order, so 500 samples agree closely.
  EXPECT_LT(rmf_ode_mismatch(Curve::bspline(p).value()), 1e-6);
  // A centripetal Catmull-Rom curve is only C¹ (its speed in u jumps at the points): third order.
  EXPECT_LT(rmf_ode_mismatch(Curve::catmull_rom(p, CatmullRomKind::kCentripetal).value()), 1e-5);
}

TEST(Rmf, CloseTwistMakesClosedPathsClose) {
  // A closed, non-planar loop: plain RMF comes back twisted; the correction spreads that out.
  std::vector<Vec3> pts;
  for (int i = 0; i < 12; ++i) {
    const double a = i * math::kTwoPi / 12;
    pts.emplace_back(std::cos(a), std::sin(a),
                     0.5 * std::sin(a) + 0.4 * std::cos(3 * a) + 0.2 * std::sin(2 * a));
  }
  const Curve loop = Curve::catmull_rom(pts, CatmullRomKind::kCentripetal, true).value();
  const ArcLength a = ArcLength::build(loop).value();
  const auto s = uniform_s(a, 400);
  const auto open = rotation_minimising_frames(a, s);
  const auto closed = rotation_minimising_frames(a, s, {.close_twist = true});
  EXPECT_GT(axis(open.front(), 1).dot(axis(open.back(), 1)), -2.0);  // (any value)
  const double mismatch_open = (axis(open.front(), 1) - axis(open.back(), 1)).norm();
  const double mismatch_closed = (axis(closed.front(), 1) - axis(closed.back(), 1)).norm();
  EXPECT_GT(mismatch_open, 1e-3);
  EXPECT_LT(mismatch_closed, 1e-9);
}

}  // namespace
}  // namespace kinema::path

namespace kinema::path {
namespace {

TEST(Banking, LeansIntoTheTurnByTheCoordinatedTurnAngle) {
  const double r = 10.0, v = 5.0;
  const ArcLength a =
      ArcLength::build(
          Curve::arc(math::Vec3::Zero(), r, math::Vec3::UnitX(), math::Vec3::UnitY(), 2.0).value())
          .value();
  const auto s = uniform_s(a, 30);
  const std::vector<double> speeds(s.size(), v);
  const double phi = std::atan(v * v / (r * 9.81));
  for (double gain : {1.0, -1.0}) {
    auto frames = rotation_minimising_frames(a, s, {.initial_up = math::Vec3::UnitZ()});
    bank_frames(a, frames, speeds, {.gain = gain});
    for (const PathFrame& f : frames) {
      const math::Vec3 inwards = -f.position / r;
      EXPECT_NEAR(axis(f, 1).dot(math::Vec3::UnitZ()), std::cos(phi), 1e-9);
      EXPECT_NEAR(axis(f, 1).dot(inwards), gain * std::sin(phi), 1e-9);
      EXPECT_VECTOR_NEAR(axis(f, 2), (a.curve().evaluate(f.u).d1.normalized()),
                         1e-12);  // still forward
    }
  }
  EXPECT_TRUE(BankingOptions{}.validate());
  EXPECT_FALSE((BankingOptions{.gravity = 0.0}).validate());
  EXPECT_FALSE((BankingOptions{.limit_rad = -0.1}).validate());
  EXPECT_FALSE((BankingOptions{.smoothing = -1.0}).validate());
  // The limit caps it; smoothing spreads the step where the turn reverses.
  auto capped = rotation_minimising_frames(a, s, {.initial_up = math::Vec3::UnitZ()});
  bank_frames(a, capped, std::vector<double>(s.size(), 100.0), {.limit_rad = 0.2});
  EXPECT_NEAR(std::acos(axis(capped[5], 1).dot(math::Vec3::UnitZ())), 0.2, 1e-9);
  const ArcLength s_path = ArcLength::build(two_circles(5.0)).value();
  const auto ss = uniform_s(s_path, 200);
  auto sharp = rotation_minimising_frames(s_path, ss, {.initial_up = math::Vec3::UnitZ()});
  auto smooth = sharp;
  bank_frames(s_path, sharp, std::vector<double>(ss.size(), 6.0));
  bank_frames(s_path, smooth, std::vector<double>(ss.size(), 6.0), {.smoothing = 1.0});
  EXPECT_LT(measure_frames(smooth).max_angular_step, 0.5 * measure_frames(sharp).max_angular_step);
}

}  // namespace
}  // namespace kinema::path
