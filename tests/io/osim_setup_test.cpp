// OpenSim setup files: the gait2354 IK (3.x) and Scale (2.x) setups and marker set (2.x),
// Pose2Sim's 4.x setups, a 2.x IKTool whose task set is in another file, and exact errors.
#include "kinema/io/osim_setup.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "kinema_test/paths.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/core/file.hpp"
#include "kinema/io/osim.hpp"

namespace kinema::io {
namespace {

namespace fs = std::filesystem;

fs::path gait(const fs::path& data) { return data / "opensim" / "gait2354_subject01_walk"; }

const OsimMarkerTask* marker_task(const OsimTaskSet& set, const std::string& name) {
  const auto it = std::find_if(set.markers.begin(), set.markers.end(),
                               [&](const OsimMarkerTask& t) { return t.name == name; });
  return it == set.markers.end() ? nullptr : &*it;
}

TEST(OsimSetupSharedData, Gait2354IkSetup) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  auto s = read_osim_ik_setup(gait(data) / "subject01_Setup_IK.xml");
  ASSERT_TRUE(s) << s.error().to_string();
  EXPECT_EQ(s->version, 30000);
  EXPECT_EQ(s->name, "subject01");
  EXPECT_EQ(s->model_file, "subject01_simbody.osim");
  EXPECT_EQ(s->marker_file, "subject01_walk1.trc");
  EXPECT_EQ(s->coordinate_file, "");
  EXPECT_EQ(s->output_motion_file, "subject01_walk1_ik.mot");
  ASSERT_TRUE(s->time_range);
  EXPECT_DOUBLE_EQ(s->time_range->first, 0.4);
  EXPECT_DOUBLE_EQ(s->time_range->second, 1.6);
  EXPECT_DOUBLE_EQ(s->accuracy, 1e-5);
  EXPECT_DOUBLE_EQ(s->constraint_weight, 20.0);
  ASSERT_EQ(s->tasks.markers.size(), 31U);
  ASSERT_EQ(s->tasks.coordinates.size(), 4U);
  ASSERT_NE(marker_task(s->tasks, "R.ASIS"), nullptr);
  EXPECT_DOUBLE_EQ(marker_task(s->tasks, "R.ASIS")->weight, 10.0);
  EXPECT_DOUBLE_EQ(marker_task(s->tasks, "Top.Head")->weight, 0.1);
  EXPECT_EQ(s->tasks.coordinates[0].name, "subtalar_angle_r");
  EXPECT_DOUBLE_EQ(s->tasks.coordinates[0].weight, 1000.0);
  EXPECT_EQ(s->tasks.coordinates[0].target, OsimCoordinateTarget::kDefaultValue);
  // Every task names a marker or coordinate of the scaled model.
  auto model = read_osim(gait(data) / "reference" / "subject01_simbody.osim");
  ASSERT_TRUE(model);
  for (const auto& t : s->tasks.markers)
    EXPECT_LT(model->find_marker(t.name), model->markers().size()) << t.name;
  for (const auto& t : s->tasks.coordinates)
    EXPECT_TRUE(model->find_coordinate(t.name).valid()) << t.name;
  EXPECT_EQ(osim_setup_path(gait(data) / "subject01_Setup_IK.xml", s->marker_file),
            gait(data) / "subject01_walk1.trc");
}

TEST(OsimSetupSharedData, Gait2354ScaleSetupAndMarkerSet) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  auto s = read_osim_scale_setup(gait(data) / "subject01_Setup_Scale.xml");
  ASSERT_TRUE(s) << s.error().to_string();
  EXPECT_EQ(s->version, 20302);
  EXPECT_DOUBLE_EQ(s->mass, 72.6);
  EXPECT_DOUBLE_EQ(s->height, 1803.4);
  EXPECT_EQ(s->model_file, "gait2354_simbody.osim");
  EXPECT_EQ(s->marker_set_file, "gait2354_Scale_MarkerSet.xml");
  EXPECT_EQ(s->scaling_order, (std::vector<std::string>{"measurements", "manualScale"}));
  ASSERT_EQ(s->measurements.size(), 5U);
  EXPECT_EQ(s->measurements[0].name, "torso");
  ASSERT_EQ(s->measurements[0].marker_pairs.size(), 1U);
  EXPECT_EQ(s->measurements[0].marker_pairs[0].first, "V.Sacral");
  EXPECT_EQ(s->measurements[0].marker_pairs[0].second, "Top.Head");
  ASSERT_EQ(s->measurements[0].bodies.size(), 1U);
  EXPECT_EQ(s->measurements[0].bodies[0].first, "torso");
  EXPECT_EQ(s->measurements[0].bodies[0].second, (std::vector<std::string>{"X", "Y", "Z"}));
  ASSERT_EQ(s->manual_scales.size(), 4U);
  EXPECT_EQ(s->manual_scales[0].segment, "femur_r");
  EXPECT_DOUBLE_EQ(s->manual_scales[0].scales.x(), 1.14724);
  EXPECT_EQ(s->scaler_marker_file, "subject01_static.trc");
  ASSERT_TRUE(s->scaler_time_range);
  EXPECT_DOUBLE_EQ(s->scaler_time_range->second, 2.0);
  EXPECT_TRUE(s->preserve_mass_distribution);
  EXPECT_EQ(s->scaled_model_file, "subject01_scaledOnly.osim");
  EXPECT_EQ(s->output_scale_file, "subject01_scaleSet_applied.xml");
  EXPECT_TRUE(s->placer_apply);
  EXPECT_EQ(s->placer_tasks.markers.size(), 39U);
  EXPECT_EQ(s->placer_tasks.coordinates.size(), 5U);
  ASSERT_TRUE(s->placer_time_range);
  EXPECT_DOUBLE_EQ(s->placer_time_range->second, 1.01);
  EXPECT_EQ(s->placed_model_file, "subject01_simbody.osim");
  EXPECT_EQ(osim_setup_path(gait(data) / "x.xml", s->placer_output_marker_file), fs::path());
  EXPECT_DOUBLE_EQ(s->max_marker_movement, -1.0);

  // The 2.x marker set (markers by <body>) on the generic model: the scaled model's 39 markers.
  auto generic = read_osim(gait(data) / "gait2354_simbody.osim");
  ASSERT_TRUE(generic);
  auto markers = read_osim_marker_set(gait(data) / s->marker_set_file, *generic);
  ASSERT_TRUE(markers) << markers.error().to_string();
  auto scaled = read_osim(gait(data) / "reference" / "subject01_simbody.osim");
  ASSERT_TRUE(scaled);
  ASSERT_EQ(markers->size(), scaled->markers().size());
  for (std::size_t m = 0; m < markers->size(); ++m) {
    const auto& mine = (*markers)[m];
    const auto& theirs = scaled->markers()[scaled->find_marker(mine.name)];
    EXPECT_EQ(generic->frames()[mine.frame.index()].path,
              scaled->frames()[theirs.frame.index()].path)
        << mine.name;
  }
  EXPECT_EQ((*markers)[0].name, "Sternum");
  EXPECT_DOUBLE_EQ((*markers)[0].location.y(), 0.3);
}

TEST(OsimSetupSharedData, Pose2SimSetupsOfVersion4) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const fs::path dir =
      data / "multicam" / "pose2sim_demo" / "reference_extra" / "opensim_ik_df99cfc";
  auto ik = read_osim_ik_setup(dir / "IK_Setup_Pose2Sim_Body25b.xml");
  ASSERT_TRUE(ik) << ik.error().to_string();
  EXPECT_EQ(ik->version, 40000);
  EXPECT_EQ(ik->tasks.markers.size(), 21U);
  ASSERT_TRUE(ik->time_range);
  EXPECT_DOUBLE_EQ(ik->time_range->second, 1.6666666666666667);
  EXPECT_EQ(osim_setup_path(dir / "IK_Setup_Pose2Sim_Body25b.xml", ik->coordinate_file),
            fs::path());
  auto scale = read_osim_scale_setup(dir / "Scaling_Setup_Pose2Sim_Body25b.xml");
  ASSERT_TRUE(scale) << scale.error().to_string();
  EXPECT_EQ(scale->version, 40000);
  EXPECT_DOUBLE_EQ(scale->mass, 69.0);
  EXPECT_EQ(scale->model_file, "Model_Pose2Sim_Body25b.osim");
  EXPECT_EQ(scale->measurements.size(), 8U);
  EXPECT_EQ(scale->placer_tasks.markers.size(), 21U);
}

TEST(OsimSetup, Version2IkToolWithItsTaskSetInAnotherFile) {
  const fs::path dir = test::binary_dir() / "test-output" / "osim-setup";
  fs::create_directories(dir);
  ASSERT_TRUE(core::write_file_atomic(
      dir / "tasks.xml",
      "<?xml version=\"1.0\"?>\n<OpenSimDocument Version=\"20201\">\n<IKTaskSet name=\"t\">"
      "<objects>\n<IKMarkerTask name=\"A\"><weight>2</weight></IKMarkerTask>\n"
      "<IKCoordinateTask name=\"knee\"><apply>true</apply><weight>5</weight><from_file>true"
      "</from_file></IKCoordinateTask>\n<IKCoordinateTask name=\"hip\"><weight>1</weight><value>"
      "0.25</value></IKCoordinateTask>\n</objects></IKTaskSet>\n</OpenSimDocument>\n"));
  ASSERT_TRUE(core::write_file_atomic(
      dir / "setup_ik.xml",
      "<?xml version=\"1.0\"?>\n<OpenSimDocument Version=\"20201\">\n<IKTool name=\"old\">\n"
      "<model_file> model.osim </model_file>\n<IKTaskSet file=\"tasks.xml\"/>\n"
      "<IKTrialSet><objects><IKTrial name=\"first\">\n<marker_file> walk.trc </marker_file>\n"
      "<time_range> 0.5 2.0 </time_range>\n<output_motion_file> out.mot </output_motion_file>\n"
      "</IKTrial></objects></IKTrialSet>\n</IKTool>\n</OpenSimDocument>\n"));
  auto s = read_osim_ik_setup(dir / "setup_ik.xml");
  ASSERT_TRUE(s) << s.error().to_string();
  EXPECT_EQ(s->version, 20201);
  EXPECT_EQ(s->model_file, "model.osim");
  EXPECT_EQ(s->marker_file, "walk.trc");
  EXPECT_EQ(s->output_motion_file, "out.mot");
  EXPECT_DOUBLE_EQ(s->time_range->first, 0.5);
  EXPECT_TRUE(std::isinf(s->constraint_weight));
  EXPECT_EQ(s->tasks.task_set_file, "tasks.xml");
  ASSERT_EQ(s->tasks.markers.size(), 1U);
  EXPECT_DOUBLE_EQ(s->tasks.markers[0].weight, 2.0);
  ASSERT_EQ(s->tasks.coordinates.size(), 2U);
  EXPECT_EQ(s->tasks.coordinates[0].target, OsimCoordinateTarget::kFromFile);
  EXPECT_EQ(s->tasks.coordinates[1].target, OsimCoordinateTarget::kManualValue);
  EXPECT_DOUBLE_EQ(s->tasks.coordinates[1].value, 0.25);
  // parse_* alone reports the reference and leaves the tasks empty.
  auto parsed = parse_osim_ik_setup(*core::read_file(dir / "setup_ik.xml"), "setup_ik.xml");
  ASSERT_TRUE(parsed);
  EXPECT_EQ(parsed->tasks.task_set_file, "tasks.xml");
  EXPECT_TRUE(parsed->tasks.markers.empty());
}

TEST(OsimSetup, BrokenSetupsFailWithTheLine) {
  const auto ik_error = [](const std::string& text) {
    auto s = parse_osim_ik_setup(text, "ik.xml");
    return s ? std::string("(read)") : s.error().to_string();
  };
  EXPECT_EQ(ik_error("<OpenSimDocument Version=\"40000\">\n<ScaleTool/>\n</OpenSimDocument>"),
            "ik.xml:1: an IK setup needs an <InverseKinematicsTool> (OpenSim 3.x, 4.x) or an "
            "<IKTool> (2.x)");
  EXPECT_EQ(ik_error("<InverseKinematicsTool name=\"a\">\n<time_range>2 1</time_range>\n"
                     "</InverseKinematicsTool>"),
            "ik.xml:2: <time_range> of <InverseKinematicsTool name=\"a\"> runs backwards (2 to 1)");
  EXPECT_EQ(ik_error("<InverseKinematicsTool>\n<IKTaskSet><objects>\n<IKCoordinateTask name=\"k\">"
                     "\n<value_type>guess</value_type></IKCoordinateTask></objects></IKTaskSet>"
                     "</InverseKinematicsTool>"),
            "ik.xml:4: <value_type> of <IKCoordinateTask name=\"k\"> is 'guess'; it must be "
            "default_value, manual_value or from_file");
  EXPECT_EQ(
      ik_error("<InverseKinematicsTool>\n<accuracy>fine</accuracy>\n</InverseKinematicsTool>"),
      "ik.xml:2: <accuracy> of <InverseKinematicsTool>: 'fine' is not a finite number");
  EXPECT_EQ(ik_error("<InverseKinematicsTool>\n<IKTaskSet><objects>\n<IKMarkerTask/>"
                     "</objects></IKTaskSet></InverseKinematicsTool>"),
            "ik.xml:3: <IKMarkerTask> needs a name attribute");
  auto scale = parse_osim_scale_setup(
      "<ScaleTool>\n<ModelScaler><MeasurementSet><objects><Measurement name=\"m\">\n"
      "<MarkerPairSet><objects>\n<MarkerPair><markers> A </markers></MarkerPair>\n"
      "</objects></MarkerPairSet></Measurement></objects></MeasurementSet></ModelScaler>"
      "</ScaleTool>",
      "scale.xml");
  ASSERT_FALSE(scale);
  EXPECT_EQ(scale.error().to_string(),
            "scale.xml:4: a <MarkerPair> of measurement 'm' names 1 markers; it needs two");
  auto order = parse_osim_scale_setup(
      "<ScaleTool>\n<ModelScaler>\n<scaling_order> manual </scaling_order>\n</ModelScaler>"
      "</ScaleTool>",
      "scale.xml");
  ASSERT_FALSE(order);
  EXPECT_EQ(order.error().to_string(),
            "scale.xml:3: <scaling_order> of <ModelScaler> names 'manual'; it lists measurements "
            "and manualScale");
}

TEST(OsimSetup, TheFuzzSeedsReadAsWritten) {
  const fs::path seeds = test::source_dir() / "tests" / "data" / "fuzz" / "fuzz_osim_setup";
  const auto body = [&](const char* file) { return core::read_file(seeds / file)->substr(1); };
  auto ik = parse_osim_ik_setup(body("ik4.xml"), "ik4.xml");
  ASSERT_TRUE(ik) << ik.error().to_string();
  EXPECT_TRUE(std::isinf(ik->constraint_weight));
  EXPECT_TRUE(ik->report_marker_locations);
  ASSERT_EQ(ik->tasks.coordinates.size(), 1U);
  EXPECT_EQ(ik->tasks.coordinates[0].target, OsimCoordinateTarget::kManualValue);
  auto backwards = parse_osim_ik_setup(body("ik2_backwards.xml"), "ik2.xml");
  ASSERT_FALSE(backwards);
  EXPECT_EQ(backwards.error().message,
            "<time_range> of <IKTrial name=\"t\"> runs backwards (1 to 0)");
  auto scale = parse_osim_scale_setup(body("scale4.xml"), "scale4.xml");
  ASSERT_TRUE(scale) << scale.error().to_string();
  ASSERT_EQ(scale->manual_scales.size(), 1U);
  EXPECT_DOUBLE_EQ(scale->manual_scales[0].scales.y(), 1.1);
  EXPECT_EQ(scale->measurements.at(0).bodies.at(0).first, "femur");
  EXPECT_EQ(scale->placer_tasks.markers.size(), 1U);
}

TEST(OsimSetup, MarkerSetsOnTheTestModel) {
  auto model = read_osim(test::source_dir() / "tests" / "data" / "osim" / "test_leg.osim");
  ASSERT_TRUE(model);
  auto markers = parse_osim_marker_set(
      "<MarkerSet><objects>\n<Marker name=\"A\"><socket_parent_frame>/jointset/ankle/shank_offset"
      "</socket_parent_frame><location>1 2 3</location><fixed>true</fixed></Marker>\n"
      "<Marker name=\"B\"><body>thigh</body></Marker>\n</objects></MarkerSet>",
      *model, "m.xml");
  ASSERT_TRUE(markers) << markers.error().to_string();
  ASSERT_EQ(markers->size(), 2U);
  EXPECT_EQ(model->frames()[(*markers)[0].frame.index()].path, "/jointset/ankle/shank_offset");
  EXPECT_TRUE((*markers)[0].fixed);
  EXPECT_EQ(model->frames()[(*markers)[1].frame.index()].body, model->find_body("thigh"));
  auto bad = parse_osim_marker_set(
      "<MarkerSet><objects>\n<Marker name=\"C\"><body>wing</body></Marker>\n</objects></MarkerSet>",
      *model, "m.xml");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().to_string(),
            "m.xml:2: <Marker name=\"C\"> is on '/bodyset/wing', which names no frame of model "
            "'test_leg'");
}

}  // namespace
}  // namespace kinema::io
