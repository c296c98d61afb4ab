#include "kinema/fit/scale.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "kinema_test/shared_data.hpp"

#include "kinema/core/file.hpp"
#include "kinema/io/osim.hpp"
#include "kinema/io/osim_setup.hpp"
#include "kinema/io/osim_write.hpp"
#include "kinema/io/trc.hpp"

namespace kinema::fit {
namespace {

using skeleton::OsimBodyId;
using skeleton::OsimCoordinateId;
using skeleton::OsimFrameId;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Ground → pelvis (a custom joint with one translation coordinate `tx` along x: a degree of
// freedom, never scaled) → femur (hip: rotation about z by `hip`, and a translation along y that
// is a function of `hip`, which scales with the pelvis' y factor).
skeleton::OsimModel two_body_model() {
  skeleton::OsimModelDesc d;
  d.name = "two";
  d.bodies = {{.name = "ground"},
              {.name = "pelvis",
               .mass = 10.0,
               .mass_center = math::Vec3(0.1, 0.0, 0.0),
               .inertia = math::Vec3(1.0, 2.0, 3.0).asDiagonal()},
              {.name = "femur",
               .mass = 5.0,
               .mass_center = math::Vec3(0.0, -0.2, 0.0),
               .inertia = math::Vec3(0.1, 0.02, 0.1).asDiagonal()}};
  math::RigidTransform hip_offset;
  hip_offset.translation = math::Vec3(0.05, -0.1, 0.08);
  hip_offset.rotation = math::Quat(Eigen::AngleAxisd(0.3, math::Vec3::UnitX()));
  d.frames = {{.name = "ground", .path = "/ground", .body = OsimBodyId(0)},
              {.name = "pelvis", .path = "/bodyset/pelvis", .body = OsimBodyId(1)},
              {.name = "femur", .path = "/bodyset/femur", .body = OsimBodyId(2)},
              {.name = "pelvis_offset",
               .path = "/jointset/hip/pelvis_offset",
               .body = OsimBodyId(1),
               .body_from_frame = hip_offset}};
  skeleton::OsimJoint root{
      .name = "root", .parent_frame = OsimFrameId(0), .child_frame = OsimFrameId(1)};
  root.transform[3].coordinate = OsimCoordinateId(0);
  root.transform[3].function.shape = skeleton::OsimLinear{1.0, 0.0};
  root.coordinates = {OsimCoordinateId(0)};
  skeleton::OsimJoint hip{
      .name = "hip", .parent_frame = OsimFrameId(3), .child_frame = OsimFrameId(2)};
  hip.transform[0].axis = math::Vec3::UnitZ();
  hip.transform[0].coordinate = OsimCoordinateId(1);
  hip.transform[0].function.shape = skeleton::OsimLinear{1.0, 0.0};
  hip.transform[2].axis = math::Vec3::UnitX();
  hip.transform[4].coordinate = OsimCoordinateId(1);
  hip.transform[4].function.shape = skeleton::OsimLinear{0.01, 0.002};
  hip.coordinates = {OsimCoordinateId(1)};
  d.joints = {root, hip};
  d.coordinates = {
      {.name = "tx", .motion_type = skeleton::OsimMotionType::kTranslational, .joint = 0},
      {.name = "hip", .default_value = 0.2, .joint = 1}};
  d.markers = {{.name = "P1", .frame = OsimFrameId(1), .location = math::Vec3(0.0, 0.0, 0.1)},
               {.name = "P2", .frame = OsimFrameId(1), .location = math::Vec3(0.0, 0.02, -0.1)},
               {.name = "H", .frame = OsimFrameId(2), .location = math::Vec3(0.01, 0.0, 0.0)},
               {.name = "K", .frame = OsimFrameId(2), .location = math::Vec3(0.0, -0.4, 0.01)},
               {.name = "Q", .frame = OsimFrameId(3), .location = math::Vec3(0.0, 0.1, 0.0)}};
  auto model = skeleton::OsimModel::build(std::move(d));
  EXPECT_TRUE(model) << model.error().message;
  return std::move(*model);
}

std::vector<math::Vec3> markers_at(const skeleton::OsimModel& model, std::vector<double> q) {
  std::vector<math::RigidTransform> bodies(model.bodies().size());
  skeleton::osim_forward_kinematics(model, q, bodies);
  std::vector<math::Vec3> out(model.markers().size());
  skeleton::osim_marker_positions(model, bodies, out);
  return out;
}

// A trial whose every frame holds the model's default-pose markers times `k` (so every distance is
// k times the model's), at 10 Hz.
mocap::MarkerTrajectories scaled_trial(const skeleton::OsimModel& model, double k,
                                       std::size_t frames) {
  const auto p = markers_at(model, model.default_coordinates());
  std::vector<std::string> names;
  for (const auto& m : model.markers()) names.push_back(m.name);
  mocap::MarkerTrajectories t = mocap::make_trajectories(names, frames, 10.0);
  for (std::size_t f = 0; f < frames; ++f) {
    for (std::size_t m = 0; m < names.size(); ++m) t.at(f, m) = k * p[m];
  }
  return t;
}

ScaleMeasurement measurement(std::string name,
                             std::vector<std::pair<std::string, std::string>> pairs,
                             std::vector<ScaleMeasurement::BodyAxes> bodies) {
  return {.name = std::move(name), .marker_pairs = std::move(pairs), .bodies = std::move(bodies)};
}

TEST(OpenSimFrameRange, FromTheLastFrameAtOrBeforeTheStartToTheFirstAtOrAfterTheEnd) {
  const std::vector<double> t{0.0, 0.1, 0.2, 0.3, 0.4};
  EXPECT_EQ(*opensim_frame_range(t, 0.15, 0.25), (std::pair<std::size_t, std::size_t>{1, 3}));
  EXPECT_EQ(*opensim_frame_range(t, 0.1, 0.3), (std::pair<std::size_t, std::size_t>{1, 3}));
  EXPECT_EQ(*opensim_frame_range(t, -1.0, 9.0), (std::pair<std::size_t, std::size_t>{0, 4}));
  EXPECT_EQ(*opensim_frame_range(t, 0.2, 0.2), (std::pair<std::size_t, std::size_t>{2, 2}));
  EXPECT_FALSE(opensim_frame_range(t, 0.3, 0.2));
  EXPECT_FALSE(opensim_frame_range({}, 0.0, 1.0));
}

TEST(ScaleFactors, ASubjectTwiceTheModelGivesTwiceTheFactorsOnTheListedAxes) {
  const auto model = two_body_model();
  const auto trial = scaled_trial(model, 2.0, 5);
  ScaleOptions options;
  options.measurements = {measurement("pelvis", {{"P1", "P2"}}, {{.body = "pelvis"}}),
                          measurement("thigh", {{"H", "K"}, {"P1", "K"}},
                                      {{.body = "femur", .axes = {{false, true, false}}}})};
  const auto f = compute_scale_factors(model, trial, options);
  ASSERT_TRUE(f) << f.error().message;
  ASSERT_EQ(f->factors.size(), 3U);
  EXPECT_TRUE(f->factors[0].isApprox(math::Vec3::Ones(), 0.0));
  EXPECT_NEAR((f->factors[1] - math::Vec3::Constant(2.0)).norm(), 0.0, 1e-14);
  EXPECT_NEAR((f->factors[2] - math::Vec3(1.0, 2.0, 1.0)).norm(), 0.0, 1e-14);
  ASSERT_EQ(f->measurements.size(), 2U);
  EXPECT_TRUE(f->measurements[1].used);
  ASSERT_EQ(f->measurements[1].pairs.size(), 2U);
  const auto p = markers_at(model, model.default_coordinates());
  EXPECT_NEAR(f->measurements[1].pairs[1].model_distance, (p[0] - p[3]).norm(), 1e-15);
  EXPECT_NEAR(f->measurements[1].pairs[1].experimental_distance, 2.0 * (p[0] - p[3]).norm(), 1e-14);
  EXPECT_EQ(f->measurements[1].pairs[1].frames, 5U);
  EXPECT_TRUE(f->warnings.empty());
}

// OpenSim averages each frame's distance: with P1 moving along the pair's line by ±d on alternate
// frames the mean distance is the still one, but with P1 moving across it the mean is
// sqrt(L² + d²), which the distance of the mean positions (L) would miss.
TEST(ScaleFactors, TheExperimentalDistanceIsTheMeanOfEachFramesDistanceOverOpenSimsRange) {
  const auto model = two_body_model();
  auto trial = scaled_trial(model, 1.0, 6);
  const auto p = markers_at(model, model.default_coordinates());
  const math::Vec3 along = (p[0] - p[1]).normalized();
  const math::Vec3 across = along.unitOrthogonal();
  const double d = 0.03;
  for (std::size_t f = 0; f < 6; ++f) {
    trial.at(f, 0) = p[0] + (f % 2 == 0 ? d : -d) * across;
  }
  trial.at(0, 0) = math::Vec3::Constant(100.0);  // outside the range
  trial.at(3, 1) = math::Vec3::Constant(kNaN);   // unseen: left out
  ScaleOptions options;
  options.time_range = std::pair{0.15, 0.45};  // frames 1..5 (t = 0.1 … 0.5)
  options.measurements = {measurement("pelvis", {{"P1", "P2"}}, {{.body = "pelvis"}})};
  const auto f = compute_scale_factors(model, trial, options);
  ASSERT_TRUE(f) << f.error().message;
  EXPECT_EQ(f->first_frame, 1U);
  EXPECT_EQ(f->last_frame, 5U);
  const double length = (p[0] - p[1]).norm();
  ASSERT_EQ(f->measurements.size(), 1U);
  EXPECT_EQ(f->measurements[0].pairs[0].frames, 4U);
  EXPECT_NEAR(f->measurements[0].factor, std::hypot(length, d) / length, 1e-14);
}

TEST(ScaleFactors, AMeasurementWithAMissingMarkerIsReportedAndNotUsed) {
  const auto model = two_body_model();
  auto trial = scaled_trial(model, 2.0, 3);
  trial.markers[3] = "K_renamed";  // the data lacks K
  ScaleOptions options;
  options.measurements = {
      measurement("thigh", {{"H", "K"}}, {{.body = "femur"}}),
      measurement("nope", {{"H", "NOPE"}}, {{.body = "femur"}}),
      measurement("empty", {}, {{.body = "femur"}}),
      measurement("pelvis", {{"P1", "P2"}}, {{.body = "pelvis"}, {.body = "no_such_body"}})};
  const auto f = compute_scale_factors(model, trial, options);
  ASSERT_TRUE(f) << f.error().message;
  ASSERT_EQ(f->measurements.size(), 4U);
  EXPECT_FALSE(f->measurements[0].used);
  EXPECT_NE(f->measurements[0].reason.find("static trial has no marker 'K'"), std::string::npos)
      << f->measurements[0].reason;
  EXPECT_FALSE(f->measurements[1].used);
  EXPECT_NE(f->measurements[1].reason.find("model has no marker 'NOPE'"), std::string::npos);
  EXPECT_FALSE(f->measurements[2].used);
  EXPECT_TRUE(f->measurements[3].used);
  EXPECT_TRUE(f->factors[2].isApprox(math::Vec3::Ones(), 0.0));
  EXPECT_NEAR((f->factors[1] - math::Vec3::Constant(2.0)).norm(), 0.0, 1e-14);
  EXPECT_EQ(f->warnings.size(), 4U);  // three measurements unused, one body missing
}

TEST(ScaleFactors, TheScalingOrderDecidesWhoWins) {
  const auto model = two_body_model();
  const auto trial = scaled_trial(model, 2.0, 3);
  ScaleOptions options;
  options.measurements = {measurement("pelvis", {{"P1", "P2"}}, {{.body = "pelvis"}})};
  options.manual_scales = {{.body = "pelvis", .factors = math::Vec3(1.1, 1.2, 1.3)},
                           {.body = "femur", .factors = math::Vec3(0.9, 0.8, 0.7)}};
  const auto later_manual = compute_scale_factors(model, trial, options);
  ASSERT_TRUE(later_manual);
  EXPECT_TRUE(later_manual->factors[1].isApprox(math::Vec3(1.1, 1.2, 1.3), 0.0));
  EXPECT_TRUE(later_manual->factors[2].isApprox(math::Vec3(0.9, 0.8, 0.7), 0.0));
  options.order = {ScaleStep::kManualScale, ScaleStep::kMeasurements};
  const auto later_measured = compute_scale_factors(model, trial, options);
  ASSERT_TRUE(later_measured);
  EXPECT_NEAR((later_measured->factors[1] - math::Vec3::Constant(2.0)).norm(), 0.0, 1e-14);
  EXPECT_TRUE(later_measured->factors[2].isApprox(math::Vec3(0.9, 0.8, 0.7), 0.0));
  options.order = {ScaleStep::kManualScale};  // no measurements: no trial needed
  const auto manual_only = compute_scale_factors(model, mocap::MarkerTrajectories{}, options);
  ASSERT_TRUE(manual_only) << manual_only.error().message;
  EXPECT_TRUE(manual_only->factors[1].isApprox(math::Vec3(1.1, 1.2, 1.3), 0.0));
  options.manual_scales[0].factors.x() = -1.0;
  EXPECT_FALSE(compute_scale_factors(model, trial, options));
  options.order = {ScaleStep::kMeasurements};
  options.time_range = std::pair{0.2, 0.1};
  EXPECT_FALSE(compute_scale_factors(model, trial, options));
}

// A uniform factor k on every body scales every length of the model: at any pose whose
// translation coordinates are 0, every marker in ground is k times the original.
TEST(ScaleModel, AUniformFactorScalesEveryMarkerInGroundAtAnyRotation) {
  const auto model = two_body_model();
  const std::vector<math::Vec3> factors(3, math::Vec3::Constant(1.7));
  const auto scaled = scale_model(model, factors, ScaleOptions{});
  ASSERT_TRUE(scaled) << scaled.error().message;
  for (const double hip : {0.0, 0.2, -0.9}) {
    const auto a = markers_at(model, {0.0, hip});
    const auto b = markers_at(*scaled, {0.0, hip});
    for (std::size_t m = 0; m < a.size(); ++m) {
      EXPECT_NEAR((b[m] - 1.7 * a[m]).norm(), 0.0, 1e-14) << m;
    }
  }
  // The translation degree of freedom is not scaled: tx moves the pelvis by tx.
  const auto moved = markers_at(*scaled, {0.3, 0.0});
  const auto still = markers_at(*scaled, {0.0, 0.0});
  EXPECT_NEAR((moved[0] - still[0] - math::Vec3(0.3, 0.0, 0.0)).norm(), 0.0, 1e-15);
  EXPECT_FALSE(scaled->joints()[0].transform[3].function.multiplier);
}

TEST(ScaleModel, LengthsFollowTheirBodysFactorsComponentWise) {
  const auto model = two_body_model();
  const std::vector<math::Vec3> factors{math::Vec3::Ones(), math::Vec3(1.1, 1.2, 1.3),
                                        math::Vec3(0.9, 0.8, 0.7)};
  const auto scaled = scale_model(model, factors, ScaleOptions{});
  ASSERT_TRUE(scaled) << scaled.error().message;
  EXPECT_TRUE(scaled->frames()[3].body_from_frame.translation.isApprox(
      math::Vec3(0.05 * 1.1, -0.1 * 1.2, 0.08 * 1.3), 1e-15));
  EXPECT_TRUE(scaled->frames()[3].body_from_frame.rotation.isApprox(
      model.frames()[3].body_from_frame.rotation, 0.0));
  EXPECT_TRUE(scaled->markers()[0].location.isApprox(math::Vec3(0.0, 0.0, 0.13), 1e-15));
  EXPECT_TRUE(scaled->markers()[3].location.isApprox(math::Vec3(0.0, -0.32, 0.007), 1e-15));
  EXPECT_TRUE(scaled->markers()[4].location.isApprox(math::Vec3(0.0, 0.12, 0.0), 1e-15));
  EXPECT_TRUE(scaled->bodies()[1].mass_center.isApprox(math::Vec3(0.11, 0.0, 0.0), 1e-15));
  EXPECT_TRUE(scaled->bodies()[2].mass_center.isApprox(math::Vec3(0.0, -0.16, 0.0), 1e-15));
  // The hip's y translation (a function of hip) takes the parent's (pelvis') y factor.
  const auto& axis = scaled->joints()[1].transform[4];
  EXPECT_TRUE(axis.function.multiplier);
  EXPECT_NEAR(skeleton::value(axis.function, 0.5), 1.2 * (0.01 * 0.5 + 0.002), 1e-16);
  EXPECT_NEAR(skeleton::value(scaled->joints()[1].transform[3].function, 0.5), 0.0, 0.0);
  EXPECT_FALSE(scale_model(model, std::vector<math::Vec3>(2, math::Vec3::Ones()), {}));
  EXPECT_FALSE(scale_model(
      model, std::vector<math::Vec3>{math::Vec3::Ones(), math::Vec3::Zero(), math::Vec3::Ones()},
      {}));
}

TEST(ScaleModel, MassAndInertiaFollowOpenSimsRules) {
  const auto model = two_body_model();
  const std::vector<math::Vec3> uniform(3, math::Vec3::Constant(2.0));
  // Mass scaled with the volume, inertia by mass and length squared.
  const auto free = scale_model(model, uniform, ScaleOptions{});
  ASSERT_TRUE(free);
  EXPECT_DOUBLE_EQ(free->bodies()[1].mass, 80.0);
  EXPECT_TRUE(free->bodies()[1].inertia.isApprox(32.0 * model.bodies()[1].inertia, 1e-15));
  // Preserved distribution: masses and inertias kept (OpenSim 4.0), or inertia by size only.
  ScaleOptions keep;
  keep.preserve_mass_distribution = true;
  const auto kept = scale_model(model, uniform, keep);
  ASSERT_TRUE(kept);
  EXPECT_EQ(kept->bodies()[2].mass, 5.0);
  EXPECT_TRUE(kept->bodies()[2].inertia.isApprox(model.bodies()[2].inertia, 0.0));
  keep.preserved_inertia_follows_size = true;
  const auto sized = scale_model(model, uniform, keep);
  ASSERT_TRUE(sized);
  EXPECT_EQ(sized->bodies()[2].mass, 5.0);
  EXPECT_TRUE(sized->bodies()[2].inertia.isApprox(4.0 * model.bodies()[2].inertia, 1e-15));
  // A subject mass: every body in proportion, inertias with their masses.
  keep.preserved_inertia_follows_size = false;
  keep.subject_mass = 60.0;
  const auto heavy = scale_model(model, uniform, keep);
  ASSERT_TRUE(heavy);
  EXPECT_NEAR(heavy->bodies()[1].mass, 40.0, 1e-13);
  EXPECT_NEAR(heavy->bodies()[2].mass, 20.0, 1e-13);
  EXPECT_TRUE(heavy->bodies()[2].inertia.isApprox(4.0 * model.bodies()[2].inertia, 1e-14));
  ScaleOptions both;
  both.subject_mass = 60.0;  // after the volume scaling: 80 + 40 → 60
  const auto mixed = scale_model(model, uniform, both);
  ASSERT_TRUE(mixed);
  EXPECT_NEAR(mixed->bodies()[1].mass, 40.0, 1e-13);
  EXPECT_TRUE(mixed->bodies()[1].inertia.isApprox(32.0 * 0.5 * model.bodies()[1].inertia, 1e-14));
}

// Non-uniform factors: OpenSim models the body as a cylinder along its smallest principal moment
// (here y: I = m (L²/12 + r²/4), m (L²/12 + r²/4), m r²/2) and rescales radius and length.
TEST(ScaleModel, NonUniformFactorsRescaleACylinder) {
  const double m = 5.0;
  const double r = 0.04;
  const double length = 0.4;
  const double side = m * (length * length / 12.0 + r * r / 4.0);
  skeleton::OsimModelDesc d = two_body_model().description();
  d.bodies[2].inertia = math::Vec3(side, 0.5 * m * r * r, side).asDiagonal();
  d.bodies[2].inertia(0, 1) = d.bodies[2].inertia(1, 0) = 0.001;
  const auto model = skeleton::OsimModel::build(d);
  ASSERT_TRUE(model);
  const double a = 1.1;  // radial
  const double b = 1.3;  // along the axis
  const std::vector<math::Vec3> factors{math::Vec3::Ones(), math::Vec3::Ones(),
                                        math::Vec3(a, b, a)};
  const auto scaled = scale_model(*model, factors, ScaleOptions{});
  ASSERT_TRUE(scaled);
  const double m2 = m * a * b * a;
  const double r2 = r * a;
  const double l2 = length * b;
  const math::Mat3& inertia = scaled->bodies()[2].inertia;
  EXPECT_NEAR(scaled->bodies()[2].mass, m2, 1e-14);
  EXPECT_NEAR(inertia(1, 1), 0.5 * m2 * r2 * r2, 1e-15);
  EXPECT_NEAR(inertia(0, 0), m2 * (l2 * l2 / 12.0 + r2 * r2 / 4.0), 1e-15);
  EXPECT_NEAR(inertia(2, 2), inertia(0, 0), 1e-15);
  EXPECT_NEAR(inertia(0, 1), 0.001 * a * b * a * b * a, 1e-16);
  EXPECT_NEAR(inertia(1, 0), inertia(0, 1), 0.0);
}

TEST(UpdateMarkerSet, ReplacesByNameThenAppends) {
  const auto model = two_body_model();
  const std::vector<skeleton::OsimMarker> extra{
      {.name = "H", .frame = OsimFrameId(1), .location = math::Vec3(1.0, 2.0, 3.0)},
      {.name = "NEW", .frame = OsimFrameId(2), .fixed = true}};
  const auto updated = update_marker_set(model, extra);
  ASSERT_TRUE(updated) << updated.error().message;
  ASSERT_EQ(updated->markers().size(), 6U);
  EXPECT_EQ(updated->markers()[2].name, "K");
  EXPECT_EQ(updated->markers()[4].name, "H");
  EXPECT_EQ(updated->markers()[4].frame, OsimFrameId(1));
  EXPECT_EQ(updated->markers()[5].name, "NEW");
  const std::vector<skeleton::OsimMarker> bad{{.name = "X", .frame = OsimFrameId(99)}};
  EXPECT_FALSE(update_marker_set(model, bad));
}

// ---- OpenSim's own outputs for gait2354 and subject01 ----------------------------------------

// The Scale setup as fit's options (the CLI does the same conversion).
ScaleOptions options_of(const io::OsimScaleSetup& setup) {
  ScaleOptions o;
  o.order.clear();
  for (const auto& step : setup.scaling_order) {
    o.order.push_back(step == "manualScale" ? ScaleStep::kManualScale : ScaleStep::kMeasurements);
  }
  for (const auto& m : setup.measurements) {
    if (!m.apply) continue;
    ScaleMeasurement out{.name = m.name, .marker_pairs = m.marker_pairs};
    for (const auto& [body, axes] : m.bodies) {
      ScaleMeasurement::BodyAxes b{.body = body, .axes = {{false, false, false}}};
      for (const auto& a : axes) b.axes[a == "X" ? 0U : a == "Y" ? 1U : 2U] = true;
      out.bodies.push_back(b);
    }
    o.measurements.push_back(std::move(out));
  }
  for (const auto& s : setup.manual_scales) {
    if (s.apply) o.manual_scales.push_back({.body = s.segment, .factors = s.scales});
  }
  o.time_range = setup.scaler_time_range;
  o.preserve_mass_distribution = setup.preserve_mass_distribution;
  o.subject_mass = setup.mass;
  return o;
}

struct Subject01 {
  skeleton::OsimModel generic;
  skeleton::OsimModel reference;  // subject01_scaledOnly.osim
  ScaleOptions options;
  mocap::MarkerTrajectories trial;
};

std::optional<Subject01> load_subject01(const std::filesystem::path& data) {
  const auto dir = data / "opensim" / "gait2354_subject01_walk";
  const auto model = io::read_osim(dir / "gait2354_simbody.osim");
  EXPECT_TRUE(model) << model.error().message;
  const auto setup = io::read_osim_scale_setup(dir / "subject01_Setup_Scale.xml");
  EXPECT_TRUE(setup) << setup.error().message;
  if (!model || !setup) return std::nullopt;
  const auto markers = io::read_osim_marker_set(dir / setup->marker_set_file, *model);
  EXPECT_TRUE(markers) << markers.error().message;
  const auto reference = io::read_osim(dir / "reference" / "subject01_scaledOnly.osim");
  EXPECT_TRUE(reference) << reference.error().message;
  const auto trial = io::read_trc(dir / setup->scaler_marker_file);
  EXPECT_TRUE(trial) << trial.error().message;
  if (!markers || !reference || !trial) return std::nullopt;
  auto generic = update_marker_set(*model, *markers);
  EXPECT_TRUE(generic) << generic.error().message;
  if (!generic) return std::nullopt;
  return Subject01{std::move(*generic), std::move(*reference), options_of(*setup),
                   trial->trajectories};
}

// The factors OpenSim wrote in subject01_scaleSet_applied.xml (six significant digits), and the
// full-precision ones it left in the scaled model's joint multipliers (the factor of each joint's
// parent body).
TEST(ScaleOpenSim, Subject01FactorsEqualOpenSims) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  auto s = load_subject01(data);
  ASSERT_TRUE(s);
  const auto f = compute_scale_factors(s->generic, s->trial, s->options);
  ASSERT_TRUE(f) << f.error().message;
  // gait2354 has no patellae: the thigh measurement's patella_r, patella_l are ignored, as OpenSim.
  EXPECT_EQ(f->warnings, (std::vector<std::string>{
                             "measurement 'thigh': the model has no body 'patella_r' (ignored)",
                             "measurement 'thigh': the model has no body 'patella_l' (ignored)"}));
  const std::map<std::string, double> applied{
      {"ground", 1.0},       {"pelvis", 1.02458},  {"femur_r", 1.14724}, {"tibia_r", 0.988523},
      {"talus_r", 1.11398},  {"calcn_r", 1.02708}, {"toes_r", 1.02708},  {"femur_l", 1.14724},
      {"tibia_l", 0.988523}, {"talus_l", 1.11398}, {"calcn_l", 1.02708}, {"toes_l", 1.02708},
      {"torso", 1.07972}};
  ASSERT_EQ(f->bodies.size(), applied.size());
  for (std::size_t b = 0; b < f->bodies.size(); ++b) {
    const double expected = applied.at(f->bodies[b]);
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_NEAR(f->factors[b][axis], expected, 5e-6 * expected) << f->bodies[b];
    }
  }
  const std::map<std::string, double> precise{{"pelvis", 1.02457703783319},
                                              {"talus_r", 1.11397807405311},
                                              {"calcn_r", 1.02708476828216},
                                              {"femur_r", 1.14724},
                                              {"tibia_r", 0.988523}};
  for (const auto& [body, expected] : precise) {
    const std::size_t b = s->generic.find_body(body).index();
    EXPECT_NEAR(f->factors[b].x(), expected, 2e-14 * expected) << body;
  }
  ASSERT_EQ(f->measurements.size(), 5U);  // torso, pelvis, thigh, shank, foot
  for (const auto& m : f->measurements) EXPECT_TRUE(m.used) << m.name;
  EXPECT_EQ(f->last_frame - f->first_frame + 1, 61U);
}

// The scaled model against OpenSim's scaled (unplaced) model: frames, markers, mass centres and
// inertias (OpenSim 4.0 wrote vectors to six significant digits: 5e-6 relative), masses (full
// precision) and the joints' translation multipliers.
TEST(ScaleOpenSim, Subject01ScaledModelEqualsOpenSims) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  auto s = load_subject01(data);
  ASSERT_TRUE(s);
  const auto f = compute_scale_factors(s->generic, s->trial, s->options);
  ASSERT_TRUE(f) << f.error().message;
  const auto scaled = scale_model(s->generic, f->factors, s->options);
  ASSERT_TRUE(scaled) << scaled.error().message;
  const auto& ref = s->reference;
  constexpr double kRel6 = 5e-6;
  auto near6 = [&](const math::Vec3& a, const math::Vec3& b) {
    return ((a - b).array().abs() <= kRel6 * b.array().abs() + 1e-12).all();
  };
  ASSERT_EQ(scaled->bodies().size(), ref.bodies().size());
  double total = 0.0;
  for (const auto& body : scaled->bodies()) {
    const auto& r = ref.bodies()[ref.find_body(body.name).index()];
    EXPECT_NEAR(body.mass, r.mass, 1e-12 * r.mass) << body.name;
    EXPECT_TRUE(near6(body.mass_center, r.mass_center)) << body.name;
    EXPECT_TRUE(near6(body.inertia.diagonal(), r.inertia.diagonal())) << body.name;
    total += body.mass;
  }
  EXPECT_NEAR(total, 72.6, 1e-12);
  std::size_t frames = 0;
  for (const auto& frame : scaled->frames()) {
    for (const auto& r : ref.frames()) {
      if (r.path != frame.path) continue;
      ++frames;
      EXPECT_TRUE(near6(frame.body_from_frame.translation, r.body_from_frame.translation))
          << frame.path << ": " << frame.body_from_frame.translation.transpose() << " vs "
          << r.body_from_frame.translation.transpose();
    }
  }
  EXPECT_EQ(frames, ref.frames().size());
  ASSERT_EQ(scaled->markers().size(), ref.markers().size());
  for (const auto& marker : scaled->markers()) {
    const auto& r = ref.markers()[ref.find_marker(marker.name)];
    EXPECT_TRUE(near6(marker.location, r.location))
        << marker.name << ": " << marker.location.transpose() << " vs " << r.location.transpose();
  }
  for (const auto& joint : scaled->joints()) {
    const auto& r = ref.joints()[ref.find_joint(joint.name)];
    for (std::size_t i = 3; i < 6; ++i) {
      EXPECT_EQ(joint.transform[i].function.multiplier, r.transform[i].function.multiplier)
          << joint.name << " " << i;
      EXPECT_NEAR(joint.transform[i].function.scale, r.transform[i].function.scale,
                  1e-13 * r.transform[i].function.scale)
          << joint.name << " " << i;
      for (const double q : {-1.5, -0.7, 0.0, 0.1}) {
        EXPECT_NEAR(skeleton::value(joint.transform[i].function, q),
                    skeleton::value(r.transform[i].function, q), 1e-13)
            << joint.name << " " << i;
      }
    }
  }
  // Forward kinematics agrees: every marker in ground at the generic model's default pose (the
  // reference file's pelvis_ty default is 1.015 m where the generic one's is 0.95 m: OpenSim's
  // example run did not come from this exact generic file there; scaling keeps coordinates).
  const auto a = markers_at(*scaled, scaled->default_coordinates());
  std::vector<double> q(ref.coordinates().size());
  for (std::size_t c = 0; c < q.size(); ++c) {
    const auto id = scaled->find_coordinate(ref.coordinates()[c].name);
    ASSERT_TRUE(id.valid());
    q[c] = scaled->default_coordinates()[id.index()];
  }
  const auto b = markers_at(ref, q);
  for (std::size_t m = 0; m < a.size(); ++m) {
    EXPECT_LT((a[m] - b[ref.find_marker(scaled->markers()[m].name)]).norm(), 2e-6)
        << scaled->markers()[m].name;
  }
}

// The scaled model written into the generic model's document (with the marker set's markers
// added) reads back as the library's scaled model.
TEST(ScaleOpenSim, Subject01ScaledModelWrittenReadsBackTheSame) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  auto s = load_subject01(data);
  ASSERT_TRUE(s);
  const auto f = compute_scale_factors(s->generic, s->trial, s->options);
  ASSERT_TRUE(f);
  const auto scaled = scale_model(s->generic, f->factors, s->options);
  ASSERT_TRUE(scaled);
  const auto text =
      core::read_file(data / "opensim" / "gait2354_subject01_walk" / "gait2354_simbody.osim");
  ASSERT_TRUE(text);
  const auto out = io::format_osim(*text, *scaled);
  ASSERT_TRUE(out) << out.error().to_string();
  const auto back = io::parse_osim(*out);
  ASSERT_TRUE(back) << back.error().to_string();
  ASSERT_EQ(back->markers().size(), scaled->markers().size());
  for (std::size_t b = 0; b < scaled->bodies().size(); ++b) {
    EXPECT_EQ(back->bodies()[b].mass, scaled->bodies()[b].mass);
    EXPECT_EQ(back->bodies()[b].mass_center, scaled->bodies()[b].mass_center);
    EXPECT_EQ(back->bodies()[b].inertia, scaled->bodies()[b].inertia);
  }
  for (const auto& m : scaled->markers()) {
    const auto& n = back->markers()[back->find_marker(m.name)];
    EXPECT_EQ(n.location, m.location) << m.name;
    EXPECT_EQ(back->frames()[n.frame.index()].path, scaled->frames()[m.frame.index()].path);
  }
  for (std::size_t j = 0; j < scaled->joints().size(); ++j) {
    for (std::size_t i = 3; i < 6; ++i) {
      EXPECT_EQ(back->joints()[j].transform[i].function.scale,
                scaled->joints()[j].transform[i].function.scale);
    }
  }
  const auto a = markers_at(*scaled, scaled->default_coordinates());
  const auto b = markers_at(*back, back->default_coordinates());
  for (std::size_t m = 0; m < a.size(); ++m) {
    EXPECT_LT((a[m] - b[back->find_marker(scaled->markers()[m].name)]).norm(), 1e-15);
  }
}

}  // namespace
}  // namespace kinema::fit
