// Marker IK against OpenSim on its own data (../shared/data/opensim/gait2354_subject01_walk): the
// scaled gait2354 model, the walking trial and Setup_IK.xml's weights. OpenSim's answer is
// reference/subject01_walk1_ik.mot; its objective is evaluated here with kinema's FK of its
// coordinates and the same weights, so both sides are scored by one function.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "kinema_test/shared_data.hpp"

#include "kinema/fit/marker_data.hpp"
#include "kinema/fit/marker_ik.hpp"
#include "kinema/io/osim.hpp"
#include "kinema/io/osim_setup.hpp"
#include "kinema/io/sto.hpp"
#include "kinema/io/trc.hpp"
#include "kinema/math/types.hpp"
#include "kinema/skeleton/osim_function.hpp"

namespace kinema::fit {
namespace {

// The setup's IKTaskSet as options (what the CLI does, written again here so that the test checks
// the library on its own).
MarkerIkOptions options_from(const skeleton::OsimModel& model, const io::OsimIkSetup& setup) {
  MarkerIkOptions o;
  o.marker_weights.assign(model.markers().size(), 0.0);
  for (const io::OsimMarkerTask& t : setup.tasks.markers) {
    const std::size_t m = model.find_marker(t.name);
    if (t.apply && m < model.markers().size()) o.marker_weights[m] = t.weight;
  }
  for (const io::OsimCoordinateTask& t : setup.tasks.coordinates) {
    const skeleton::OsimCoordinateId c = model.find_coordinate(t.name);
    if (!t.apply || !c.valid() || t.weight <= 0.0) continue;
    const double target = t.target == io::OsimCoordinateTarget::kManualValue
                              ? t.value
                              : model.coordinates()[c.index()].default_value;
    o.coordinate_tasks.push_back({.coordinate = c, .weight = t.weight, .target = target});
  }
  return o;
}

double objective(const skeleton::OsimModel& model, std::span<const double> q,
                 std::span<const math::Vec3> measured, const MarkerIkOptions& o) {
  std::vector<math::RigidTransform> bodies(model.bodies().size());
  std::vector<math::Vec3> x(model.markers().size());
  skeleton::osim_forward_kinematics(model, q, bodies);
  skeleton::osim_marker_positions(model, bodies, x);
  double f = 0.0;
  for (std::size_t m = 0; m < x.size(); ++m) {
    if (o.marker_weights[m] > 0.0 && measured[m].allFinite()) {
      f += o.marker_weights[m] * (x[m] - measured[m]).squaredNorm();
    }
  }
  for (const IkCoordinateTask& t : o.coordinate_tasks) {
    f += t.weight * std::pow(q[t.coordinate.index()] - t.target, 2);
  }
  return f;
}

TEST(MarkerIkOpenSim, Gait2354WalkMatchesOpenSimsIk) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto dir = data / "opensim" / "gait2354_subject01_walk";
  auto setup = io::read_osim_ik_setup(dir / "subject01_Setup_IK.xml");
  ASSERT_TRUE(setup) << setup.error().to_string();
  auto model = io::read_osim(dir / "reference" / "subject01_simbody.osim");
  ASSERT_TRUE(model) << model.error().to_string();
  auto trc = io::read_trc(dir / "subject01_walk1.trc");
  ASSERT_TRUE(trc) << trc.error().to_string();
  auto table = io::read_sto(dir / "reference" / "subject01_walk1_ik.mot");
  ASSERT_TRUE(table) << table.error().to_string();
  const io::OsimMotion opensim = io::osim_motion_from_table(*model, *table);
  ASSERT_TRUE(setup->time_range);

  const MarkerIkOptions options = options_from(*model, *setup);
  ASSERT_TRUE(options.validate(*model));
  const auto start = std::chrono::steady_clock::now();
  auto take = solve_marker_ik(*model, trc->trajectories, options, setup->time_range);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(take) << take.error().to_string();
  ASSERT_EQ(take->times.size(), opensim.times.size());  // 0.4 … 1.6 s at 60 Hz: 73 frames

  const std::size_t n = model->coordinates().size();
  std::vector<std::string> names;
  for (const skeleton::OsimMarker& m : model->markers()) names.push_back(m.name);
  const MarkerCorrespondence match = match_markers(names, trc->trajectories.markers);
  std::vector<math::Vec3> measured(names.size());
  double worst_ratio = 0.0;
  double best_ratio = 1e300;
  double mean_rms = 0.0;
  double worst_rms = 0.0;
  double worst_max = 0.0;
  std::vector<double> coordinate_sq(n, 0.0);
  for (std::size_t i = 0; i < take->times.size(); ++i) {
    EXPECT_NEAR(take->times[i], opensim.times[i], 1e-3);
    for (std::size_t m = 0; m < names.size(); ++m) {
      const int col = match.column_of_model[m];
      measured[m] = col < 0 ? math::Vec3::Constant(NAN)
                            : trc->trajectories.at(take->frames[i], static_cast<std::size_t>(col));
    }
    const std::span<const double> q_kinema(take->q.data() + i * n, n);
    const std::span<const double> q_opensim(opensim.q.data() + i * n, n);
    const double f_kinema = objective(*model, q_kinema, measured, options);
    const double f_opensim = objective(*model, q_opensim, measured, options);
    EXPECT_NEAR(f_kinema, take->reports[i].objective, 1e-12 * f_kinema);
    EXPECT_LE(f_kinema, f_opensim * 1.001) << "frame " << i;
    worst_ratio = std::max(worst_ratio, f_kinema / f_opensim);
    best_ratio = std::min(best_ratio, f_kinema / f_opensim);
    EXPECT_TRUE(take->reports[i].converged) << i;
    mean_rms += take->reports[i].rms_error;
    worst_rms = std::max(worst_rms, take->reports[i].rms_error);
    worst_max = std::max(worst_max, take->reports[i].max_error);
    for (std::size_t c = 0; c < n; ++c) {
      coordinate_sq[c] += std::pow(q_kinema[c] - q_opensim[c], 2);
    }
  }
  const auto frames = static_cast<double>(take->times.size());
  mean_rms /= frames;
  double worst_rotation_rms = 0.0;
  double worst_translation_rms = 0.0;
  std::string worst_name;
  double all_rotation_sq = 0.0;
  std::size_t rotations = 0;
  for (std::size_t c = 0; c < n; ++c) {
    const double rms = std::sqrt(coordinate_sq[c] / frames);
    if (model->coordinates()[c].motion_type == skeleton::OsimMotionType::kTranslational) {
      worst_translation_rms = std::max(worst_translation_rms, rms);
    } else {
      all_rotation_sq += coordinate_sq[c];
      ++rotations;
      if (rms > worst_rotation_rms) {
        worst_rotation_rms = rms;
        worst_name = model->coordinates()[c].name;
      }
    }
  }
  const double rotation_rms =
      std::sqrt(all_rotation_sq / (frames * static_cast<double>(rotations)));
  std::printf(
      "[ fit ik ] gait2354 walk, %zu frames in %.1f ms (%.0f us/frame): objective / OpenSim's "
      "%.7f to %.7f; marker RMS mean %.2f mm, worst frame %.2f mm, largest error %.2f mm; "
      "coordinates "
      "vs OpenSim: rotations %.3f deg RMS (worst %s %.3f deg), translations worst %.3f mm RMS; "
      "restarts %zu\n",
      take->times.size(), 1e3 * seconds, 1e6 * seconds / frames, best_ratio, worst_ratio,
      1e3 * mean_rms, 1e3 * worst_rms, 1e3 * worst_max, math::degrees(rotation_rms),
      worst_name.c_str(), math::degrees(worst_rotation_rms), 1e3 * worst_translation_rms,
      take->restarts);
  EXPECT_LE(worst_ratio, 1.001);
  EXPECT_LT(math::degrees(worst_rotation_rms), 1.0) << worst_name;
  EXPECT_LT(worst_translation_rms, 0.005);
  // OpenSim's own fit of this trial: 21.9 mm mean RMS, the acromion markers 6–8 cm off (see
  // tests/io/osim_test.cpp); kinema's optimum is at most as bad in the weighted objective.
  EXPECT_LT(mean_rms, 0.025);
  EXPECT_LT(worst_max, 0.09);
}

// The same walk turned about the vertical and moved across the lab: the first frame starts from
// the default pose facing the other way, far from the markers; the fit must still find the walk.
TEST(MarkerIkOpenSim, Gait2354WalkTurnedAndMovedFitsAsWell) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto dir = data / "opensim" / "gait2354_subject01_walk";
  auto setup = io::read_osim_ik_setup(dir / "subject01_Setup_IK.xml");
  auto model = io::read_osim(dir / "reference" / "subject01_simbody.osim");
  auto trc = io::read_trc(dir / "subject01_walk1.trc");
  ASSERT_TRUE(setup && model && trc);
  const MarkerIkOptions options = options_from(*model, *setup);
  auto plain = solve_marker_ik(*model, trc->trajectories, options, setup->time_range);
  ASSERT_TRUE(plain);
  for (const double turn : {2.0, 3.1}) {
    mocap::MarkerTrajectories moved = trc->trajectories;
    const Eigen::AngleAxisd r(turn, math::Vec3::UnitY());
    for (math::Vec3& p : moved.positions) p = r * p + math::Vec3(2.0, 0.0, -1.5);
    auto take = solve_marker_ik(*model, moved, options, setup->time_range);
    ASSERT_TRUE(take);
    double worst = 0.0;
    for (std::size_t i = 0; i < take->reports.size(); ++i) {
      worst = std::max(worst, take->reports[i].objective / plain->reports[i].objective);
    }
    std::printf(
        "[ fit ik ] gait2354 walk turned %.1f rad: objective / unturned's <= %.6f, "
        "restarts %zu, frame 0 in %d iterations\n",
        turn, worst, take->restarts, take->reports[0].iterations);
    EXPECT_LT(worst, 1.001) << turn;
  }
}

// Pose2Sim's demo (../shared/data/multicam/pose2sim_demo, BSD-3): a 4.x full-body model of
// OpenPose keypoints with 20 enforced couplers, 10 locked and 24 clamped coordinates, and
// OpenSim's IK of a balancing trial from triangulated keypoints (its setup's weights and range).
TEST(MarkerIkOpenSim, Pose2SimBalancingWithCouplersLocksAndClamps) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto dir = data / "multicam" / "pose2sim_demo";
  const auto ik = dir / "reference_extra" / "opensim_ik_df99cfc";
  auto setup = io::read_osim_ik_setup(ik / "IK_Setup_Pose2Sim_Body25b.xml");
  ASSERT_TRUE(setup) << setup.error().to_string();
  auto model = io::read_osim(ik / "Model_Pose2Sim_body25b_scaled.osim");
  ASSERT_TRUE(model) << model.error().to_string();
  auto trc = io::read_trc(dir / "S00_P00_SingleParticipant" / "S00_P00_T01_BalancingTrial" /
                          "pose-3d" / "S00_P00_T01_BalancingTrial_0-100_filt_butterworth.trc");
  ASSERT_TRUE(trc) << trc.error().to_string();
  auto table = io::read_sto(ik / "S00_P00_T01_BalancingTrial_filt_butterworth_0-100_body25b.mot");
  ASSERT_TRUE(table) << table.error().to_string();
  const io::OsimMotion opensim = io::osim_motion_from_table(*model, *table);
  const MarkerIkOptions options = options_from(*model, *setup);
  auto take = solve_marker_ik(*model, trc->trajectories, options, setup->time_range);
  ASSERT_TRUE(take) << take.error().to_string();
  ASSERT_EQ(take->times.size(), opensim.times.size());
  const std::size_t n = model->coordinates().size();
  std::vector<std::string> names;
  for (const skeleton::OsimMarker& m : model->markers()) names.push_back(m.name);
  const MarkerCorrespondence match = match_markers(names, trc->trajectories.markers);
  std::vector<math::Vec3> measured(names.size());
  double worst_ratio = 0.0;
  double best_ratio = 1e300;
  std::size_t converged = 0;
  std::size_t above = 0;  // frames where kinema's objective exceeds OpenSim's by more than 0.1 %
  std::vector<double> ratios;
  int most_iterations = 0;
  for (std::size_t i = 0; i < take->times.size(); ++i) {
    for (std::size_t m = 0; m < names.size(); ++m) {
      const int col = match.column_of_model[m];
      measured[m] = col < 0 ? math::Vec3::Constant(NAN)
                            : trc->trajectories.at(take->frames[i], static_cast<std::size_t>(col));
    }
    const double f_kinema =
        objective(*model, std::span<const double>(take->q.data() + i * n, n), measured, options);
    const double f_opensim =
        objective(*model, std::span<const double>(opensim.q.data() + i * n, n), measured, options);
    worst_ratio = std::max(worst_ratio, f_kinema / f_opensim);
    best_ratio = std::min(best_ratio, f_kinema / f_opensim);
    converged += take->reports[i].converged ? 1 : 0;
    most_iterations = std::max(most_iterations, take->reports[i].iterations);
    ratios.push_back(f_kinema / f_opensim);
    above += f_kinema > f_opensim * 1.001 ? 1 : 0;
    // Locks, clamps and couplers hold.
    for (std::size_t c = 0; c < n; ++c) {
      const auto& coord = model->coordinates()[c];
      const double v = take->q[i * n + c];
      if (coord.locked) {
        EXPECT_EQ(v, coord.default_value) << coord.name;
      }
      if (coord.clamped) {
        EXPECT_GE(v, coord.range.lower - 1e-9) << coord.name;
        EXPECT_LE(v, coord.range.upper + 1e-9) << coord.name;
      }
    }
    for (const skeleton::OsimCoupler& k : model->couplers()) {
      EXPECT_NEAR(
          take->q[i * n + k.dependent.index()],
          k.scale_factor * skeleton::value(k.function, take->q[i * n + k.independent.index()]),
          1e-12)
          << k.name;
    }
  }
  std::sort(ratios.begin(), ratios.end());
  const double median = ratios[ratios.size() / 2];
  std::printf(
      "[ fit ik ] Pose2Sim balancing, %zu frames: objective / OpenSim's %.4f to %.4f "
      "(median %.4f), above OpenSim's + 0.1 %% on %zu frames; %zu converged (most "
      "iterations %d), restarts %zu\n",
      take->times.size(), best_ratio, worst_ratio, median, above, converged, most_iterations,
      take->restarts);
  // This keypoint model has many nearby minima (62 coordinates seen by 21 keypoints): kinema's
  // objective is below OpenSim's on nearly every frame (median 0.7 of it), every lock, clamp and
  // coupler held; warm starting follows one basin, which on a few frames is OpenSim's or slightly
  // worse. (With a guard that compared with the previous frame only, the last ten frames drifted
  // up to 1.8 × OpenSim's objective; the guard's window of ten frames catches that.)
  EXPECT_LE(above, 5U);
  EXPECT_LT(median, 0.8);
  EXPECT_LT(worst_ratio, 1.1);
  EXPECT_GE(converged, 90U);
  EXPECT_LE(take->restarts, 10U);
}

}  // namespace
}  // namespace kinema::fit
