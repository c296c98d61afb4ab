#include "kinema/fit/marker_ik.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "kinema_test/allocations.hpp"
#include "synthetic_leg.hpp"

KINEMA_TEST_COUNT_MALLOC()

namespace kinema::fit {
namespace {

using skeleton::OsimBodyId;
using skeleton::OsimCoordinateId;
using skeleton::OsimFrameId;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using namespace test_leg;  // NOLINT(google-build-using-namespace): the shared fixture

// The objective written out, independently of the solver.
double objective(const skeleton::OsimModel& model, const std::vector<double>& q,
                 const std::vector<math::Vec3>& measured, const MarkerIkOptions& options) {
  const std::vector<math::Vec3> x = markers_at(model, q);
  double f = 0.0;
  for (std::size_t m = 0; m < x.size(); ++m) {
    if (!measured[m].allFinite()) continue;
    const double w = options.marker_weights.empty() ? 1.0 : options.marker_weights[m];
    f += w * (x[m] - measured[m]).squaredNorm();
  }
  for (const IkCoordinateTask& t : options.coordinate_tasks) {
    f += t.weight * std::pow(q[t.coordinate.index()] - t.target, 2);
  }
  return f;
}

TEST(MarkerIk, RecoversAPoseFromItsMarkersStartingAtTheDefaultPose) {
  const Leg leg = make_leg();
  const std::vector<double> truth = stride_pose(leg);
  const std::vector<math::Vec3> measured = markers_at(leg.model, truth);
  const MarkerIkOptions options;
  ASSERT_TRUE(options.validate(leg.model));
  MarkerIkScratch scratch = make_marker_ik_scratch(leg.model, options);
  std::vector<double> q = leg.model.default_coordinates();
  const MarkerIkFrame r = solve_marker_ik_frame(leg.model, measured, q, options, scratch);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.iterations, 40);
  EXPECT_EQ(r.markers_used, leg.model.markers().size());
  EXPECT_LT(r.max_error, 1e-9);
  for (std::size_t c = 0; c < q.size(); ++c) {
    EXPECT_NEAR(q[c], truth[c], 1e-7) << leg.model.coordinates()[c].name;
  }
  // The locked coordinate kept its value; the coupled one follows its independent coordinate.
  EXPECT_EQ(q[leg.hip_rotation], 0.1);
  EXPECT_NEAR(q[leg.mtp], 0.5 * (1.5 * q[leg.ankle] * q[leg.ankle] + 2.0 * q[leg.ankle] + 0.1),
              1e-15);
}

TEST(MarkerIk, MissingMarkersDropOutAndWeightsCount) {
  const Leg leg = make_leg();
  const std::vector<double> truth = stride_pose(leg);
  std::vector<math::Vec3> measured = markers_at(leg.model, truth);
  measured[1] = math::Vec3::Constant(kNaN);
  measured[9] = math::Vec3::Constant(kNaN);
  // A wrong marker with weight 0 changes nothing.
  measured[5] += math::Vec3(0.3, 0.0, 0.0);
  MarkerIkOptions options;
  options.marker_weights.assign(leg.model.markers().size(), 2.0);
  options.marker_weights[5] = 0.0;
  MarkerIkScratch scratch = make_marker_ik_scratch(leg.model, options);
  std::vector<double> q = leg.model.default_coordinates();
  const MarkerIkFrame r = solve_marker_ik_frame(leg.model, measured, q, options, scratch);
  EXPECT_EQ(r.markers_used, leg.model.markers().size() - 3);
  EXPECT_LT(r.max_error, 1e-9);
  for (std::size_t c = 0; c < q.size(); ++c) EXPECT_NEAR(q[c], truth[c], 1e-7);
}

// A coordinate task against its closed form: with noisy markers the optimum moves; the solver's
// q must be stationary for the whole objective (finite differences of the independent objective).
TEST(MarkerIk, TheSolutionIsStationaryForMarkersAndCoordinateTasks) {
  const Leg leg = make_leg();
  std::vector<math::Vec3> measured = markers_at(leg.model, stride_pose(leg));
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (math::Vec3& p : measured) p += math::Vec3(noise(rng), noise(rng), noise(rng));
  MarkerIkOptions options;
  options.coordinate_tasks.push_back(
      {.coordinate = OsimCoordinateId(static_cast<int>(leg.ankle)), .weight = 0.05, .target = 0.0});
  MarkerIkScratch scratch = make_marker_ik_scratch(leg.model, options);
  std::vector<double> q = leg.model.default_coordinates();
  const MarkerIkFrame r = solve_marker_ik_frame(leg.model, measured, q, options, scratch);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.objective, objective(leg.model, q, measured, options), 1e-15);
  // Free coordinates: all but the locked hip rotation and the coupled mtp.
  for (std::size_t c = 0; c < q.size(); ++c) {
    if (c == leg.hip_rotation || c == leg.mtp) continue;
    const double h = 1e-6;
    std::vector<double> plus = q;
    std::vector<double> minus = q;
    plus[c] += h;
    minus[c] -= h;
    const double g = (objective(leg.model, plus, measured, options) -
                      objective(leg.model, minus, measured, options)) /
                     (2 * h);
    EXPECT_NEAR(g, 0.0, 1e-7) << leg.model.coordinates()[c].name;
  }
  // The task pulled the ankle towards 0 compared with markers alone.
  MarkerIkOptions markers_only;
  MarkerIkScratch s2 = make_marker_ik_scratch(leg.model, markers_only);
  std::vector<double> q2 = leg.model.default_coordinates();
  (void)solve_marker_ik_frame(leg.model, measured, q2, markers_only, s2);
  EXPECT_LT(std::abs(q[leg.ankle]), std::abs(q2[leg.ankle]));
}

TEST(MarkerIk, ClampedCoordinatesStayInTheirRange) {
  const Leg leg = make_leg();
  std::vector<double> truth = stride_pose(leg);
  truth[leg.knee] = 0.3;  // hyperextended: outside the clamped range [-2, 0]
  const std::vector<math::Vec3> measured = markers_at(leg.model, truth);
  const MarkerIkOptions options;
  MarkerIkScratch scratch = make_marker_ik_scratch(leg.model, options);
  std::vector<double> q = leg.model.default_coordinates();
  const MarkerIkFrame r = solve_marker_ik_frame(leg.model, measured, q, options, scratch);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(q[leg.knee], 0.0, 1e-12);
  // KKT for the bound: the objective rises when the knee bends into the range.
  std::vector<double> inside = q;
  inside[leg.knee] = -1e-4;
  EXPECT_GT(objective(leg.model, inside, measured, options), r.objective);
  // Optimal in the other free coordinates.
  for (std::size_t c = 0; c < q.size(); ++c) {
    if (c == leg.hip_rotation || c == leg.mtp || c == leg.knee) continue;
    std::vector<double> plus = q;
    std::vector<double> minus = q;
    plus[c] += 1e-6;
    minus[c] -= 1e-6;
    const double g = (objective(leg.model, plus, measured, options) -
                      objective(leg.model, minus, measured, options)) /
                     2e-6;
    // Stationary to the solver's tolerance (objective decrease below 1e-9 of it).
    EXPECT_NEAR(g, 0.0, 1e-6) << leg.model.coordinates()[c].name;
  }
}

// A clamped coordinate that a coupler drives: its range binds the independent coordinate through
// the coupler's function (a general constraint row, not a bound).
TEST(MarkerIk, AClampedCoupledCoordinateLimitsItsIndependentOne) {
  const Leg leg = make_leg(0.3);
  std::vector<double> truth = stride_pose(leg);
  truth[leg.ankle] = 0.4;  // mtp would be 0.5 (1.5 · 0.16 + 0.8 + 0.1) = 0.57 > 0.3
  skeleton::apply_osim_couplers(leg.model, truth);
  const std::vector<math::Vec3> measured = markers_at(leg.model, truth);
  const MarkerIkOptions options;
  MarkerIkScratch scratch = make_marker_ik_scratch(leg.model, options);
  std::vector<double> q = leg.model.default_coordinates();
  const MarkerIkFrame r = solve_marker_ik_frame(leg.model, measured, q, options, scratch);
  EXPECT_TRUE(r.converged);
  EXPECT_LE(q[leg.mtp], 0.3 + 1e-9);
  EXPECT_NEAR(q[leg.mtp], 0.3, 1e-6);  // active: the markers pull the ankle further
  // 1.5 a² + 2 a + 0.1 = 0.6: the ankle at the root.
  EXPECT_NEAR(q[leg.ankle], (-2.0 + std::sqrt(7.0)) / 3.0, 1e-5);
  EXPECT_GT(r.objective, 1e-6);
}

// The floor: a frame whose foot markers noise pushes below the floor. The fitted contacts sit on
// or above it, and the pose is a KKT point: the objective's gradient (finite differences over the
// free coordinates) is a non-negative combination of the active contacts' height gradients.
TEST(MarkerIk, TheFloorHoldsTheFeetAndThePoseStaysOptimal) {
  const Leg leg = make_leg();
  std::vector<double> truth = stride_pose(leg);
  // Put the heel contact on the floor y = 0 (in the stride pose the foot is above it).
  std::vector<FloorContact> contacts = default_floor_contacts(leg.model);
  ASSERT_EQ(contacts.size(), 5U);  // heel, two midfoot, two toe markers
  std::vector<math::Vec3> measured = markers_at(leg.model, truth);
  double lowest = 1e9;
  for (std::size_t m = 11; m < 16; ++m) lowest = std::min(lowest, measured[m].y());
  const double floor_height = lowest + 0.002;  // the truth has the lowest foot marker 2 mm below
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.002);
  for (std::size_t m = 0; m < measured.size(); ++m) {
    measured[m] += math::Vec3(noise(rng), noise(rng), noise(rng));
    if (m >= 11) measured[m].y() -= 0.004;  // foot markers pushed down
  }
  MarkerIkOptions options;
  options.floor =
      FloorPlane{.normal = model_up(leg.model), .height = floor_height, .contacts = contacts};
  ASSERT_TRUE(options.validate(leg.model));
  EXPECT_TRUE(model_up(leg.model).isApprox(math::Vec3::UnitY()));
  MarkerIkScratch scratch = make_marker_ik_scratch(leg.model, options);
  std::vector<double> q = leg.model.default_coordinates();
  const MarkerIkFrame r = solve_marker_ik_frame(leg.model, measured, q, options, scratch);
  EXPECT_TRUE(r.converged);
  EXPECT_GE(r.floor_active, 1U);
  EXPECT_LT(r.floor_violation, 1e-6);

  // Without the floor, the feet go below it.
  MarkerIkOptions free_options;
  MarkerIkScratch free_scratch = make_marker_ik_scratch(leg.model, free_options);
  std::vector<double> q_free = leg.model.default_coordinates();
  const MarkerIkFrame r_free =
      solve_marker_ik_frame(leg.model, measured, q_free, free_options, free_scratch);
  EXPECT_LT(r_free.objective, r.objective);

  const auto heights = [&](const std::vector<double>& qq) {
    std::vector<double> qc = qq;
    skeleton::apply_osim_couplers(leg.model, qc);
    std::vector<math::RigidTransform> bodies(leg.model.bodies().size());
    skeleton::osim_forward_kinematics(leg.model, qc, bodies);
    std::vector<double> h;
    for (const FloorContact& c : contacts) {
      h.push_back(bodies[c.body.index()].apply(c.point_in_body).y() - floor_height);
    }
    return h;
  };
  const std::vector<double> h_fit = heights(q);
  const std::vector<double> h_free = heights(q_free);
  double lowest_free = 1e9;
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    EXPECT_GE(h_fit[i], -1e-6) << i;
    lowest_free = std::min(lowest_free, h_free[i]);
  }
  EXPECT_LT(lowest_free, -1e-3);

  // KKT by finite differences over the free coordinates.
  std::vector<std::size_t> free_coords;
  for (std::size_t c = 0; c < q.size(); ++c) {
    if (c != leg.hip_rotation && c != leg.mtp) free_coords.push_back(c);
  }
  std::vector<std::size_t> active;
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    if (h_fit[i] < 1e-6) active.push_back(i);
  }
  ASSERT_FALSE(active.empty());
  const auto k = static_cast<Eigen::Index>(free_coords.size());
  Eigen::VectorXd grad(k);
  Eigen::MatrixXd a(k, static_cast<Eigen::Index>(active.size()));
  for (Eigen::Index j = 0; j < k; ++j) {
    const double step = 1e-6;
    std::vector<double> plus = q;
    std::vector<double> minus = q;
    plus[free_coords[static_cast<std::size_t>(j)]] += step;
    minus[free_coords[static_cast<std::size_t>(j)]] -= step;
    grad(j) = (objective(leg.model, plus, measured, options) -
               objective(leg.model, minus, measured, options)) /
              (2 * step);
    const std::vector<double> hp = heights(plus);
    const std::vector<double> hm = heights(minus);
    for (std::size_t i = 0; i < active.size(); ++i) {
      a(j, static_cast<Eigen::Index>(i)) = (hp[active[i]] - hm[active[i]]) / (2 * step);
    }
  }
  const Eigen::VectorXd mu = a.colPivHouseholderQr().solve(grad);
  const double residual = (a * mu - grad).norm();
  EXPECT_LT(residual, 1e-6 + 1e-4 * grad.norm()) << "gradient " << grad.transpose();
  for (Eigen::Index i = 0; i < mu.size(); ++i) EXPECT_GT(mu(i), -1e-6) << i;
  EXPECT_GT(grad.norm(), 1e-4);  // the floor does press: the gradient is not zero
}

TEST(MarkerIk, ATakeIsSolvedWarmStartedInItsTimeRange) {
  const Leg leg = make_leg();
  mocap::MarkerTrajectories t;
  t.frame_rate = 100.0;
  for (const skeleton::OsimMarker& m : leg.model.markers()) t.markers.push_back(m.name);
  std::vector<std::vector<double>> truths;
  for (int f = 0; f < 10; ++f) {
    std::vector<double> q = stride_pose(leg);
    q[3] += 0.012 * f;
    q[leg.knee] = -0.6 + 0.05 * f;
    q[6] = 0.35 - 0.04 * f;
    skeleton::apply_osim_couplers(leg.model, q);
    truths.push_back(q);
    t.times.push_back(0.01 * f);
    for (const math::Vec3& p : markers_at(leg.model, q)) t.positions.push_back(p);
  }
  t.positions[4 * t.markers.size() + 2] = math::Vec3::Constant(kNaN);
  auto take = solve_marker_ik(leg.model, t, {}, std::pair{0.02, 0.07});
  ASSERT_TRUE(take) << take.error().to_string();
  ASSERT_EQ(take->frames, (std::vector<std::size_t>{2, 3, 4, 5, 6, 7}));
  const std::size_t n = leg.model.coordinates().size();
  for (std::size_t i = 0; i < take->frames.size(); ++i) {
    EXPECT_LT(take->reports[i].max_error, 1e-8) << i;
    for (std::size_t c = 0; c < n; ++c) {
      EXPECT_NEAR(take->q[i * n + c], truths[take->frames[i]][c], 1e-7);
    }
    const std::vector<math::Vec3> x = markers_at(leg.model, truths[take->frames[i]]);
    for (std::size_t m = 0; m < x.size(); ++m) {
      EXPECT_LT((take->model_markers[i * x.size() + m] - x[m]).norm(), 1e-8);
    }
  }
  // Warm started: later frames need few iterations.
  EXPECT_LE(take->reports[3].iterations, 8);
  EXPECT_EQ(take->reports[2].markers_used, t.markers.size() - 1);
  EXPECT_EQ(take->restarts, 0U);

  // Failures.
  auto none = solve_marker_ik(leg.model, t, {}, std::pair{5.0, 6.0});
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("time range"), std::string::npos);
  mocap::MarkerTrajectories other = t;
  for (std::string& name : other.markers) name = "X" + name;
  auto unmatched = solve_marker_ik(leg.model, other, {});
  ASSERT_FALSE(unmatched);
  EXPECT_NE(unmatched.error().message.find("no weighted model marker"), std::string::npos);
}

TEST(MarkerIk, TheRestartGuardResolvesAFrameWhoseErrorJumpsAndKeepsTheBetter) {
  const Leg leg = make_leg();
  const std::vector<double> truth = stride_pose(leg);
  mocap::MarkerTrajectories t;
  t.frame_rate = 100.0;
  for (const skeleton::OsimMarker& m : leg.model.markers()) t.markers.push_back(m.name);
  for (int f = 0; f < 3; ++f) {
    t.times.push_back(0.01 * f);
    std::vector<math::Vec3> x = markers_at(leg.model, truth);
    if (f == 1) x[4] += math::Vec3(0.1, 0.0, 0.0);  // one marker 10 cm off: the error jumps
    for (const math::Vec3& p : x) t.positions.push_back(p);
  }
  auto take = solve_marker_ik(leg.model, t, {});
  ASSERT_TRUE(take) << take.error().to_string();
  EXPECT_EQ(take->restarts, 1U);
  EXPECT_FALSE(take->reports[0].restarted);
  EXPECT_TRUE(take->reports[1].restarted);
  EXPECT_FALSE(take->reports[2].restarted);  // the error falls back
  // Without the guard: the same optimum (the warm start was not worse here).
  auto unguarded = solve_marker_ik(leg.model, t, {.restart_ratio = 1e300});
  ASSERT_TRUE(unguarded);
  EXPECT_EQ(unguarded->restarts, 0U);
  EXPECT_NEAR(take->reports[1].objective, unguarded->reports[1].objective, 1e-12);
  EXPECT_GT(take->reports[1].objective, 1e-3);
}

// Smoothing: a smooth motion seen through 4 mm marker noise. A small acceleration penalty brings
// the coordinates closer to the truth than the frame-by-frame solve; with weight 0 it changes
// nothing; a heavy one rings.
TEST(MarkerIk, TheAccelerationPenaltySmoothsANoisyTake) {
  const Leg leg = make_leg();
  mocap::MarkerTrajectories t;
  t.frame_rate = 100.0;
  for (const skeleton::OsimMarker& m : leg.model.markers()) t.markers.push_back(m.name);
  std::vector<std::vector<double>> truths;
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.004);
  for (int f = 0; f < 60; ++f) {
    std::vector<double> q = stride_pose(leg);
    const double s = 2.0 * M_PI * 1.0 * f / t.frame_rate;  // 1 Hz
    q[3] += 0.012 * f;                                     // walking 1.2 m/s
    q[6] = 0.35 * std::sin(s);
    q[leg.knee] = -0.6 + 0.4 * std::sin(s + 1.0);
    q[leg.ankle] = 0.15 * std::sin(s + 2.0);
    skeleton::apply_osim_couplers(leg.model, q);
    truths.push_back(q);
    t.times.push_back(f / t.frame_rate);
    for (const math::Vec3& p : markers_at(leg.model, q)) {
      t.positions.push_back(p + math::Vec3(noise(rng), noise(rng), noise(rng)));
    }
  }
  const auto error = [&](const MarkerIkTake& take) {
    const std::size_t n = leg.model.coordinates().size();
    double sq = 0.0;
    for (std::size_t i = 0; i < take.frames.size(); ++i) {
      for (const std::size_t c : {std::size_t{6}, leg.knee, leg.ankle}) {
        sq += std::pow(take.q[i * n + c] - truths[i][c], 2);
      }
    }
    return std::sqrt(sq / (3.0 * static_cast<double>(take.frames.size())));
  };
  auto plain = solve_marker_ik(leg.model, t, {});
  auto zero = solve_marker_ik(leg.model, t, {.acceleration_weight = 0.0});
  auto smooth = solve_marker_ik(leg.model, t, {.acceleration_weight = 0.01});
  ASSERT_TRUE(plain && zero && smooth);
  EXPECT_EQ(plain->q, zero->q);
  const double e_plain = error(*plain);
  const double e_smooth = error(*smooth);
  std::printf(
      "[ fit ik ] noisy take: joint angle RMS error %.3f deg frame by frame, %.3f deg "
      "smoothed\n",
      e_plain * 180.0 / M_PI, e_smooth * 180.0 / M_PI);
  EXPECT_LT(e_smooth, 0.9 * e_plain);  // 0.97° → 0.79°
  // A weak, causal smoother: too heavy a weight makes the recursion ring (1.7° at 0.1).
  auto heavy = solve_marker_ik(leg.model, t, {.acceleration_weight = 0.1});
  ASSERT_TRUE(heavy);
  EXPECT_GT(error(*heavy), e_plain);
  MarkerIkOptions bad;
  bad.acceleration_weight = -1.0;
  EXPECT_FALSE(bad.validate(leg.model));
}

TEST(MarkerIk, AFrameSolveWithAReusedScratchAllocatesNothing) {
  if (!KINEMA_TEST_CAN_COUNT_MALLOC) GTEST_SKIP() << "malloc counting is unavailable here";
  const Leg leg = make_leg();
  std::vector<math::Vec3> measured = markers_at(leg.model, stride_pose(leg));
  for (std::size_t m = 11; m < 16; ++m) measured[m].y() -= 0.01;
  double lowest = 1e9;
  for (std::size_t m = 11; m < 16; ++m) lowest = std::min(lowest, measured[m].y());
  MarkerIkOptions options;
  options.floor = FloorPlane{.normal = math::Vec3::UnitY(),
                             .height = lowest + 0.012,
                             .contacts = default_floor_contacts(leg.model)};
  options.coordinate_tasks.push_back(
      {.coordinate = OsimCoordinateId(static_cast<int>(leg.ankle)), .weight = 0.1, .target = 0.0});
  MarkerIkScratch scratch = make_marker_ik_scratch(leg.model, options);
  std::vector<double> q = leg.model.default_coordinates();
  MarkerIkFrame r;
  const std::size_t mallocs = kinema::test::count_mallocs(
      [&] { r = solve_marker_ik_frame(leg.model, measured, q, options, scratch); });
  EXPECT_EQ(mallocs, 0U);
  EXPECT_GE(r.floor_active, 1U);  // the active set did work
  EXPECT_GT(r.iterations, 2);
}

TEST(MarkerIk, OptionsThatDoNotValidateSayWhich) {
  const Leg leg = make_leg();
  MarkerIkOptions o;
  o.marker_weights = {1.0, 2.0};
  auto v = o.validate(leg.model);
  ASSERT_FALSE(v);
  EXPECT_NE(v.error().message.find("marker_weights"), std::string::npos);
  o.marker_weights.assign(leg.model.markers().size(), 1.0);
  o.marker_weights[3] = -1.0;
  EXPECT_FALSE(o.validate(leg.model));
  o.marker_weights.clear();
  o.coordinate_tasks.push_back({.coordinate = OsimCoordinateId(99), .weight = 1.0});
  EXPECT_FALSE(o.validate(leg.model));
  o.coordinate_tasks.clear();
  o.floor = FloorPlane{.normal = {0.0, 2.0, 0.0}};
  v = o.validate(leg.model);
  ASSERT_FALSE(v);
  EXPECT_NE(v.error().message.find("normal"), std::string::npos);
  o.floor = FloorPlane{.contacts = {{.body = OsimBodyId(42)}}};
  EXPECT_FALSE(o.validate(leg.model));
  o.floor.reset();
  o.max_iterations = 0;
  EXPECT_FALSE(o.validate(leg.model));
  o.max_iterations = 10;
  o.restart_ratio = 0.5;
  EXPECT_FALSE(o.validate(leg.model));
}

TEST(MarkerIk, TheFloorFittedToTheLowestFootMarker) {
  const Leg leg = make_leg();
  mocap::MarkerTrajectories t;
  t.frame_rate = 100.0;
  for (const skeleton::OsimMarker& m : leg.model.markers()) t.markers.push_back(m.name);
  const std::vector<math::Vec3> x = markers_at(leg.model, stride_pose(leg));
  for (int f = 0; f < 3; ++f) {
    t.times.push_back(0.01 * f);
    for (std::size_t m = 0; m < x.size(); ++m) {
      t.positions.push_back(x[m] + math::Vec3(0.0, m >= 11 ? 0.001 * f : 0.0, 0.0));
    }
  }
  double lowest = 1e9;
  for (std::size_t m = 11; m < 16; ++m) lowest = std::min(lowest, x[m].y());
  auto floor = fit_floor(leg.model, t, 1, 3, model_up(leg.model));
  ASSERT_TRUE(floor) << floor.error().to_string();
  EXPECT_NEAR(floor->height, lowest + 0.001, 1e-12);  // frame 1's foot markers, 1 mm up
  EXPECT_EQ(floor->contacts.size(), 5U);
  EXPECT_FALSE(fit_floor(leg.model, t, 2, 2, model_up(leg.model)));
  EXPECT_FALSE(fit_floor(leg.model, t, 0, 9, model_up(leg.model)));
  mocap::MarkerTrajectories unseen = t;
  for (std::size_t f = 0; f < 3; ++f) {
    for (std::size_t m = 11; m < 16; ++m) unseen.at(f, m) = math::Vec3::Constant(kNaN);
  }
  auto no_feet = fit_floor(leg.model, unseen, 0, 3, model_up(leg.model));
  ASSERT_FALSE(no_feet);
  EXPECT_NE(no_feet.error().message.find("no foot marker"), std::string::npos);
}

}  // namespace
}  // namespace kinema::fit
