// `kinema fit scale`, in process: manual scales of a setup on the test leg (no static trial
// needed), one-line errors with no output left behind, and (with ../shared/data) OpenSim's
// subject01 Scale setup: the files it names, the scaled model equal to OpenSim's, the JSON report,
// and the marker placement (the placed model and its static pose, checked through the files).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kinema_test/cli_runner.hpp"
#include "kinema_test/paths.hpp"
#include "kinema_test/reduced.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/core/file.hpp"
#include "kinema/io/osim.hpp"
#include "kinema/io/sto.hpp"
#include "kinema/io/trc.hpp"
#include "kinema/math/rigid_transform.hpp"
#include "kinema/mocap/camera/marker_trajectories.hpp"
#include "kinema/skeleton/osim_model.hpp"

namespace kinema::cli {
namespace {

namespace fs = std::filesystem;
using test::run_cli;

fs::path scratch() {
  const fs::path dir = test::binary_dir() / "fit_scale_command_test";
  fs::create_directories(dir);
  return dir;
}

fs::path test_model() { return test::source_dir() / "tests" / "data" / "osim" / "test_leg.osim"; }

// A 4.x Scale setup with manual scales only (no measurements: no static trial needed).
fs::path manual_setup(const std::string& name, const std::string& placer_apply) {
  const fs::path file = scratch() / name;
  const std::string text = fmt::format(
      "<OpenSimDocument Version=\"40000\"><ScaleTool name=\"s\"><mass>-1</mass>"
      "<GenericModelMaker><model_file>{}</model_file></GenericModelMaker>"
      "<ModelScaler><apply>true</apply><scaling_order>manualScale</scaling_order>"
      "<ScaleSet><objects><Scale><scales>2 3 4</scales><segment>pelvis</segment>"
      "<apply>true</apply></Scale><Scale><scales>5 5 5</scales><segment>thigh</segment>"
      "<apply>false</apply></Scale></objects></ScaleSet>"
      "<preserve_mass_distribution>true</preserve_mass_distribution></ModelScaler>"
      "<MarkerPlacer><apply>{}</apply></MarkerPlacer></ScaleTool></OpenSimDocument>",
      test_model().string(), placer_apply);
  EXPECT_TRUE(core::write_file_atomic(file, text));
  return file;
}

TEST(FitScaleCommand, ManualScalesOfASetupScaleTheModel) {
  const fs::path setup = manual_setup("manual.xml", "false");
  const fs::path out = scratch() / "manual.osim";
  fs::remove(out);
  const auto r = run_cli({"fit", "scale", "--setup", setup.string(), "-o", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_NE(r.out.find("  pelvis       2.000000 3.000000 4.000000"), std::string::npos) << r.out;
  const auto generic = io::read_osim(test_model());
  const auto scaled = io::read_osim(out);
  ASSERT_TRUE(generic);
  ASSERT_TRUE(scaled) << scaled.error().to_string();
  const auto& a = generic->bodies()[generic->find_body("pelvis").index()];
  const auto& b = scaled->bodies()[scaled->find_body("pelvis").index()];
  EXPECT_EQ(b.mass_center, a.mass_center.cwiseProduct(math::Vec3(2.0, 3.0, 4.0)));
  EXPECT_EQ(b.mass, a.mass);  // preserved distribution, no subject mass
  const auto& thigh = scaled->bodies()[scaled->find_body("thigh").index()];
  EXPECT_EQ(thigh.mass_center, generic->bodies()[generic->find_body("thigh").index()].mass_center);
  const auto& pelv = scaled->markers()[scaled->find_marker("PELV")];
  EXPECT_EQ(pelv.location, generic->markers()[generic->find_marker("PELV")].location.cwiseProduct(
                               math::Vec3(2.0, 3.0, 4.0)));
  // --mass distributes a subject mass over the bodies.
  const auto heavy = run_cli(
      {"fit", "scale", "--setup", setup.string(), "--mass", "47.2", "-o", out.string(), "--json"});
  ASSERT_EQ(heavy.code, 0) << heavy.err;
  const auto doc = nlohmann::json::parse(heavy.out);
  EXPECT_NEAR(doc["mass_kg"].get<double>(), 47.2, 1e-12);
  EXPECT_EQ(doc["marker_placement"], "not asked");
}

TEST(FitScaleCommand, ErrorsAreOneLineAndLeaveNoOutput) {
  const fs::path setup = manual_setup("manual_errors.xml", "true");
  const fs::path out = scratch() / "never.osim";
  fs::remove(out);
  const auto no_setup =
      run_cli({"fit", "scale", "--model", test_model().string(), "-o", out.string()});
  EXPECT_EQ(no_setup.code, 2);
  EXPECT_NE(no_setup.err.find("give --setup"), std::string::npos) << no_setup.err;
  EXPECT_EQ(no_setup.err.find('\n'), no_setup.err.size() - 1) << no_setup.err;
  const auto bad_ext =
      run_cli({"fit", "scale", "--setup", setup.string(), "-o", (scratch() / "x.txt").string()});
  EXPECT_EQ(bad_ext.code, 2);
  EXPECT_EQ(bad_ext.err.find('\n'), bad_ext.err.size() - 1) << bad_ext.err;
  EXPECT_NE(bad_ext.err.find("-o must name a .osim"), std::string::npos) << bad_ext.err;
  const auto bad_model = run_cli({"fit", "scale", "--setup", setup.string(), "--model",
                                  (scratch() / "absent.osim").string(), "-o", out.string()});
  EXPECT_EQ(bad_model.code, 2);
  EXPECT_EQ(bad_model.err.find('\n'), bad_model.err.size() - 1) << bad_model.err;
  const auto bad_mass =
      run_cli({"fit", "scale", "--setup", setup.string(), "--mass", "-3", "-o", out.string()});
  EXPECT_EQ(bad_mass.code, 2);
  EXPECT_FALSE(fs::exists(out));
  const auto bad_setup =
      run_cli({"fit", "scale", "--setup", test_model().string(), "-o", out.string()});
  EXPECT_EQ(bad_setup.code, 2);
  EXPECT_FALSE(fs::exists(out));
  // The setup asks for marker placement but names no static trial: refused, unless skipped.
  const auto placed = run_cli({"fit", "scale", "--setup", setup.string(), "-o", out.string()});
  EXPECT_EQ(placed.code, 2);
  EXPECT_EQ(placed.err.find('\n'), placed.err.size() - 1) << placed.err;
  EXPECT_NE(placed.err.find("names no static trial"), std::string::npos) << placed.err;
  EXPECT_FALSE(fs::exists(out));
  const auto skipped = run_cli(
      {"fit", "scale", "--setup", setup.string(), "--no-placement", "-o", out.string(), "--json"});
  ASSERT_EQ(skipped.code, 0) << skipped.err;
  EXPECT_EQ(nlohmann::json::parse(skipped.out)["marker_placement"], "skipped (--no-placement)");
  EXPECT_TRUE(fs::exists(out));
}

// OpenSim's example: every file from the setup (relative to its folder); the model written equals
// OpenSim's scaled-only model, and the JSON report carries OpenSim's factors.
TEST(FitScaleCommandSharedData, Subject01SetupGivesOpenSimsScaledModel) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const fs::path dir = data / "opensim" / "gait2354_subject01_walk";
  const fs::path out = scratch() / "subject01_scaled.osim";
  const fs::path report = scratch() / "subject01_scale.json";
  fs::remove(out);
  const auto r = run_cli({"fit", "scale", "--setup", (dir / "subject01_Setup_Scale.xml").string(),
                          "--no-placement", "-o", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: measurement 'thigh': the model has no body 'patella_r'"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.out.find("  measurement pelvis       1.024577 (1 pairs)"), std::string::npos)
      << r.out;
  const auto scaled = io::read_osim(out);
  const auto reference = io::read_osim(dir / "reference" / "subject01_scaledOnly.osim");
  ASSERT_TRUE(scaled) << scaled.error().to_string();
  ASSERT_TRUE(reference);
  ASSERT_EQ(scaled->markers().size(), reference->markers().size());
  EXPECT_EQ(scaled->name(), "subject01");  // the ScaleTool's name, as OpenSim names it
  double total = 0.0;
  for (const auto& b : scaled->bodies()) {
    const auto& ref = reference->bodies()[reference->find_body(b.name).index()];
    EXPECT_NEAR(b.mass, ref.mass, 1e-12 * ref.mass) << b.name;
    total += b.mass;
  }
  EXPECT_NEAR(total, 72.6, 1e-12);
  for (const auto& m : scaled->markers()) {
    const auto& ref = reference->markers()[reference->find_marker(m.name)];
    EXPECT_LT((m.location - ref.location).norm(), 1e-6) << m.name;
  }
  const auto j =
      run_cli({"fit", "scale", "--setup", (dir / "subject01_Setup_Scale.xml").string(), "--static",
               (dir / "subject01_static.trc").string(), "--no-placement", "-o", report.string()});
  ASSERT_EQ(j.code, 0) << j.err;
  const auto text = core::read_file(report);
  ASSERT_TRUE(text);
  const auto doc = nlohmann::json::parse(*text);
  ASSERT_EQ(doc["measurements"].size(), 5U);
  EXPECT_EQ(doc["measurements"][1]["name"], "pelvis");
  EXPECT_NEAR(doc["measurements"][1]["factor"].get<double>(), 1.02457703783319, 1e-13);
  EXPECT_EQ(doc["measurements"][1]["pairs"][0]["frames"], 61);
  bool talus = false;
  for (const auto& b : doc["bodies"]) {
    if (b["name"] != "talus_r") continue;
    talus = true;
    EXPECT_NEAR(b["factors"][1].get<double>(), 1.11397807405311, 1e-13);
  }
  EXPECT_TRUE(talus);
  EXPECT_NEAR(doc["mass_kg"].get<double>(), 72.6, 1e-12);
  // The same static trial as a C3D (float, mm): the same factors (to the float's precision).
  const fs::path c3d = scratch() / "subject01_static.c3d";
  const auto converted =
      run_cli({"convert", (dir / "subject01_static.trc").string(), "-o", c3d.string()});
  ASSERT_EQ(converted.code, 0) << converted.err;
  const auto c =
      run_cli({"fit", "scale", "--setup", (dir / "subject01_Setup_Scale.xml").string(), "--static",
               c3d.string(), "--no-placement", "-o", report.string(), "--json"});
  ASSERT_EQ(c.code, 0) << c.err;
  const auto from_c3d = nlohmann::json::parse(c.out);
  ASSERT_EQ(from_c3d["measurements"].size(), 5U);
  for (std::size_t m = 0; m < 5; ++m) {
    EXPECT_NEAR(from_c3d["measurements"][m]["factor"].get<double>(),
                doc["measurements"][m]["factor"].get<double>(), 1e-6)
        << m;
  }
  EXPECT_EQ(from_c3d["static"], c3d.string());
}

// The MarkerPlacer on the test leg, every file relative to the setup: a static trial of the
// leg's markers at its default pose, ANKLE (on an offset frame, left out of the IK) measured 2.3 cm
// away, PELV (fixed) measured elsewhere too, HAND not in the trial. The default pose fits the
// weighted markers exactly, so it is the static pose; ANKLE moves onto its measurement, PELV and
// HAND stay; the pose goes to the setup's output_motion_file unless --static-pose says otherwise.
TEST(FitScaleCommand, PlacesMarkersWithFilesRelativeToTheSetup) {
  const fs::path dir = scratch() / "placer_relative";
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto generic = io::read_osim(test_model());
  ASSERT_TRUE(generic) << generic.error().to_string();
  std::vector<double> q = generic->default_coordinates();
  skeleton::apply_osim_couplers(*generic, q);
  std::vector<math::RigidTransform> bodies(generic->bodies().size());
  skeleton::osim_forward_kinematics(*generic, q, bodies);
  std::vector<math::Vec3> at_default(generic->markers().size());
  skeleton::osim_marker_positions(*generic, bodies, at_default);
  const std::vector<std::string> names = {"PELV", "THIGH", "SHANK", "ANKLE", "TOE"};
  const math::Vec3 ankle_offset(0.01, -0.02, 0.005);
  mocap::MarkerTrajectories trial = mocap::make_trajectories(names, 3, 100.0);
  for (std::size_t f = 0; f < 3; ++f) {
    for (std::size_t m = 0; m < names.size(); ++m) {
      trial.at(f, m) = at_default[generic->find_marker(names[m])];
    }
    trial.at(f, 0) += math::Vec3(0.03, 0.0, 0.0);
    trial.at(f, 3) += ankle_offset;
  }
  ASSERT_TRUE(io::write_trc(dir / "static.trc", trial, {.decimals = 12}));
  const fs::path setup = dir / "setup.xml";
  ASSERT_TRUE(core::write_file_atomic(
      setup, fmt::format(
                 "<OpenSimDocument Version=\"40000\"><ScaleTool name=\"s\"><mass>-1</mass>"
                 "<GenericModelMaker><model_file>{}</model_file></GenericModelMaker>"
                 "<ModelScaler><apply>true</apply><scaling_order>manualScale</scaling_order>"
                 "<ScaleSet><objects><Scale><scales>1 1 1</scales><segment>pelvis</segment>"
                 "<apply>true</apply></Scale></objects></ScaleSet>"
                 "<preserve_mass_distribution>true</preserve_mass_distribution></ModelScaler>"
                 "<MarkerPlacer><apply>true</apply><IKTaskSet><objects>"
                 "<IKMarkerTask name=\"THIGH\"><apply>true</apply><weight>1</weight></IKMarkerTask>"
                 "<IKMarkerTask name=\"SHANK\"><apply>true</apply><weight>1</weight></IKMarkerTask>"
                 "<IKMarkerTask name=\"TOE\"><apply>true</apply><weight>1</weight></IKMarkerTask>"
                 "</objects></IKTaskSet><marker_file>static.trc</marker_file>"
                 "<time_range>0 0.02</time_range><output_motion_file>pose.mot</output_motion_file>"
                 "</MarkerPlacer></ScaleTool></OpenSimDocument>",
                 test_model().string())));
  const fs::path out = dir / "placed.osim";
  const auto r = run_cli({"fit", "scale", "--setup", setup.string(), "-o", out.string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  const auto& placement = doc["marker_placement"];
  ASSERT_TRUE(placement.is_object()) << placement.dump();
  EXPECT_EQ(placement["static"], (dir / "static.trc").string());
  EXPECT_EQ(placement["static_pose"], (dir / "pose.mot").string());
  EXPECT_EQ(placement["markers_moved"], 4);
  EXPECT_EQ(placement["frames"][0], 0);
  EXPECT_EQ(placement["frames"][1], 2);
  EXPECT_LT(placement["ik_rms_m"].get<double>(), 1e-6);
  const auto& markers = placement["markers"];
  ASSERT_EQ(markers.size(), generic->markers().size());
  EXPECT_EQ(markers[generic->find_marker("PELV")]["outcome"], "fixed");
  EXPECT_EQ(markers[generic->find_marker("HAND")]["outcome"], "no data");
  EXPECT_EQ(markers[generic->find_marker("ANKLE")]["outcome"], "moved");
  EXPECT_NEAR(markers[generic->find_marker("ANKLE")]["movement_m"].get<double>(),
              ankle_offset.norm(), 1e-6);
  EXPECT_TRUE(fs::exists(dir / "pose.mot"));

  const auto placed = io::read_osim(out);
  ASSERT_TRUE(placed) << placed.error().to_string();
  std::vector<math::Vec3> placed_at_default(placed->markers().size());
  skeleton::osim_marker_positions(*placed, bodies, placed_at_default);
  const std::size_t ankle = placed->find_marker("ANKLE");
  EXPECT_LT((placed_at_default[ankle] - (at_default[ankle] + ankle_offset)).norm(), 1e-6);
  for (const char* name : {"PELV", "HAND", "THIGH", "SHANK", "TOE"}) {
    const std::size_t m = placed->find_marker(name);
    EXPECT_LT((placed->markers()[m].location - generic->markers()[m].location).norm(), 1e-9)
        << name;
  }
  // --static-pose wins over the setup's output_motion_file.
  const fs::path other = dir / "other.mot";
  const auto o = run_cli({"fit", "scale", "--setup", setup.string(), "-o", out.string(),
                          "--static-pose", other.string()});
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_TRUE(fs::exists(other));
  EXPECT_NE(o.out.find("placed 4 markers on frames 0..2"), std::string::npos) << o.out;

  // A from_file coordinate task: the knee held (weight 1e6) at the coordinate file's value at the
  // range's start, 0 s, halfway between its rows at -0.01 s (-20 deg) and 0.01 s (-40 deg).
  ASSERT_TRUE(core::write_file_atomic(
      dir / "coords.mot",
      "Coordinates\nversion=1\nnRows=2\nnColumns=2\ninDegrees=yes\nendheader\n"
      "time\tknee_angle\n-0.01\t-20\n0.01\t-40\n"));
  auto text = core::read_file(setup);
  ASSERT_TRUE(text);
  std::string with_file = *text;
  const std::string tasks_end = "</objects></IKTaskSet>";
  with_file.replace(with_file.find(tasks_end), tasks_end.size(),
                    "<IKCoordinateTask name=\"knee_angle\"><apply>true</apply><weight>1e6</weight>"
                    "<value_type>from_file</value_type></IKCoordinateTask></objects></IKTaskSet>"
                    "<coordinate_file>coords.mot</coordinate_file>");
  const fs::path setup_file = dir / "setup_from_file.xml";
  ASSERT_TRUE(core::write_file_atomic(setup_file, with_file));
  const fs::path knee_pose = dir / "knee.mot";
  const auto k = run_cli({"fit", "scale", "--setup", setup_file.string(), "-o", out.string(),
                          "--static-pose", knee_pose.string()});
  ASSERT_EQ(k.code, 0) << k.err;
  const auto table = io::read_sto(knee_pose);
  ASSERT_TRUE(table) << table.error().to_string();
  const auto knee = table->column("knee_angle");
  ASSERT_TRUE(knee);
  EXPECT_NEAR(table->at(0, *knee), -30.0, 1e-3);
  // Without the coordinate_file the task cannot be resolved: one line, exit 2.
  const std::string no_file_text = with_file.substr(0, with_file.find("<coordinate_file>")) +
                                   with_file.substr(with_file.find("</coordinate_file>") + 18);
  const fs::path no_file = dir / "setup_no_file.xml";
  ASSERT_TRUE(core::write_file_atomic(no_file, no_file_text));
  const auto n = run_cli({"fit", "scale", "--setup", no_file.string(), "-o", out.string(),
                          "--static-pose", knee_pose.string()});
  EXPECT_EQ(n.code, 2);
  EXPECT_NE(n.err.find("names no coordinate_file"), std::string::npos) << n.err;
  EXPECT_EQ(n.err.find('\n'), n.err.size() - 1) << n.err;
}

// The setup's MarkerPlacer: the placed model and the static pose written (--static-pose over the
// setup's output_motion_file) must put every placed marker on the static trial's mean over
// OpenSim's frames of the placer's time range (1.0-1.01 s: frames 60 and 61), read back from the
// files; bodies stay as scaled; the pelvis stands where OpenSim's static pose puts it.
TEST(FitScaleCommandSharedData, Subject01SetupPlacesTheMarkers) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const fs::path dir = data / "opensim" / "gait2354_subject01_walk";
  const fs::path out = scratch() / "subject01_placed.osim";
  const fs::path pose_file = scratch() / "subject01_static_pose.mot";
  fs::remove(out);
  fs::remove(pose_file);
  const auto r = run_cli({"fit", "scale", "--setup", (dir / "subject01_Setup_Scale.xml").string(),
                          "-o", out.string(), "--static-pose", pose_file.string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  const auto& placement = doc["marker_placement"];
  ASSERT_TRUE(placement.is_object()) << placement.dump();
  EXPECT_EQ(placement["markers_moved"], 39);
  EXPECT_EQ(placement["frames"][0], 60);
  EXPECT_EQ(placement["frames"][1], 61);
  EXPECT_EQ(placement["ik_converged"], true);
  EXPECT_EQ(placement["static_pose"], pose_file.string());
  EXPECT_GT(placement["ik_rms_m"].get<double>(), 0.0);
  ASSERT_EQ(placement["markers"].size(), 39U);
  EXPECT_EQ(placement["markers"][0]["outcome"], "moved");

  const auto placed = io::read_osim(out);
  ASSERT_TRUE(placed) << placed.error().to_string();
  const auto scaled_only = io::read_osim(dir / "reference" / "subject01_scaledOnly.osim");
  ASSERT_TRUE(scaled_only);
  for (const auto& b : placed->bodies()) {
    const auto& ref = scaled_only->bodies()[scaled_only->find_body(b.name).index()];
    EXPECT_NEAR(b.mass, ref.mass, 1e-12 * ref.mass) << b.name;
    EXPECT_LT((b.mass_center - ref.mass_center).norm(), 1e-6) << b.name;  // its printed digits
  }
  const auto table = io::read_sto(pose_file);
  ASSERT_TRUE(table) << table.error().to_string();
  ASSERT_EQ(table->rows(), 1U);
  EXPECT_TRUE(table->in_degrees);
  EXPECT_DOUBLE_EQ(table->at(0, 0), 1.0);
  const io::OsimMotion motion = io::osim_motion_from_table(*placed, *table);
  EXPECT_TRUE(motion.missing.empty());
  std::vector<math::RigidTransform> bodies(placed->bodies().size());
  skeleton::osim_forward_kinematics(*placed, motion.q, bodies);
  std::vector<math::Vec3> at_pose(placed->markers().size());
  skeleton::osim_marker_positions(*placed, bodies, at_pose);
  const auto trc = io::read_trc(dir / "subject01_static.trc");
  ASSERT_TRUE(trc);
  const auto& t = trc->trajectories;
  double worst = 0.0;
  for (std::size_t m = 0; m < placed->markers().size(); ++m) {
    const auto& names = t.markers;
    const auto column = std::find(names.begin(), names.end(), placed->markers()[m].name);
    ASSERT_NE(column, names.end()) << placed->markers()[m].name;
    const auto c = static_cast<std::size_t>(column - names.begin());
    const math::Vec3 mean = 0.5 * (t.at(60, c) + t.at(61, c));
    worst = std::max(worst, (at_pose[m] - mean).norm());
  }
  // The .mot keeps 8 significant digits: ~1e-6 rad on a 1 m lever.
  EXPECT_LT(worst, 2e-5);
  const auto opensim = io::read_sto(dir / "reference" / "subject01_static_output.mot");
  ASSERT_TRUE(opensim);
  for (const char* name : {"pelvis_tx", "pelvis_ty", "pelvis_tz"}) {
    const auto c = placed->find_coordinate(name);
    const auto column = opensim->column(name);
    ASSERT_TRUE(column) << name;
    EXPECT_NEAR(motion.q[c.index()], opensim->at(0, *column), 1.5e-3) << name;
  }
}

}  // namespace
}  // namespace kinema::cli

#include "kinema/io/bvh.hpp"
#include "kinema/io/trc.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/marker_set.hpp"
#include "kinema/skeleton/motion.hpp"

namespace kinema::cli {
namespace {

// A kinema skeleton: the bundled CMU walk (its file's unit and axes) calibrated to a static trial
// of a subject 6 % larger, the trial a TRC in millimetres of the subject's placed markers (in
// metres, turned and moved: the calibration finds the root itself).
TEST(FitScaleCommand, CalibratesABvhSkeletonFromAStaticTrial) {
  const fs::path bvh = test::source_dir() / "examples/motions/cmu_walk.bvh";
  auto file = io::read_bvh(bvh);
  ASSERT_TRUE(file);
  // The file's unit: CMU's (0.0254 / 0.45 m), found by auto.
  auto metres = skeleton::scale_lengths(*file, 0.0254 / 0.45);
  ASSERT_TRUE(metres);
  skeleton::SkeletonDesc desc = metres->skeleton.description();
  for (auto& j : desc.joints) j.offset.translation *= 1.06;
  auto subject = skeleton::Skeleton::build(desc);
  ASSERT_TRUE(subject);
  auto placed = skeleton::place_markers(*skeleton::builtin_marker_set("full"), *subject);
  ASSERT_TRUE(placed) << placed.error().to_string();
  std::vector<std::string> names;
  for (const auto& m : placed->markers) names.push_back(m.name);
  const std::size_t frames = 20;  // a short trial keeps the test quick under the sanitizers
  mocap::MarkerTrajectories markers = mocap::make_trajectories(names, frames, 120.0);
  const math::RigidTransform lab{math::Quat(Eigen::AngleAxisd(1.2, math::Vec3::UnitZ())) *
                                     math::Quat(Eigen::AngleAxisd(1.5707963, math::Vec3::UnitX())),
                                 math::Vec3(1.0, -2.0, 0.5)};
  std::vector<math::RigidTransform> world(subject->joint_count());
  for (std::size_t f = 0; f < frames; ++f) {
    skeleton::forward_kinematics(*subject, metres->frame(f * 6), world);
    for (std::size_t m = 0; m < names.size(); ++m) {
      markers.at(f, m) = lab.apply(
          world[placed->markers[m].ride.index()].apply(placed->markers[m].offset_in_joint));
    }
  }
  const fs::path trial = scratch() / "subject_static.trc";
  io::TrcData trc = io::trc_of(std::move(markers), "subject_static.trc");
  trc.units = "mm";
  const auto wrote = io::write_trc(trial, trc);
  ASSERT_TRUE(wrote) << wrote.error().to_string();
  const fs::path out = scratch() / "calibration.json";
  fs::remove(out);
  const auto r = run_cli({"fit", "scale", "--model", bvh.string(), "--static", trial.string(),
                          "--marker-set", "full", "-o", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("43 markers matched"), std::string::npos) << r.out;
  const auto text = core::read_file(out);
  ASSERT_TRUE(text);
  const auto doc = nlohmann::json::parse(*text);
  EXPECT_NEAR(doc["model_unit_m"].get<double>(), 0.0254 / 0.45, 1e-12);
  EXPECT_LT(doc["marker_rms_m"].get<double>(), 0.002);
  // The leg and arm bones come out 6 % longer than the generic figure's (within 1 %).
  for (const auto& b : doc["bones"]) {
    const std::string joint = b["joint"];
    if (joint == "LeftLeg" || joint == "RightFoot" || joint == "LeftForeArm" ||
        joint == "RightHand") {
      EXPECT_NEAR(b["scale"].get<double>(), 1.06, 0.01) << joint;
    }
  }
  EXPECT_EQ(doc["locked_joints"], (nlohmann::json{"LHipJoint", "RHipJoint"}));
  // As a BVH: the calibrated figure in the file's unit (Release only: a second calibration).
  if (kinema::test::reduced()) return;
  const fs::path out_bvh = scratch() / "calibrated.bvh";
  const auto b = run_cli({"fit", "scale", "--model", bvh.string(), "--static", trial.string(),
                          "--marker-set", "full", "-o", out_bvh.string()});
  ASSERT_EQ(b.code, 0) << b.err;
  auto back = io::read_bvh(out_bvh);
  ASSERT_TRUE(back) << back.error().to_string();
  const auto leg = back->skeleton.find("LeftLeg");
  ASSERT_TRUE(leg.valid());
  EXPECT_NEAR(
      back->skeleton.bone_length(leg) / file->skeleton.bone_length(file->skeleton.find("LeftLeg")),
      1.06, 0.01);
  // Errors: no marker set, a wrong output extension — one line, exit 2, nothing written.
  const auto no_set = run_cli(
      {"fit", "scale", "--model", bvh.string(), "--static", trial.string(), "-o", out.string()});
  EXPECT_EQ(no_set.code, 2);
  EXPECT_NE(no_set.err.find("--marker-set"), std::string::npos);
  const fs::path bad = scratch() / "calibration.osim";
  const auto wrong = run_cli({"fit", "scale", "--model", bvh.string(), "--static", trial.string(),
                              "--marker-set", "full", "-o", bad.string()});
  EXPECT_EQ(wrong.code, 2);
  EXPECT_FALSE(fs::exists(bad));
}

}  // namespace
}  // namespace kinema::cli
