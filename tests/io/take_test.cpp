// Take directories: a simulated capture written and read back whole (every file, the frames as a
// PNG frame source), the simulated take's own files refused at their line, the report's keys, and
// the frame sources on disk (PNG and raw).
#include "kinema/io/take.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kinema_test/paths.hpp"

#include "kinema/core/file.hpp"
#include "kinema/io/bvh.hpp"
#include "kinema/io/frame_sources.hpp"
#include "kinema/mocap/pipeline/simulate_capture.hpp"

namespace kinema::io {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const char* name) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  return dir;
}

// A small session: 4 frames of the walk, 4 cameras at 320 × 256, 60 wand frames.
mocap::SimulatedCapture small_session() {
  auto file = read_bvh(kinema::test::source_dir() / "examples/motions/cmu_walk.bvh");
  EXPECT_TRUE(file);
  auto part = mocap::select_frames(*file, 100, 104);
  auto staged = mocap::stage_motion(*part);
  EXPECT_TRUE(staged);
  const mocap::CameraSpec lens{.width = 320, .height = 256};
  auto rig = mocap::ring_rig({.cameras = 4}, lens, 2);
  auto placed =
      skeleton::place_markers(*skeleton::builtin_marker_set("minimal"), staged->motion.skeleton);
  auto sim = mocap::simulate_capture(staged->motion, *placed, *rig,
                                     {.wand_frames = 60, .lframe_frames = 3, .lens = lens});
  EXPECT_TRUE(sim) << sim.error().to_string();
  return std::move(*sim);
}

TEST(TakeDirectory, WritesEveryFileAndReadsTheTakeBack) {
  const mocap::SimulatedCapture sim = small_session();
  TakeDirectory take{
      .capture = sim.capture, .truth = sim.truth, .visibility = visibility_of(sim.filmed)};
  take.manifest = {.motion = "walk.bvh", .first_frame = 100, .marker_set = "minimal", .seed = 1};
  take.capture.images = mocap::rendered_frames(sim);
  take.capture.empty_volume = mocap::empty_volume_frames(sim, 3);
  const fs::path dir = scratch("kinema_take_roundtrip");
  ASSERT_TRUE(write_take(dir, take, {.threads = 2}));
  for (const char* f :
       {"take.json", "cameras.json", "markers.trc", "joints.json", "projections.json",
        "visibility.json", "blobs.json", "calibration/cameras.json", "calibration/wand.json",
        "calibration/lframe.json", "calibration/lframe_observations.json", "images/cam4/000003.png",
        "background/cam1/000002.png"})
    EXPECT_TRUE(fs::is_regular_file(dir / f)) << f;
  EXPECT_FALSE(fs::exists(dir / "scene.glb"));  // no scene motion given

  auto back = read_take(dir);
  ASSERT_TRUE(back) << back.error().to_string();
  // The manifest carries the capture's frame rate, frames, cameras, wand and L-frame.
  EXPECT_EQ(back->manifest.frames, 4);
  EXPECT_EQ(back->manifest.first_frame, 100);
  EXPECT_TRUE(back->manifest.images);
  EXPECT_EQ(back->manifest.cameras.size(), 4u);
  EXPECT_DOUBLE_EQ(back->capture.frame_rate, sim.capture.frame_rate);
  EXPECT_EQ(back->capture.wand.a, mocap::kWandA_m);
  EXPECT_EQ(back->capture.lframe.markers_in_world, sim.capture.lframe.markers_in_world);
  EXPECT_EQ(back->capture.nominal_rig[2].intrinsics.fx, sim.capture.nominal_rig[2].intrinsics.fx);
  // Observations come back exactly (shortest round-trip numbers), in rig order.
  ASSERT_EQ(back->capture.blobs.frame_count(), 4u);
  ASSERT_EQ(back->capture.blobs.frames[3].size(), sim.capture.blobs.frames[3].size());
  EXPECT_EQ(back->capture.blobs.frames[3][5].pixel, sim.capture.blobs.frames[3][5].pixel);
  EXPECT_EQ(back->capture.wand_observations.frame_count(), 60u);
  EXPECT_EQ(back->capture.lframe_observations.frame_count(), 3u);
  // The truth: rig exactly, markers and joints to the files' 7 decimals.
  EXPECT_EQ(back->truth.rig[1].cam_from_world.translation,
            sim.truth.rig[1].cam_from_world.translation);
  EXPECT_NEAR((back->truth.markers.at(2, 5) - sim.truth.markers.at(2, 5)).norm(), 0.0, 1e-7);
  EXPECT_NEAR((back->truth.joints.at(3, 7) - sim.truth.joints.at(3, 7)).norm(), 0.0, 1e-7);
  EXPECT_EQ(back->truth.projections.markers, sim.truth.projections.markers);
  EXPECT_EQ(back->truth.marker_diameter_m, sim.truth.marker_diameter_m);
  EXPECT_EQ(back->visibility.codes, take.visibility.codes);
  // The frames: the PNG directory reads the pixels the renderer made.
  ASSERT_TRUE(back->capture.images);
  ASSERT_TRUE(back->capture.empty_volume);
  EXPECT_EQ(back->capture.images->cameras(), take.capture.images->cameras());
  EXPECT_EQ(back->capture.empty_volume->frame_count(), 3u);
  core::Image8 read, rendered;
  ASSERT_TRUE(back->capture.images->read(2, 1, read));
  ASSERT_TRUE(take.capture.images->read(2, 1, rendered));
  EXPECT_EQ(read.pixels, rendered.pixels);
}

TEST(TakeDirectory, RefusesMissingAndInconsistentFiles) {
  const mocap::SimulatedCapture sim = small_session();
  const fs::path dir = scratch("kinema_take_refused");
  ASSERT_TRUE(write_take(dir, {.capture = sim.capture}));
  EXPECT_FALSE(fs::exists(dir / "cameras.json"));  // no truth given, none written
  auto recorded = read_take(dir);
  ASSERT_TRUE(recorded) << recorded.error().to_string();
  EXPECT_TRUE(recorded->truth.rig.empty());
  EXPECT_TRUE(recorded->truth.markers.markers.empty());
  // A wand take naming a camera the rig lacks: located at the file.
  {
    auto text = core::read_file(dir / "calibration/wand.json");
    ASSERT_TRUE(text);
    std::string t = *text;
    for (auto at = t.find("\"cam1\""); at != std::string::npos; at = t.find("\"cam1\"", at))
      t.replace(at, 6, "\"cam9\"");
    std::ofstream(dir / "calibration/wand.json") << t;
  }
  auto stranger = read_take(dir);
  ASSERT_FALSE(stranger);
  EXPECT_NE(stranger.error().to_string().find("wand.json: camera 'cam9' is not in the rig"),
            std::string::npos)
      << stranger.error().to_string();
  // Neither blobs nor images.
  ASSERT_TRUE(write_take(dir, {.capture = sim.capture}));
  fs::remove(dir / "blobs.json");
  auto nothing = read_take(dir);
  ASSERT_FALSE(nothing);
  EXPECT_NE(nothing.error().message.find("neither blobs.json nor images/"), std::string::npos);
  auto missing = read_take(dir / "nowhere");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().to_string().find("take.json"), std::string::npos);
  // Data the reader would refuse is not written: a wand spacing of zero.
  TakeDirectory bad{.capture = sim.capture};
  bad.capture.wand.b = 0.0;
  EXPECT_FALSE(write_take(scratch("kinema_take_bad"), bad));
}

TEST(TakeDirectory, JointsAndVisibilityFilesRoundTripAndAreRefusedAtTheirLine) {
  const mocap::SimulatedCapture sim = small_session();
  auto joints_text = format_joints_json(sim.truth.joints);
  ASSERT_TRUE(joints_text);
  auto joints = parse_joints_json(*joints_text, "joints.json");
  ASSERT_TRUE(joints) << joints.error().to_string();
  EXPECT_EQ(joints->markers, sim.truth.joints.markers);
  EXPECT_NEAR((joints->at(1, 3) - sim.truth.joints.at(1, 3)).norm(), 0.0, 1e-7);
  const VisibilityTable table = visibility_of(sim.filmed);
  auto visibility_text = format_visibility_json(table);
  ASSERT_TRUE(visibility_text);
  auto visibility = parse_visibility_json(*visibility_text, "visibility.json");
  ASSERT_TRUE(visibility) << visibility.error().to_string();
  EXPECT_EQ(visibility->codes, table.codes);
  EXPECT_EQ(visibility->frame_count(), 4u);
  const auto refused = [](const core::Error& e, int line, const std::string& words) {
    EXPECT_EQ(e.code, core::ErrorCode::kParse);
    EXPECT_EQ(e.location.line, line) << e.to_string();
    EXPECT_NE(e.message.find(words), std::string::npos) << e.to_string();
  };
  refused(parse_visibility_json("{\"cameras\": [\"a\"], \"markers\": [\"m\", \"n\"],\n"
                                "\"frames\": [{\"a\": \"vq\"}]}")
              .error(),
          2, "no visibility code");
  refused(parse_visibility_json("{\"cameras\": [\"a\"], \"markers\": [\"m\", \"n\"],\n"
                                "\"frames\": [{\"a\": \"v\"}]}")
              .error(),
          2, "one code per marker");
  // Found by fuzzing: a camera listed twice let a frame name an unknown one (and wrote a file
  // with a key twice).
  refused(parse_visibility_json("{\"cameras\": [\"c2\",\n \"c2\"], \"markers\": [\"m\"],\n"
                                "\"frames\": [{\"c0\": \"v\", \"c2\": \"o\"}]}")
              .error(),
          2, "listed twice");
  refused(parse_joints_json("{\"frame_rate\": 100, \"joints\": [\"hip\",\n \"hip\"],\n"
                            "\"frames\": []}")
              .error(),
          2, "listed twice");
  refused(parse_joints_json("{\"frame_rate\": 100, \"joints\": [\"hip\"],\n"
                            "\"frames\": [[[0, 0]]]}")
              .error(),
          2, "[x, y, z]");
  refused(parse_joints_json("{\"frame_rate\": 0, \"joints\": [], \"frames\": []}").error(), 1,
          "positive");
  VisibilityTable short_table = table;
  short_table.codes.pop_back();
  EXPECT_FALSE(format_visibility_json(short_table));
}

TEST(Report, KeepsReportJsonsKeysAndUnits) {
  mocap::Report r;
  r.frames = 2;
  r.from_images = true;
  r.wand_length_mean_error_m = 0.001;
  r.lframe_rms_m = 0.0005;
  r.cameras = {{.name = "cam1",
                .rms_px = 0.25,
                .compared = true,
                .position_error_m = 0.002,
                .rotation_error_rad = math::radians(0.5),
                .focal_error_px = -0.1},
               {.name = "cam2", .rms_px = 0.3}};
  r.detection = mocap::DetectionEvaluation{.merged = 3, .compared = true, .recall = 1.0};
  r.markers_3d =
      mocap::MarkerEvaluation{.expected = 10,
                              .reconstructed = 9,
                              .gap_examples = {{.frame = 1, .marker = "LKNE", .cameras = 2}},
                              .error_m = {.mean = 0.0008, .p95 = 0.001, .max = 0.002, .count = 9}};
  const auto j = nlohmann::json::parse(format_report_json(r, {.take = "t", .output = "o"}, -1));
  EXPECT_EQ(j["take"], "t");
  EXPECT_EQ(j["source"], "images");
  EXPECT_DOUBLE_EQ(j["calibration"]["wand_length_error_mm"]["mean"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["calibration"]["lframe_rms_mm"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(j["cameras"][0]["position_error_mm"].get<double>(), 2.0);
  EXPECT_NEAR(j["cameras"][0]["rotation_error_deg"].get<double>(), 0.5, 1e-12);
  EXPECT_FALSE(j["cameras"][1].contains("position_error_mm"));
  EXPECT_EQ(j["detection"]["merged"], 3);
  EXPECT_TRUE(j["detection"].contains("centroid_error_px"));
  EXPECT_DOUBLE_EQ(j["markers_3d"]["error_mm"]["mean"].get<double>(), 0.8);
  EXPECT_EQ(j["markers_3d"]["gap_examples"][0]["marker"], "LKNE");
  EXPECT_FALSE(j.contains("ground_truth"));
  r.markers_3d.reset();
  r.ground_truth = "none";
  EXPECT_EQ(nlohmann::json::parse(format_report_json(r, {}))["ground_truth"], "none");
}

TEST(FrameSources, PngAndRawDirectoriesReadWhatWasWritten) {
  const mocap::SimulatedCapture sim = small_session();
  const auto rendered = mocap::rendered_frames(sim);
  const fs::path dir = scratch("kinema_frames_png");
  std::vector<std::string> lines;
  ASSERT_TRUE(write_png_frames(dir, *rendered, {.threads = 2},
                               [&](std::string_view l) { lines.emplace_back(l); }));
  EXPECT_EQ(lines.back().rfind("kinema_frames_png 16/16", 0), 0u) << lines.back();
  auto png = open_png_directory(dir);
  ASSERT_TRUE(png) << png.error().to_string();
  EXPECT_EQ((*png)->cameras(), rendered->cameras());
  EXPECT_EQ((*png)->frame_count(), 4u);
  EXPECT_EQ((*png)->describe(1), (dir / "cam2").string());
  core::Image8 a, b;
  ASSERT_TRUE((*png)->read(3, 2, a));
  ASSERT_TRUE(rendered->read(3, 2, b));
  EXPECT_EQ(a.pixels, b.pixels);
  // Raw dumps of the same frames.
  const fs::path raw = scratch("kinema_frames_raw");
  for (std::size_t c = 0; c < 4; ++c) {
    fs::create_directories(raw / rendered->cameras()[c]);
    for (std::size_t f = 0; f < 4; ++f) {
      core::Image8 image;
      ASSERT_TRUE(rendered->read(c, f, image));
      const std::string bytes(image.pixels.begin(), image.pixels.end());
      ASSERT_TRUE(core::write_file_atomic(
          raw / rendered->cameras()[c] / ("f" + std::to_string(f) + ".raw"), bytes));
    }
  }
  auto dumps = open_raw_directory(raw, {.width = 320, .height = 256});
  ASSERT_TRUE(dumps) << dumps.error().to_string();
  ASSERT_TRUE((*dumps)->read(3, 2, a));
  EXPECT_EQ(a.pixels, b.pixels);
  auto wrong = open_raw_directory(raw, {.width = 321, .height = 256});
  ASSERT_TRUE(wrong);
  EXPECT_FALSE((*wrong)->read(0, 0, a));  // the size disagrees with the file
  // Refusals: no camera directories, cameras with different frame counts.
  fs::remove(dir / "cam3" / "000001.png");
  auto uneven = open_png_directory(dir);
  ASSERT_FALSE(uneven);
  EXPECT_NE(uneven.error().message.find("frames, but camera"), std::string::npos);
  auto empty = open_png_directory(dir / "cam1");
  ASSERT_FALSE(empty);
  EXPECT_EQ(empty.error().code, core::ErrorCode::kInvalidArgument);
  EXPECT_FALSE(open_raw_directory(raw, {.width = 320, .height = 256, .bits_per_pixel = 16}));
}

}  // namespace
}  // namespace kinema::io
