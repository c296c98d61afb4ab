// The take directory's one reader and writer, and the reconstruction directory (io/take.hpp).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <system_error>

#include <nlohmann/json.hpp>

#include "directory.hpp"
#include "json_reader.hpp"

#include "kinema/core/file.hpp"
#include "kinema/io/calibration_input.hpp"
#include "kinema/io/frame_sources.hpp"
#include "kinema/io/gltf.hpp"
#include "kinema/io/observations.hpp"
#include "kinema/io/rig.hpp"
#include "kinema/io/take.hpp"
#include "kinema/io/trc.hpp"
#include "kinema/math/types.hpp"
#include "kinema/mocap/studio/rig_layout.hpp"

namespace kinema::io {
namespace {

namespace fs = std::filesystem;

// The layout of a take directory (docs/mocap.md, "Take directories"): the one place that names
// its files.
struct TakePaths {
  fs::path dir;
  fs::path manifest() const { return dir / "take.json"; }
  fs::path nominal_rig() const { return dir / "calibration" / "cameras.json"; }
  fs::path wand() const { return dir / "calibration" / "wand.json"; }
  fs::path lframe() const { return dir / "calibration" / "lframe.json"; }
  static constexpr const char* kLframeObservations = "lframe_observations.json";
  fs::path blobs() const { return dir / "blobs.json"; }
  fs::path images() const { return dir / "images"; }
  fs::path empty_volume() const { return dir / "background"; }
  fs::path true_rig() const { return dir / "cameras.json"; }
  fs::path true_markers() const { return dir / "markers.trc"; }
  fs::path projections() const { return dir / "projections.json"; }
  fs::path joints() const { return dir / "joints.json"; }
  fs::path visibility() const { return dir / "visibility.json"; }
  fs::path scene() const { return dir / "scene.glb"; }
};

bool is_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}
bool is_dir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

core::Result<void> read_truth(const TakePaths& paths, TakeDirectory& take) {
  mocap::GroundTruth& truth = take.truth;
  truth.marker_diameter_m = take.manifest.marker_diameter_m;
  if (is_file(paths.true_rig())) {
    KINEMA_GET(rig, read_rig(paths.true_rig()));
    truth.rig = std::move(rig->cameras);
  }
  if (is_file(paths.true_markers())) {
    KINEMA_GET(trc, read_trc(paths.true_markers()));
    truth.markers = std::move(trc->trajectories);
  }
  if (is_file(paths.projections())) {
    KINEMA_GET(projections, read_observations_json(paths.projections()));
    if (!projections->labelled())
      return core::invalid_argument("the projections are labelled (one point per marker)",
                                    {.file = paths.projections().string()});
    truth.projections = std::move(*projections);
  }
  if (is_file(paths.joints())) {
    KINEMA_GET(text, core::read_file(paths.joints()));
    KINEMA_GET(joints, parse_joints_json(*text, paths.joints().string()));
    truth.joints = std::move(*joints);
  }
  if (is_file(paths.visibility())) {
    KINEMA_GET(text, core::read_file(paths.visibility()));
    KINEMA_GET(visibility, parse_visibility_json(*text, paths.visibility().string()));
    take.visibility = std::move(*visibility);
  }
  return core::ok();
}

// Where write_take takes the manifest's capture fields from.
TakeManifest manifest_of(const TakeDirectory& take) {
  const mocap::CaptureTake& capture = take.capture;
  TakeManifest m = take.manifest;
  m.frame_rate = capture.frame_rate;
  m.frames = static_cast<int>(capture.images ? capture.images->frame_count()
                                             : capture.blobs.frame_count());
  m.cameras.clear();
  for (const mocap::Camera& c : capture.nominal_rig) m.cameras.push_back(c.name);
  m.wand_a_m = capture.wand.a;
  m.wand_b_m = capture.wand.b;
  m.lframe = capture.lframe.markers_in_world;
  m.images = capture.images != nullptr;
  return m;
}

core::Result<void> write_scene(const TakePaths& paths, const TakeDirectory& take) {
  const std::vector<mocap::Camera>& cameras =
      take.truth.rig.empty() ? take.capture.nominal_rig : take.truth.rig;
  GltfWriteOptions gltf{.binary = true, .up = GltfSourceUp::kZ};
  const double duration = std::max(take.scene.frame_time, take.scene.duration());
  for (const mocap::Camera& c : cameras) {
    GltfCamera g;
    g.name = c.name;
    g.yfov = mocap::pinhole_vertical_fov(c);
    g.aspect_ratio = static_cast<double>(c.width) / c.height;
    g.times = {0.0, duration};
    const math::RigidTransform pose = mocap::world_from_viewer_camera(c);
    g.world_from_camera = {pose, pose};
    gltf.cameras.push_back(g);
  }
  return write_gltf(paths.scene(), take.scene, gltf);
}

}  // namespace

core::Result<TakeDirectory> read_take(const fs::path& dir) {
  const TakePaths paths{dir};
  TakeDirectory take;
  KINEMA_GET(manifest, read_take_manifest(paths.manifest()));
  take.manifest = std::move(*manifest);
  mocap::CaptureTake& capture = take.capture;
  capture.frame_rate = take.manifest.frame_rate;
  capture.wand = {.a = take.manifest.wand_a_m, .b = take.manifest.wand_b_m};
  KINEMA_GET(nominal, read_rig(paths.nominal_rig()));
  KINEMA_GET(wand, read_blobs_json(paths.wand(), nominal->cameras));
  capture.wand_observations = std::move(*wand);
  if (is_file(paths.lframe())) {
    KINEMA_GET(lframe, read_lframe_json(paths.lframe()));
    KINEMA_GET(lframe_blobs, read_blobs_json(lframe->observations, nominal->cameras));
    capture.lframe.markers_in_world = lframe->markers_in_world;
    capture.lframe_observations = std::move(*lframe_blobs);
  }
  const bool images = is_dir(paths.images());
  if (is_file(paths.blobs())) {
    KINEMA_GET(blobs, read_blobs_json(paths.blobs(), nominal->cameras));
    capture.blobs = std::move(*blobs);
  } else if (!images) {
    return core::make_error(core::ErrorCode::kIo, "the take has neither blobs.json nor images/",
                            {.file = dir.string()});
  }
  if (images) {
    KINEMA_GET(frames, open_png_directory(paths.images()));
    capture.images = std::move(*frames);
    if (is_dir(paths.empty_volume())) {
      KINEMA_GET(empty, open_png_directory(paths.empty_volume()));
      capture.empty_volume = std::move(*empty);
    }
  }
  capture.nominal_rig = std::move(nominal->cameras);
  KINEMA_TRY(read_truth(paths, take));
  return take;
}

core::Result<void> write_take(const fs::path& dir, const TakeDirectory& take,
                              const TakeWriteOptions& options) {
  const TakePaths paths{dir};
  const mocap::CaptureTake& capture = take.capture;
  std::error_code ec;
  fs::create_directories(dir / "calibration", ec);
  if (ec)
    return detail::io_error(dir, fmt::format("cannot create the take directory: {}", ec.message()));
  const TakeManifest manifest = manifest_of(take);
  KINEMA_TRY(format_take_manifest(manifest));  // refuse early what the reader would
  // Ground truth: the rig, 3-D markers, joints, projections with visibility.
  if (!take.truth.rig.empty()) KINEMA_TRY(write_rig(paths.true_rig(), {take.truth.rig}));
  if (!take.truth.markers.markers.empty())
    KINEMA_TRY(write_trc(paths.true_markers(), take.truth.markers, {.decimals = 7}));
  if (!take.truth.joints.markers.empty()) {
    KINEMA_GET(joints, format_joints_json(take.truth.joints));
    KINEMA_TRY(core::write_file_atomic(paths.joints(), *joints));
  }
  if (!take.truth.projections.cameras.empty())
    KINEMA_TRY(write_observations_json(paths.projections(), take.truth.projections));
  if (!take.visibility.codes.empty()) {
    KINEMA_GET(visibility, format_visibility_json(take.visibility));
    KINEMA_TRY(core::write_file_atomic(paths.visibility(), *visibility));
  }
  if (!capture.blobs.cameras.empty())
    KINEMA_TRY(write_observations_json(paths.blobs(), capture.blobs));
  // Calibration takes: nominal intrinsics, the wand waved, the L-frame on the floor.
  KINEMA_TRY(write_rig(paths.nominal_rig(), {capture.nominal_rig}));
  KINEMA_TRY(write_observations_json(paths.wand(), capture.wand_observations));
  if (!capture.lframe.markers_in_world.empty()) {
    KINEMA_TRY(
        write_observations_json(paths.lframe().parent_path() / TakePaths::kLframeObservations,
                                capture.lframe_observations));
    KINEMA_TRY(
        write_lframe_json(paths.lframe(), {.markers_in_world = capture.lframe.markers_in_world,
                                           .observations = TakePaths::kLframeObservations}));
  }
  if (take.scene.frame_count > 0) KINEMA_TRY(write_scene(paths, take));
  // Frames: the empty volume first, as a studio records it before the subject walks in.
  const FrameWriteOptions frames{.compression_level = options.png_compression,
                                 .threads = options.threads};
  if (capture.empty_volume)
    KINEMA_TRY(write_png_frames(paths.empty_volume(), *capture.empty_volume, frames));
  if (capture.images)
    KINEMA_TRY(write_png_frames(paths.images(), *capture.images, frames, options.progress));
  // The manifest last: a take.json says the directory is complete.
  return write_take_manifest(paths.manifest(), manifest);
}

std::string format_report_json(const mocap::Report& r, const ReconstructionFiles& files,
                               int indent) {
  using json = nlohmann::ordered_json;
  const auto summary = [](const mocap::ErrorSummary& s, double scale) {
    return json{{"mean", s.mean * scale},
                {"p95", s.p95 * scale},
                {"max", s.max * scale},
                {"count", s.count}};
  };
  json report;
  report["take"] = files.take;
  report["output"] = files.output;
  report["frames"] = r.frames;
  report["source"] = r.from_images ? "images" : "blobs.json";
  report["calibration"] = {
      {"rms_px", r.calibration_rms_px},
      {"frames_used", r.calibration_frames_used},
      {"wand_length_error_mm",
       {{"mean", r.wand_length_mean_error_m * 1e3}, {"rms", r.wand_length_rms_error_m * 1e3}}},
      {"lframe_rms_mm", r.lframe_rms_m * 1e3},
      {"seconds", r.calibration_seconds}};
  report["points"] = r.points;
  report["ghosts_rejected"] = r.ghosts_rejected;
  report["match_ms_per_frame"] = r.match_ms_per_frame;
  if (r.detection) {
    const mocap::DetectionEvaluation& d = *r.detection;
    json& j = report["detection"];
    j = {{"merged", d.merged}, {"detect_us_per_image", d.detect_us_per_image}};
    if (d.compared) {
      j["recall"] = d.recall;
      j["precision"] = d.precision;
      j["centroid_error_px"] = summary(d.centroid_error_px, 1.0);
    }
  }
  json cameras = json::array();
  for (const mocap::CameraEvaluation& c : r.cameras) {
    json j = {{"name", c.name}, {"rms_px", c.rms_px}};
    if (c.compared) {
      j["position_error_mm"] = c.position_error_m * 1e3;
      j["rotation_error_deg"] = math::degrees(c.rotation_error_rad);
      j["focal_error_px"] = c.focal_error_px;
    }
    cameras.push_back(j);
  }
  report["cameras"] = cameras;
  if (r.markers_3d) {
    const mocap::MarkerEvaluation& m = *r.markers_3d;
    json gaps = json::array();
    for (const mocap::GapExample& g : m.gap_examples)
      gaps.push_back({{"frame", g.frame}, {"marker", g.marker}, {"cameras", g.cameras}});
    report["markers_3d"] = {
        {"expected", m.expected},         {"reconstructed", m.reconstructed},
        {"completeness", m.completeness}, {"gaps", m.gaps},
        {"gap_examples", gaps},           {"ghosts", m.ghosts},
        {"ghost_rate", m.ghost_rate},     {"error_mm", summary(m.error_m, 1e3)}};
  } else {
    report["ground_truth"] = r.ground_truth;
  }
  if (r.tracking) {
    const mocap::TrackingEvaluation& t = *r.tracking;
    json j = {{"trajectories", t.trajectories},
              {"named", t.named},
              {"seed_frame", t.seed_frame},
              {"swaps_repaired", t.swaps_repaired},
              {"unlabelled_points", t.unlabelled_points},
              {"gaps", t.gaps},
              {"gaps_filled", t.gaps_filled},
              {"seconds", t.seconds}};
    if (t.compared) {
      j["label_accuracy"] = t.label_accuracy;
      j["samples"] = t.samples;
      j["correct"] = t.correct;
      j["wrong"] = t.wrong;
    }
    report["tracking"] = j;
  } else if (!r.tracking_error.empty()) {
    report["tracking_error"] = r.tracking_error;
  }
  if (r.skeleton) {
    const mocap::SkeletonEvaluation& k = *r.skeleton;
    constexpr double kDegrees = 180.0 / 3.14159265358979323846;
    report["skeleton"] = {
        {"joints", k.joints},
        {"mpjpe_mm",
         {{"mean", 1e3 * k.joint_position_m.mean},
          {"p95", 1e3 * k.joint_position_m.p95},
          {"max", 1e3 * k.joint_position_m.max}}},
        {"joint_angle_error_deg",
         {{"mean", kDegrees * k.bone_direction_rad.mean},
          {"p95", kDegrees * k.bone_direction_rad.p95}}},
        {"bone_length_error_mm",
         {{"mean", 1e3 * k.bone_length_m.mean}, {"max", 1e3 * k.bone_length_m.max}}},
        {"floor_penetration_mm", {{"max", 1e3 * k.floor_penetration_m}}}};
  }
  return report.dump(indent, ' ', false, json::error_handler_t::replace);
}

core::Result<void> write_reconstruction(const fs::path& dir,
                                        const mocap::Reconstruction& reconstruction,
                                        const mocap::Report& report,
                                        const ReconstructionFiles& files) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    return detail::io_error(dir,
                            fmt::format("cannot create the output directory: {}", ec.message()));
  KINEMA_TRY(write_rig(dir / "cameras.json", {reconstruction.rig()}));
  if (reconstruction.detections)
    KINEMA_TRY(
        write_observations_json(dir / "detections.json", reconstruction.detections->observations));
  if (reconstruction.tracked) {
    // markers.trc: the set's names, gaps filled; points.trc: the unlabelled points as matched.
    KINEMA_TRY(write_trc(dir / "markers.trc", reconstruction.tracked->filled, {.decimals = 7}));
    KINEMA_TRY(write_trc(dir / "points.trc", reconstruction.markers, {.decimals = 7}));
  } else {
    KINEMA_TRY(write_trc(dir / "markers.trc", reconstruction.markers, {.decimals = 7}));
  }
  return core::write_file_atomic(dir / "report.json", format_report_json(report, files) + "\n");
}

}  // namespace kinema::io
