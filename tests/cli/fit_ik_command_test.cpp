// `kinema fit ik`, in process: the test leg's markers (kinema's FK of known coordinates) fitted
// back, the files read back against the library's solve, one-line errors for bad input, and (with
// ../shared/data) OpenSim's gait2354 walk driven by its own Setup_IK.xml.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kinema_test/cli_runner.hpp"
#include "kinema_test/paths.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/core/file.hpp"
#include "kinema/fit/marker_ik.hpp"
#include "kinema/io/c3d.hpp"
#include "kinema/io/osim.hpp"
#include "kinema/io/sto.hpp"
#include "kinema/io/trc.hpp"

namespace kinema::cli {
namespace {

namespace fs = std::filesystem;
using test::run_cli;

fs::path test_model() { return test::source_dir() / "tests" / "data" / "osim" / "test_leg.osim"; }

// Twelve frames of the test leg moving (hip and knee swing, the pelvis walking), as a TRC.
mocap::MarkerTrajectories leg_take(const skeleton::OsimModel& model) {
  mocap::MarkerTrajectories t;
  t.frame_rate = 50.0;
  for (const auto& m : model.markers()) t.markers.push_back(m.name);
  const std::size_t n = model.coordinates().size();
  std::vector<math::RigidTransform> bodies(model.bodies().size());
  std::vector<math::Vec3> x(model.markers().size());
  for (int f = 0; f < 12; ++f) {
    std::vector<double> q = model.default_coordinates();
    for (std::size_t c = 0; c < n; ++c) {
      const auto& coord = model.coordinates()[c];
      if (coord.locked) continue;
      const double lo = std::isfinite(coord.range.lower) ? coord.range.lower : -1.0;
      const double hi = std::isfinite(coord.range.upper) ? coord.range.upper : 1.0;
      // A smooth motion inside the middle third of each range.
      q[c] = 0.5 * (lo + hi) + (hi - lo) / 6.0 * std::sin(0.3 * f + static_cast<double>(c));
    }
    skeleton::apply_osim_couplers(model, q);
    skeleton::osim_forward_kinematics(model, q, bodies);
    skeleton::osim_marker_positions(model, bodies, x);
    t.times.push_back(f / t.frame_rate);
    for (const auto& p : x) t.positions.push_back(p);
  }
  return t;
}

TEST(FitIkCommand, TheMotReadBackAgreesWithTheLibrary) {
  auto model = io::read_osim(test_model());
  ASSERT_TRUE(model) << model.error().to_string();
  const mocap::MarkerTrajectories take = leg_take(*model);
  const fs::path dir = fs::temp_directory_path() / "kinema_fit_ik_command_test";
  fs::create_directories(dir);
  const fs::path trc = dir / "leg.trc";
  ASSERT_TRUE(io::write_trc(trc, take));
  const fs::path mot = dir / "leg_ik.mot";
  const fs::path errors = dir / "leg_ik_marker_errors.sto";
  const fs::path locations = dir / "leg_ik_model_marker_locations.sto";
  const auto r = run_cli({"fit", "ik", "--model", test_model().string(), "--trial", trc.string(),
                          "-o", mot.string(), "--errors", errors.string(), "--marker-locations",
                          locations.string(), "--floor", "none"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("12 frames (0.000 to 0.220 s), 12 converged"), std::string::npos) << r.out;

  // The library on the same numbers the command read (the TRC's written precision).
  auto read_back = io::read_trc(trc);
  ASSERT_TRUE(read_back) << read_back.error().to_string();
  auto library = fit::solve_marker_ik(*model, read_back->trajectories, {});
  ASSERT_TRUE(library) << library.error().to_string();
  auto table = io::read_sto(mot);
  ASSERT_TRUE(table) << table.error().to_string();
  EXPECT_TRUE(table->in_degrees);
  EXPECT_EQ(table->name, "Coordinates");
  const io::OsimMotion motion = io::osim_motion_from_table(*model, *table);
  EXPECT_TRUE(motion.missing.empty());
  ASSERT_EQ(motion.times.size(), 12U);
  const std::size_t n = model->coordinates().size();
  for (std::size_t i = 0; i < 12; ++i) {
    EXPECT_NEAR(motion.times[i], library->times[i], 1e-8);
    for (std::size_t c = 0; c < n; ++c) {
      // 8 decimals of degrees (rotations) or metres.
      EXPECT_NEAR(motion.q[i * n + c], library->q[i * n + c], 1e-8) << model->coordinates()[c].name;
    }
  }
  // The rotational columns are in degrees: the hip flexion's number is its angle × 180/π.
  const std::size_t hip = model->find_coordinate("hip_flexion").index();
  const auto column = table->column("hip_flexion");
  ASSERT_TRUE(column);
  EXPECT_NEAR(table->at(3, *column), library->q[3 * n + hip] * 180.0 / M_PI, 1e-7);

  auto e = io::read_sto(errors);
  ASSERT_TRUE(e) << e.error().to_string();
  ASSERT_EQ(e->labels, (std::vector<std::string>{"time", "total_squared_error", "marker_error_RMS",
                                                 "marker_error_max"}));
  ASSERT_EQ(e->rows(), 12U);
  for (std::size_t i = 0; i < 12; ++i) {
    EXPECT_NEAR(e->at(i, 2), library->reports[i].rms_error, 1e-8);
    EXPECT_LT(e->at(i, 3), 2e-5);  // noise-free markers: fitted to the TRC's written precision
  }
  auto l = io::read_sto(locations);
  ASSERT_TRUE(l) << l.error().to_string();
  ASSERT_EQ(l->labels.size(), 1 + 3 * model->markers().size());
  EXPECT_EQ(l->labels[1], model->markers()[0].name + "_tx");
  EXPECT_EQ(l->labels[3], model->markers()[0].name + "_tz");
  for (std::size_t i = 0; i < 12; ++i) {
    for (std::size_t m = 0; m < model->markers().size(); ++m) {
      for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(l->at(i, 1 + 3 * m + static_cast<std::size_t>(a)),
                    library->model_markers[i * model->markers().size() + m][a], 1e-8);
        EXPECT_NEAR(l->at(i, 1 + 3 * m + static_cast<std::size_t>(a)), take.at(i, m)[a], 2e-5);
      }
    }
  }

  // JSON summary, the floor fitted to the first second's foot markers.
  const auto j = run_cli({"fit", "ik", "--model", test_model().string(), "--trial", trc.string(),
                          "-o", (dir / "floor.mot").string(), "--json"});
  ASSERT_EQ(j.code, 0) << j.err;
  const auto doc = nlohmann::json::parse(j.out);
  EXPECT_EQ(doc["frames"], 12);
  EXPECT_EQ(doc["converged_frames"], 12);
  ASSERT_TRUE(doc["floor"].is_object());
  EXPECT_EQ(doc["floor"]["contacts"], 1);  // TOE, on the toes body
  EXPECT_LT(doc["floor"]["max_penetration_m"].get<double>(), 1e-6);
  EXPECT_LT(doc["marker_rms_m"]["max"].get<double>(), 2e-5);
  fs::remove_all(dir);
}

// The same take as a C3D (millimetres, float samples): the same coordinates as from the library
// on the C3D's own numbers.
TEST(FitIkCommand, AC3dTrialFitsLikeTheLibrary) {
  auto model = io::read_osim(test_model());
  ASSERT_TRUE(model);
  const fs::path dir = fs::temp_directory_path() / "kinema_fit_ik_c3d_test";
  fs::create_directories(dir);
  const fs::path c3d = dir / "leg.c3d";
  ASSERT_TRUE(io::write_c3d(c3d, io::c3d_of(leg_take(*model))));
  const fs::path mot = dir / "leg.mot";
  const auto r = run_cli({"fit", "ik", "--model", test_model().string(), "--trial", c3d.string(),
                          "-o", mot.string(), "--floor", "none"});
  ASSERT_EQ(r.code, 0) << r.err;
  auto file = io::read_c3d(c3d);
  ASSERT_TRUE(file) << file.error().to_string();
  auto trajectories = io::trajectories_of(*file);
  ASSERT_TRUE(trajectories) << trajectories.error().to_string();
  auto library = fit::solve_marker_ik(*model, *trajectories, {});
  ASSERT_TRUE(library);
  auto table = io::read_sto(mot);
  ASSERT_TRUE(table);
  const io::OsimMotion motion = io::osim_motion_from_table(*model, *table);
  ASSERT_EQ(motion.q.size(), library->q.size());
  for (std::size_t i = 0; i < motion.q.size(); ++i) EXPECT_NEAR(motion.q[i], library->q[i], 1e-8);
  for (const fit::MarkerIkFrame& f : library->reports) EXPECT_LT(f.max_error, 1e-4);
  fs::remove_all(dir);
}

TEST(FitIkCommand, BadInputIsOneLineAndExitTwo) {
  const fs::path dir = fs::temp_directory_path() / "kinema_fit_ik_bad_test";
  fs::create_directories(dir);
  const fs::path bad = dir / "bad.trc";
  ASSERT_TRUE(core::write_file_atomic(bad, "PathFileType\t4\t(X/Y/Z)\tbad.trc\nnot a trc\n"));
  const auto expect_one_line = [](const test::CliOutcome& r, const std::string& part) {
    EXPECT_EQ(r.code, 2);
    EXPECT_TRUE(r.out.empty()) << r.out;
    ASSERT_FALSE(r.err.empty());
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
    EXPECT_NE(r.err.find("kinema fit ik: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(part), std::string::npos) << r.err;
  };
  const fs::path out = dir / "out.mot";
  expect_one_line(run_cli({"fit", "ik", "--model", test_model().string(), "--trial", bad.string(),
                           "-o", out.string()}),
                  "bad.trc");
  expect_one_line(run_cli({"fit", "ik", "--model", test_model().string(), "--trial",
                           (dir / "absent.trc").string(), "-o", out.string()}),
                  "absent.trc");
  expect_one_line(run_cli({"fit", "ik", "--model", test_model().string(), "--trial",
                           (dir / "markers.txt").string(), "-o", out.string()}),
                  "markers.txt");
  expect_one_line(run_cli({"fit", "ik", "--trial", bad.string(), "-o", out.string()}), "--model");
  // A trial whose names match no model marker.
  auto model = io::read_osim(test_model());
  ASSERT_TRUE(model);
  mocap::MarkerTrajectories other = leg_take(*model);
  for (auto& name : other.markers) name = "X" + name;
  const fs::path other_trc = dir / "other.trc";
  ASSERT_TRUE(io::write_trc(other_trc, other));
  expect_one_line(run_cli({"fit", "ik", "--model", test_model().string(), "--trial",
                           other_trc.string(), "-o", out.string(), "--floor", "none"}),
                  "no weighted model marker");
  // --floor neither auto, none nor a number.
  const fs::path good_trc = dir / "good.trc";
  ASSERT_TRUE(io::write_trc(good_trc, leg_take(*model)));
  expect_one_line(run_cli({"fit", "ik", "--model", test_model().string(), "--trial",
                           good_trc.string(), "-o", out.string(), "--floor", "low"}),
                  "--floor must be auto, none or a height");
  EXPECT_FALSE(fs::exists(out));  // nothing written on failure
  fs::remove_all(dir);
}

// A setup written here: its files relative to its folder, its weights, its time range, and a
// coordinate task whose values come from a file (refused: fit ik does not read one).
TEST(FitIkCommand, ASetupGivesFilesWeightsAndTimeRange) {
  auto model = io::read_osim(test_model());
  ASSERT_TRUE(model);
  const fs::path dir = fs::temp_directory_path() / "kinema_fit_ik_setup_test";
  fs::create_directories(dir);
  ASSERT_TRUE(io::write_trc(dir / "leg.trc", leg_take(*model)));
  const auto setup_text = [&](const std::string& value_type) {
    return fmt::format(
        "<?xml version=\"1.0\"?>\n<OpenSimDocument Version=\"40000\">\n"
        "<InverseKinematicsTool name=\"leg\">\n<model_file>{}</model_file>\n"
        "<marker_file>leg.trc</marker_file>\n<time_range>0.04 0.1</time_range>\n"
        "<output_motion_file>leg_ik.mot</output_motion_file>\n<IKTaskSet><objects>\n"
        "<IKMarkerTask name=\"PELV\"><apply>true</apply><weight>10</weight></IKMarkerTask>\n"
        "<IKMarkerTask name=\"THIGH\"><weight>1</weight></IKMarkerTask>\n"
        "<IKMarkerTask name=\"SHANK\"><weight>1</weight></IKMarkerTask>\n"
        "<IKMarkerTask name=\"TOE\"><apply>false</apply><weight>1</weight></IKMarkerTask>\n"
        "<IKCoordinateTask name=\"hip_flexion\"><weight>1</weight>"
        "<value_type>{}</value_type><value>0.2</value></IKCoordinateTask>\n"
        "</objects></IKTaskSet>\n</InverseKinematicsTool>\n</OpenSimDocument>\n",
        test_model().string(), value_type);
  };
  const fs::path setup = dir / "Setup_IK.xml";
  ASSERT_TRUE(core::write_file_atomic(setup, setup_text("manual_value")));
  const auto r = run_cli({"fit", "ik", "--setup", setup.string(), "--floor", "none", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["frames"], 4);  // 0.04, 0.06, 0.08, 0.10 s at 50 Hz
  EXPECT_EQ(doc["output"], (dir / "leg_ik.mot").string());
  auto table = io::read_sto(dir / "leg_ik.mot");
  ASSERT_TRUE(table) << table.error().to_string();
  ASSERT_EQ(table->rows(), 4U);
  EXPECT_NEAR(table->at(0, 0), 0.04, 1e-9);
  // The library with the setup's weights (3 markers; TOE not applied) and task agrees.
  fit::MarkerIkOptions o;
  o.marker_weights.assign(model->markers().size(), 0.0);
  o.marker_weights[model->find_marker("PELV")] = 10.0;
  o.marker_weights[model->find_marker("THIGH")] = 1.0;
  o.marker_weights[model->find_marker("SHANK")] = 1.0;
  o.coordinate_tasks.push_back(
      {.coordinate = model->find_coordinate("hip_flexion"), .weight = 1.0, .target = 0.2});
  auto read_back = io::read_trc(dir / "leg.trc");
  ASSERT_TRUE(read_back);
  auto library = fit::solve_marker_ik(*model, read_back->trajectories, o, std::pair{0.04, 0.1});
  ASSERT_TRUE(library);
  const io::OsimMotion motion = io::osim_motion_from_table(*model, *table);
  const std::size_t n = model->coordinates().size();
  for (std::size_t i = 0; i < motion.q.size(); ++i) {
    EXPECT_NEAR(motion.q[i], library->q[i], 1e-8) << model->coordinates()[i % n].name;
  }
  // from_file: one line, exit 2.
  ASSERT_TRUE(core::write_file_atomic(setup, setup_text("from_file")));
  const auto bad =
      run_cli({"fit", "ik", "--setup", setup.string(), "-o", (dir / "other.mot").string()});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("from_file"), std::string::npos) << bad.err;
  EXPECT_EQ(bad.err.find('\n'), bad.err.size() - 1) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "other.mot"));
  fs::remove_all(dir);
}

TEST(FitIkCommand, OpenSimsWalkFromItsSetup) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const fs::path d = data / "opensim" / "gait2354_subject01_walk";
  const fs::path dir = fs::temp_directory_path() / "kinema_fit_ik_opensim_test";
  fs::create_directories(dir);
  const fs::path mot = dir / "walk_ik.mot";
  // The setup names the model by a path relative to itself that is not there
  // (subject01_simbody.osim lives in reference/): --model overrides it.
  const auto r = run_cli({"fit", "ik", "--setup", (d / "subject01_Setup_IK.xml").string(),
                          "--model", (d / "reference" / "subject01_simbody.osim").string(), "-o",
                          mot.string(), "--floor", "none", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["frames"], 73);  // the setup's time range, 0.4 to 1.6 s
  EXPECT_NEAR(doc["time_range_s"][0].get<double>(), 0.4, 1e-3);
  EXPECT_NEAR(doc["time_range_s"][1].get<double>(), 1.6, 1e-3);
  EXPECT_LT(doc["marker_rms_m"]["mean"].get<double>(), 0.025);
  auto ours = io::read_sto(mot);
  auto theirs = io::read_sto(d / "reference" / "subject01_walk1_ik.mot");
  ASSERT_TRUE(ours && theirs);
  EXPECT_EQ(ours->labels, theirs->labels);
  ASSERT_EQ(ours->rows(), theirs->rows());
  double sq = 0.0;
  for (std::size_t i = 0; i < ours->values.size(); ++i) {
    sq += std::pow(ours->values[i] - theirs->values[i], 2);
  }
  // Degrees and metres mixed: within 0.1 in every number's RMS (OpenSim's own numbers).
  EXPECT_LT(std::sqrt(sq / static_cast<double>(ours->values.size())), 0.1);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace kinema::cli
