// Marker placement (fit/marker_placer.hpp): synthetic cases with a known answer (a posed leg whose
// model markers are displaced by known offsets), and OpenSim's own outcome on gait2354: the scaled
// model (reference/subject01_scaledOnly.osim) placed with Setup_Scale.xml's MarkerPlacer must give
// the markers of reference/subject01_simbody.osim and the pose of subject01_static_output.mot.
#include "kinema/fit/marker_placer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "kinema_test/shared_data.hpp"
#include "synthetic_leg.hpp"

#include "kinema/io/osim.hpp"
#include "kinema/io/osim_setup.hpp"
#include "kinema/io/sto.hpp"
#include "kinema/io/trc.hpp"
#include "kinema/math/rigid_transform.hpp"
#include "kinema/math/types.hpp"

namespace kinema::fit {
namespace {

using skeleton::OsimBodyId;
using skeleton::OsimCoordinateId;
using skeleton::OsimFrameId;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using namespace test_leg;  // NOLINT(google-build-using-namespace): the shared fixture

// Trajectories of the given model-marker positions (columns named after the model's markers),
// `frames` frames at 60 Hz, every frame the same.
mocap::MarkerTrajectories still_trial(const skeleton::OsimModel& model,
                                      const std::vector<math::Vec3>& positions,
                                      std::size_t frames) {
  std::vector<std::string> names;
  for (const auto& m : model.markers()) names.push_back(m.name);
  mocap::MarkerTrajectories t = mocap::make_trajectories(names, frames, 60.0);
  for (std::size_t f = 0; f < frames; ++f) {
    for (std::size_t m = 0; m < names.size(); ++m) t.at(f, m) = positions[m];
  }
  return t;
}

std::size_t marker_index(const skeleton::OsimModel& model, const char* name) {
  const std::size_t m = model.find_marker(name);
  EXPECT_LT(m, model.markers().size()) << name;
  return m;
}

// The subject's true markers sit at known offsets from the model's in three markers (left out of
// the IK), a fourth is fixed (and displaced, so moving it would show), a fifth has no data column
// and a sixth is never seen. The pose comes from the others, so placement recovers the true
// locations exactly.
TEST(MarkerPlacer, DisplacedMarkersRecoveredExactly) {
  const Leg truth = make_leg();
  const std::vector<double> q_true = stride_pose(truth);
  const std::vector<math::Vec3> measured = markers_at(truth.model, q_true);

  skeleton::OsimModelDesc d = truth.model.description();
  const std::vector<std::pair<const char*, math::Vec3>> offsets = {
      {"R.Thigh.Front", {0.012, -0.021, 0.006}},
      {"R.Shank.Front", {-0.009, 0.015, -0.011}},
      {"R.Toe.Lat", {0.004, 0.003, -0.008}},
      {"Crest", {0.02, 0.0, -0.01}}};
  for (const auto& [name, offset] : offsets) {
    d.markers[marker_index(truth.model, name)].location += offset;
  }
  d.markers[marker_index(truth.model, "Crest")].fixed = true;
  auto generic = skeleton::OsimModel::build(d);
  ASSERT_TRUE(generic) << generic.error().to_string();

  mocap::MarkerTrajectories trial = still_trial(*generic, measured, 5);
  const std::size_t heel = marker_index(*generic, "R.Heel");
  const std::size_t unseen = marker_index(*generic, "R.Midfoot.Lat");
  const std::size_t ankle = marker_index(*generic, "R.Ankle");
  trial.markers[heel] = "Not.A.Model.Marker";
  // The range [0.02, 0.03] s is frames 1..2 (OpenSim's rule); outside it the data are wild.
  for (std::size_t f = 0; f < 5; ++f) {
    trial.at(f, unseen) = math::Vec3::Constant(kNaN);
    if (f != 1 && f != 2) {
      for (std::size_t m = 0; m < trial.markers.size(); ++m) {
        trial.at(f, m) += math::Vec3(1.0, 2.0, 3.0);
      }
    }
  }
  // The ankle marker wobbles ±(1, 2, 0.5) mm inside the range: its mean is unchanged, its span is
  // 4 mm, over the 3 mm limit.
  trial.at(1, ankle) += math::Vec3(0.001, -0.002, 0.0005);
  trial.at(2, ankle) -= math::Vec3(0.001, -0.002, 0.0005);

  MarkerPlacementOptions options;
  options.time_range = std::pair{0.02, 0.03};
  options.max_marker_movement = 0.003;
  options.ik.marker_weights.assign(generic->markers().size(), 1.0);
  for (const auto& [name, offset] : offsets) {
    options.ik.marker_weights[marker_index(*generic, name)] = 0.0;
  }
  auto placed = place_model_markers(*generic, trial, options);
  ASSERT_TRUE(placed) << placed.error().to_string();

  EXPECT_EQ(placed->first_frame, 1U);
  EXPECT_EQ(placed->last_frame, 2U);
  EXPECT_DOUBLE_EQ(placed->time, trial.times[1]);
  EXPECT_TRUE(placed->ik.converged);
  EXPECT_LT(placed->ik.rms_error, 1e-7);
  for (std::size_t c = 0; c < q_true.size(); ++c) {
    EXPECT_NEAR(placed->q[c], q_true[c], 1e-6) << generic->coordinates()[c].name;
  }
  const auto& before = generic->markers();
  const auto& after = placed->model.markers();
  ASSERT_EQ(after.size(), before.size());
  ASSERT_EQ(placed->markers.size(), before.size());
  double largest = 0.0;
  for (std::size_t m = 0; m < before.size(); ++m) {
    const PlacedMarker& p = placed->markers[m];
    EXPECT_EQ(p.name, before[m].name);
    EXPECT_EQ(after[m].frame, before[m].frame);
    EXPECT_EQ(after[m].fixed, before[m].fixed);
    if (m == marker_index(*generic, "Crest")) {
      EXPECT_EQ(p.outcome, MarkerPlacementOutcome::kFixed);
      EXPECT_EQ(after[m].location, before[m].location);
      EXPECT_NEAR(p.pose_error, 0.02 * std::sqrt(1.25), 1e-6);  // the offset, seen at the pose
    } else if (m == heel) {
      EXPECT_EQ(p.outcome, MarkerPlacementOutcome::kNoData);
      EXPECT_EQ(after[m].location, before[m].location);
      EXPECT_TRUE(std::isnan(p.pose_error));
      EXPECT_EQ(p.samples, 0U);
    } else if (m == unseen) {
      EXPECT_EQ(p.outcome, MarkerPlacementOutcome::kUnseen);
      EXPECT_EQ(after[m].location, before[m].location);
    } else {
      EXPECT_EQ(p.outcome, MarkerPlacementOutcome::kMoved) << p.name;
      EXPECT_EQ(p.samples, 2U);
      // Back on the truth's location, in its frame.
      EXPECT_LT((after[m].location - truth.model.markers()[m].location).norm(), 1e-6) << p.name;
      EXPECT_NEAR(p.movement, (p.location_after - p.location_before).norm(), 1e-15);
      EXPECT_NEAR(p.movement, p.pose_error, 1e-9);
      largest = std::max(largest, p.movement);
    }
  }
  EXPECT_EQ(placed->moved, before.size() - 3);
  for (const auto& [name, offset] : offsets) {
    if (std::string(name) == "Crest") continue;
    EXPECT_NEAR(placed->markers[marker_index(*generic, name)].movement, offset.norm(), 1e-6)
        << name;
  }
  EXPECT_DOUBLE_EQ(placed->max_movement, largest);
  EXPECT_NEAR(placed->markers[ankle].data_span, 0.004, 1e-12);
  EXPECT_NEAR(placed->markers[marker_index(*generic, "R.ASIS")].data_span, 0.0, 1e-12);
  // Two warnings: the ankle's movement and the unseen marker.
  ASSERT_EQ(placed->warnings.size(), 2U);
  EXPECT_NE(placed->warnings[0].find("R.Ankle"), std::string::npos) << placed->warnings[0];
  EXPECT_NE(placed->warnings[1].find("R.Midfoot.Lat"), std::string::npos) << placed->warnings[1];

  // The placed model at the static pose puts every moved marker on its mean measurement.
  const std::vector<math::Vec3> placed_at_pose = markers_at(placed->model, placed->q);
  for (std::size_t m = 0; m < before.size(); ++m) {
    if (placed->markers[m].outcome != MarkerPlacementOutcome::kMoved) continue;
    EXPECT_LT((placed_at_pose[m] - measured[m]).norm(), 1e-12) << before[m].name;
  }
  // Bodies, joints and coordinates are untouched.
  ASSERT_EQ(placed->model.coordinates().size(), generic->coordinates().size());
  for (std::size_t c = 0; c < generic->coordinates().size(); ++c) {
    EXPECT_EQ(placed->model.coordinates()[c].default_value,
              generic->coordinates()[c].default_value);
  }
  for (std::size_t f = 0; f < generic->frames().size(); ++f) {
    EXPECT_EQ(placed->model.frames()[f].body_from_frame.translation,
              generic->frames()[f].body_from_frame.translation);
  }
}

// Every marker displaced and weighted: the pose is a compromise, but after the move the model
// matches the measurement exactly at that pose, and a second placement moves nothing.
TEST(MarkerPlacer, PlacementIsAFixedPointOfItself) {
  const Leg truth = make_leg();
  const std::vector<double> q_true = stride_pose(truth);
  const std::vector<math::Vec3> measured = markers_at(truth.model, q_true);
  skeleton::OsimModelDesc d = truth.model.description();
  for (std::size_t m = 0; m < d.markers.size(); ++m) {
    const double s = static_cast<double>(m);
    d.markers[m].location += 0.004 * math::Vec3(std::sin(s), std::cos(2.0 * s), std::sin(3.0 * s));
  }
  auto generic = skeleton::OsimModel::build(d);
  ASSERT_TRUE(generic) << generic.error().to_string();
  const mocap::MarkerTrajectories trial = still_trial(*generic, measured, 3);
  const MarkerPlacementOptions options;
  auto first = place_model_markers(*generic, trial, options);
  ASSERT_TRUE(first) << first.error().to_string();
  EXPECT_EQ(first->moved, d.markers.size());
  EXPECT_GT(first->ik.rms_error, 1e-3);
  EXPECT_NEAR(
      first->ik.rms_error,
      [&] {
        double sq = 0.0;
        for (const auto& p : first->markers) sq += p.pose_error * p.pose_error;
        return std::sqrt(sq / static_cast<double>(first->markers.size()));
      }(),
      1e-12);
  auto second = place_model_markers(first->model, trial, options);
  ASSERT_TRUE(second) << second.error().to_string();
  EXPECT_LT(second->ik.rms_error, 1e-7);
  EXPECT_LT(second->max_movement, 1e-6);
}

TEST(MarkerPlacer, RefusesWhatCannotBePlaced) {
  const Leg leg = make_leg();
  const std::vector<math::Vec3> at_default = markers_at(leg.model, leg.model.default_coordinates());
  mocap::MarkerTrajectories trial = still_trial(leg.model, at_default, 3);
  MarkerPlacementOptions options;
  options.time_range = std::pair{0.03, 0.01};
  EXPECT_FALSE(place_model_markers(leg.model, trial, options));
  options.time_range.reset();
  options.max_marker_movement = kNaN;
  EXPECT_FALSE(place_model_markers(leg.model, trial, options));
  options.max_marker_movement = -1.0;
  options.ik.marker_weights.assign(3, 1.0);  // not one per model marker
  EXPECT_FALSE(place_model_markers(leg.model, trial, options));
  options.ik.marker_weights.clear();
  for (auto& p : trial.positions) p = math::Vec3::Constant(kNaN);
  const auto none = place_model_markers(leg.model, trial, options);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().to_string().find("no weighted model marker"), std::string::npos);
  EXPECT_FALSE(place_model_markers(leg.model, mocap::MarkerTrajectories{}, options));
}

// OpenSim's MarkerPlacer on gait2354's subject 01: the scaled-only model, the setup's IKTaskSet
// and time range. The oracle is OpenSim's placed model (subject01_simbody.osim) and its static
// pose (subject01_static_output.mot, radians).
TEST(MarkerPlacerOpenSim, Gait2354Subject01MatchesOpenSimsPlacement) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto dir = data / "opensim" / "gait2354_subject01_walk";
  auto setup = io::read_osim_scale_setup(dir / "subject01_Setup_Scale.xml");
  ASSERT_TRUE(setup) << setup.error().to_string();
  auto scaled = io::read_osim(dir / "reference" / "subject01_scaledOnly.osim");
  ASSERT_TRUE(scaled) << scaled.error().to_string();
  auto oracle = io::read_osim(dir / "reference" / "subject01_simbody.osim");
  ASSERT_TRUE(oracle) << oracle.error().to_string();
  auto trc = io::read_trc(dir / "subject01_static.trc");
  ASSERT_TRUE(trc) << trc.error().to_string();
  auto pose = io::read_sto(dir / "reference" / "subject01_static_output.mot");
  ASSERT_TRUE(pose) << pose.error().to_string();
  ASSERT_TRUE(setup->placer_apply);

  MarkerPlacementOptions options;
  options.time_range = setup->placer_time_range;
  options.max_marker_movement = setup->max_marker_movement;
  options.ik.marker_weights.assign(scaled->markers().size(), 0.0);
  for (const io::OsimMarkerTask& t : setup->placer_tasks.markers) {
    const std::size_t m = scaled->find_marker(t.name);
    if (t.apply && m < scaled->markers().size()) options.ik.marker_weights[m] = t.weight;
  }
  for (const io::OsimCoordinateTask& t : setup->placer_tasks.coordinates) {
    const OsimCoordinateId c = scaled->find_coordinate(t.name);
    if (!t.apply || !c.valid() || t.weight <= 0.0) continue;
    ASSERT_NE(t.target, io::OsimCoordinateTarget::kFromFile);
    const double target = t.target == io::OsimCoordinateTarget::kManualValue
                              ? t.value
                              : scaled->coordinates()[c.index()].default_value;
    options.ik.coordinate_tasks.push_back({.coordinate = c, .weight = t.weight, .target = target});
  }

  // OpenSim's recorded pose, as a coordinate vector.
  ASSERT_EQ(pose->rows(), 1U);
  ASSERT_FALSE(pose->in_degrees);
  std::vector<double> q_opensim = scaled->default_coordinates();
  for (std::size_t c = 0; c < scaled->coordinates().size(); ++c) {
    const auto column = pose->column(scaled->coordinates()[c].name);
    ASSERT_TRUE(column) << scaled->coordinates()[c].name;
    q_opensim[c] = pose->at(0, *column);
  }

  // 1. The setup as written (the tasks included): kinema's static pose scores lower than
  //    OpenSim's on the placer's own objective, evaluated here independently of the solver.
  auto placed = place_model_markers(*scaled, trc->trajectories, options);
  ASSERT_TRUE(placed) << placed.error().to_string();
  EXPECT_TRUE(placed->ik.converged);
  EXPECT_EQ(placed->moved, scaled->markers().size());
  std::vector<math::Vec3> averaged(scaled->markers().size(), math::Vec3::Constant(kNaN));
  {
    const std::vector<math::Vec3> on_data = markers_at(placed->model, placed->q);
    for (std::size_t m = 0; m < averaged.size(); ++m) {
      if (placed->markers[m].outcome == MarkerPlacementOutcome::kMoved) averaged[m] = on_data[m];
    }
  }
  const auto score = [&](const std::vector<double>& q, bool with_tasks) {
    const std::vector<math::Vec3> x = markers_at(*scaled, q);
    double f = 0.0;
    for (std::size_t m = 0; m < x.size(); ++m) {
      if (averaged[m].allFinite()) {
        f += options.ik.marker_weights[m] * (x[m] - averaged[m]).squaredNorm();
      }
    }
    for (const IkCoordinateTask& t : options.ik.coordinate_tasks) {
      if (with_tasks) f += t.weight * std::pow(q[t.coordinate.index()] - t.target, 2);
    }
    return f;
  };
  EXPECT_NEAR(score(placed->q, true), placed->ik.objective, 1e-9 * placed->ik.objective);
  EXPECT_LT(score(placed->q, true), score(q_opensim, true));

  // 2. OpenSim's recorded outcome is the solve without the coordinate tasks: its pose holds
  //    subtalar_angle_l at 14.9° although the setup pulls it to 0 with weight 1000 (objective 84.5
  //    at OpenSim's pose against 6.06 at kinema's), and its marker term is kinema's task-free
  //    optimum to 0.1 %. So the task-free placement is compared with OpenSim's markers.
  MarkerPlacementOptions task_free = options;
  task_free.ik.coordinate_tasks.clear();
  auto free_placed = place_model_markers(*scaled, trc->trajectories, task_free);
  ASSERT_TRUE(free_placed) << free_placed.error().to_string();
  EXPECT_LE(score(free_placed->q, false), score(q_opensim, false));
  EXPECT_GT(score(free_placed->q, false), 0.995 * score(q_opensim, false));

  const auto torso = [](const std::string& name) {
    return name == "Sternum" || name == "R.Acromium" || name == "L.Acromium" || name == "Top.Head";
  };
  double worst_lower = 0.0;
  double sum_lower = 0.0;
  double worst_torso = 0.0;
  double worst_with_tasks = 0.0;
  std::size_t lower = 0;
  for (const skeleton::OsimMarker& o : oracle->markers()) {
    const std::size_t m = free_placed->model.find_marker(o.name);
    ASSERT_LT(m, free_placed->model.markers().size()) << o.name;
    const skeleton::OsimMarker& k = free_placed->model.markers()[m];
    EXPECT_EQ(free_placed->model.frames()[k.frame.index()].name,
              oracle->frames()[o.frame.index()].name);
    const double e = (k.location - o.location).norm();
    worst_with_tasks =
        std::max(worst_with_tasks, (placed->model.markers()[m].location - o.location).norm());
    if (torso(o.name)) {
      worst_torso = std::max(worst_torso, e);
    } else {
      worst_lower = std::max(worst_lower, e);
      sum_lower += e;
      ++lower;
    }
  }
  ASSERT_EQ(lower, 35U);
  double worst_deg = 0.0;
  std::string worst_coordinate;
  double worst_mm = 0.0;
  for (std::size_t c = 0; c < scaled->coordinates().size(); ++c) {
    const skeleton::OsimCoordinate& coordinate = scaled->coordinates()[c];
    if (coordinate.name.rfind("lumbar", 0) == 0) continue;  // weakly determined (4 markers)
    const double diff = free_placed->q[c] - q_opensim[c];
    if (coordinate.motion_type == skeleton::OsimMotionType::kTranslational) {
      worst_mm = std::max(worst_mm, 1e3 * std::abs(diff));
    } else if (std::abs(math::degrees(diff)) > worst_deg) {
      worst_deg = std::abs(math::degrees(diff));
      worst_coordinate = coordinate.name;
    }
  }
  std::printf(
      "[ placer   ] gait2354 subject01, setup's tasks: %zu markers moved (mean %.2f mm, max %.2f "
      "mm), IK RMS %.2f mm, objective %.4g vs %.4g at OpenSim's pose; markers vs OpenSim's: max "
      "%.2f mm\n",
      placed->moved, 1e3 * placed->mean_movement, 1e3 * placed->max_movement,
      1e3 * placed->ik.rms_error, score(placed->q, true), score(q_opensim, true),
      1e3 * worst_with_tasks);
  std::printf(
      "[ placer   ] task-free solve vs OpenSim's placement: pelvis and legs (35 markers) mean "
      "%.3f mm, max %.3f mm; torso (4) max %.2f mm; pose (lumbar aside) max %.3f deg (%s), %.3f "
      "mm; lumbar_extension %.2f vs %.2f deg\n",
      1e3 * sum_lower / static_cast<double>(lower), 1e3 * worst_lower, 1e3 * worst_torso, worst_deg,
      worst_coordinate.c_str(), worst_mm,
      math::degrees(free_placed->q[scaled->find_coordinate("lumbar_extension").index()]),
      math::degrees(q_opensim[scaled->find_coordinate("lumbar_extension").index()]));
  EXPECT_LT(worst_lower, 1e-3);
  EXPECT_LT(sum_lower / static_cast<double>(lower), 0.3e-3);
  EXPECT_LT(worst_torso, 45e-3);
  EXPECT_LT(worst_deg, 0.5);
  EXPECT_LT(worst_mm, 1.0);
}

}  // namespace
}  // namespace kinema::fit
