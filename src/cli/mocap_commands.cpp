// `kinema mocap …`: the group, and `mocap triangulate` (docs/cli.md, docs/mocap.md). The work is
// mocap::triangulate_take (mocap/pipeline); this file reads and writes files.
#include "mocap_commands.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command_support.hpp"

#include "kinema/cli/app.hpp"
#include "kinema/io/observations.hpp"
#include "kinema/io/rig.hpp"
#include "kinema/io/trc.hpp"
#include "kinema/mocap/pipeline/triangulate_take.hpp"

namespace kinema::cli::detail {
namespace {

namespace fs = std::filesystem;

struct TriangulateOptions {
  std::string cameras;
  double rig_unit = 1.0;
  std::string observations;
  std::string pose_model = "body_25b";
  int person = 0;
  double fps = 0.0;
  std::string output;
  std::string method = "nonlinear";
  int min_cameras = 2;
  double max_reprojection = std::numeric_limits<double>::infinity();
  double min_confidence = 0.0;
  bool ransac = false;
  bool y_up = false;
};

// The observations: a directory of OpenPose output — its cameras paired with the rig's in sorted
// order (Pose2Sim's rule: their folder names rarely match) — or kinema's JSON, matched by name.
// `pairing` receives each file camera's rig camera.
core::Result<mocap::TakeObservations> read_observations(const TriangulateOptions& o,
                                                        const mocap::Rig& rig,
                                                        nlohmann::ordered_json& pairing) {
  std::error_code ec;
  const bool openpose = fs::is_directory(o.observations, ec);
  core::Result<mocap::TakeObservations> obs = core::invalid_argument("no observations");
  if (openpose) {
    auto model = io::keypoint_model(o.pose_model);
    if (!model) return model.error();
    obs = io::read_openpose_directory(o.observations, *model, {.person = o.person});
  } else {
    obs = io::read_observations_json(o.observations);
  }
  if (!obs) return obs.error();
  const std::vector<std::string> file_cameras = obs->cameras;
  if (openpose) {
    if (obs->cameras.size() != rig.cameras.size())
      return core::invalid_argument(
          fmt::format("the OpenPose directory has {} camera folders and the rig {} cameras",
                      obs->cameras.size(), rig.cameras.size()));
    obs->cameras.clear();
    for (const auto& c : rig.cameras) obs->cameras.push_back(c.name);
    std::sort(obs->cameras.begin(), obs->cameras.end());
  }
  pairing = nlohmann::ordered_json::object();
  for (std::size_t c = 0; c < file_cameras.size(); ++c) pairing[file_cameras[c]] = obs->cameras[c];
  return mocap::to_rig_order(*obs, rig.cameras, {.file = o.observations});
}

nlohmann::ordered_json summary(const TriangulateOptions& o, const mocap::TriangulatedTake& t,
                               const mocap::Rig& rig, const nlohmann::ordered_json& pairing) {
  nlohmann::ordered_json doc;
  doc["output"] = o.output;
  doc["frames"] = t.markers.frame_count();
  doc["markers"] = t.markers.markers.size();
  doc["points"] = t.points();
  doc["gaps"] = t.gaps();
  doc["gaps_too_few_cameras"] = t.gaps_too_few_cameras;
  doc["gaps_degenerate"] = t.gaps_degenerate;
  if (t.unlabelled) {
    doc["unlabelled"] = true;
    doc["ghosts_rejected"] = t.ghosts_rejected;
    doc["unmatched_blobs"] = t.unmatched_blobs;
  }
  doc["mean_reprojection_px"] = t.mean_reprojection_px();
  doc["median_reprojection_px"] = t.median_reprojection_px();
  doc["mean_cameras_used"] = t.mean_cameras_used();
  doc["camera_pairing"] = pairing;
  doc["cameras"] = nlohmann::ordered_json::array();
  for (std::size_t c = 0; c < rig.cameras.size(); ++c)
    doc["cameras"].push_back({{"name", rig.cameras[c].name},
                              {"observations_used", t.cameras[c].observations_used},
                              {"mean_reprojection_px", t.cameras[c].mean_reprojection_px()}});
  doc["points_per_marker"] = nlohmann::ordered_json::object();
  for (std::size_t m = 0; m < t.markers.markers.size(); ++m)
    doc["points_per_marker"][t.markers.markers[m]] = t.points_per_marker[m];
  return doc;
}

int run_triangulate(const TriangulateOptions& o, const CommandContext& context) {
  const char* who = "kinema mocap triangulate: ";
  auto method = mocap::parse_triangulation_method(o.method);
  if (!method) return fail(context, who, "--method: " + method.error().message);
  mocap::TakeTriangulationOptions options{
      .triangulation = {.method = *method,
                        .min_cameras = o.min_cameras,
                        .max_reprojection_px = o.max_reprojection,
                        .min_weight = o.min_confidence},
      .frame_rate = o.fps};
  // --ransac: camera-pair RANSAC whose inlier test is the reprojection tolerance.
  if (o.ransac && std::isfinite(o.max_reprojection)) {
    options.triangulation.selection = mocap::RobustSelection::kRansac;
    options.triangulation.ransac.threshold_px = o.max_reprojection;
  }
  if (auto valid = options.validate(); !valid) return fail(context, who, valid.error());
  const io::RigReadOptions rig_options{.length_unit_m = o.rig_unit};
  if (auto valid = rig_options.validate(); !valid) return fail(context, who, valid.error());
  if (fs::path(o.output).extension() != ".trc")
    return fail(context, who, "-o must name a .trc file");
  auto rig = io::read_rig(o.cameras, rig_options);
  if (!rig) return fail(context, who, rig.error());
  nlohmann::ordered_json pairing;
  auto obs = read_observations(o, *rig, pairing);
  if (!obs) return fail(context, who, obs.error());
  if (!(o.fps > 0.0) && !(obs->frame_rate > 0.0))
    return fail(context, who, "the observations give no frame rate: pass --fps");
  auto triangulated = mocap::triangulate_take(rig->cameras, *obs, options);
  if (!triangulated) return fail(context, who, triangulated.error());
  mocap::MarkerTrajectories markers = triangulated->markers;
  if (o.y_up)  // Z-up world → OpenSim's Y-up, (x, y, z) → (y, z, x), as Pose2Sim writes
    for (math::Vec3& p : markers.positions) p = math::Vec3(p.y(), p.z(), p.x());
  if (auto written = io::write_trc(o.output, markers, {.decimals = 6}); !written)
    return fail(context, who, written.error());
  context.out << summary(o, *triangulated, *rig, pairing).dump() << '\n';
  return kExitOk;
}

}  // namespace

void add_mocap_commands(CLI::App& app, const CommandContext& context,
                        std::function<int()>& action) {
  CLI::App* group = app.add_subcommand("mocap",
                                       "Optical motion capture: studio simulation, marker "
                                       "detection, calibration, triangulation (docs/mocap.md)");
  group->require_subcommand(1);

  auto tri = std::make_shared<TriangulateOptions>();
  CLI::App* t = group->add_subcommand("triangulate",
                                      "Reconstruct 2-D observations (kinema JSON, labelled or "
                                      "unlabelled blobs, or a directory of OpenPose JSON per "
                                      "camera) into 3-D "
                                      "markers (TRC); prints a JSON summary");
  t->add_option("--cameras", tri->cameras,
                "Camera rig: .json (kinema), .toml (Pose2Sim / anipose) or .yml (OpenCV)")
      ->required();
  t->add_option("--rig-unit", tri->rig_unit,
                "Metres per translation unit of a TOML or YAML rig (0.001 for mm)")
      ->default_val(1.0);
  t->add_option("--observations", tri->observations,
                "Observation JSON, or a directory of OpenPose output")
      ->required();
  t->add_option("--pose-model", tri->pose_model,
                "OpenPose keypoint model: body_25b, body_25 or coco")
      ->default_val("body_25b");
  t->add_option("--person", tri->person, "Which person of each OpenPose file")->default_val(0);
  t->add_option("--fps", tri->fps, "Frame rate (Hz), when the observations do not give one");
  t->add_option("-o,--output", tri->output, "Output TRC file (metres)")->required();
  t->add_option("--method", tri->method, "midpoint, dlt or nonlinear")->default_val("nonlinear");
  t->add_option("--min-cameras", tri->min_cameras, "Fewest cameras a point needs")->default_val(2);
  t->add_option("--max-reprojection", tri->max_reprojection,
                "Drop cameras whose reprojection error exceeds this (pixels), worst first");
  t->add_option("--min-confidence", tri->min_confidence, "Ignore 2-D points below this confidence")
      ->default_val(0.0);
  t->add_flag("--ransac", tri->ransac,
              "Select cameras by RANSAC over pairs instead of greedy rejection");
  t->add_flag("--y-up", tri->y_up,
              "Write the Z-up world as OpenSim's Y-up (x, y, z) → (y, z, x), as Pose2Sim does");
  t->callback([tri, context, &action] {
    action = [tri, context] { return run_triangulate(*tri, context); };
  });

  add_calibrate_commands(*group, context, action);
  add_simulate_command(*group, context, action);
  add_capture_commands(*group, context, action);
}

}  // namespace kinema::cli::detail
