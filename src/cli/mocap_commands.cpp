// `kinema mocap …`: the group, and `mocap triangulate` (docs/cli.md, docs/mocap.md). The work is
// mocap::triangulate_take (mocap/pipeline); this file reads and writes files.
#include "mocap_commands.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command_support.hpp"

#include "kinema/cli/app.hpp"
#include "kinema/core/file.hpp"
#include "kinema/io/deeplabcut.hpp"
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
  std::string pose_model = "auto";
  std::string keypoint_names;
  int person = 0;
  double fps = 0.0;
  std::string output;
  std::string method = "nonlinear";
  int min_cameras = 2;
  std::string max_reprojection = "auto";
  double min_confidence = 0.0;
  bool ransac = false;
  bool y_up = false;
};

// What the observations were read from, for the summary.
struct ObservationSource {
  std::string format;  // "kinema", "openpose" or "deeplabcut"
  std::string model;   // OpenPose: the keypoint model's name
  nlohmann::ordered_json pairing = nlohmann::ordered_json::object();  // file camera → rig camera
};

// --keypoint-names "a,b,c" or "@FILE" (one name a line; blank lines skipped) → a model.
core::Result<io::KeypointModel> named_model(const std::string& text) {
  std::string list = text;
  char separator = ',';
  if (!text.empty() && text.front() == '@') {
    auto file = core::read_file(text.substr(1));
    if (!file) return file.error();
    list = *file;
    separator = '\n';
  }
  std::vector<std::string> names;
  std::size_t start = 0;
  while (start <= list.size()) {
    std::size_t end = std::min(list.find(separator, start), list.size());
    std::string name = list.substr(start, end - start);
    const auto first = name.find_first_not_of(" \t\r");
    name = first == std::string::npos
               ? ""
               : name.substr(first, name.find_last_not_of(" \t\r") - first + 1);
    if (!name.empty() || separator == ',') names.push_back(std::move(name));
    start = end + 1;
  }
  auto model = io::named_keypoint_model(std::move(names));
  if (!model) return core::invalid_argument("--keypoint-names: " + model.error().message);
  return model;
}

// A directory of OpenPose output, the model chosen by --pose-model / --keypoint-names (auto: by
// the files' keypoint count).
core::Result<mocap::TakeObservations> read_openpose(const TriangulateOptions& o,
                                                    ObservationSource& source) {
  const io::OpenPoseReadOptions options{.person = o.person};
  core::Result<io::KeypointModel> model = core::invalid_argument("no model");
  if (!o.keypoint_names.empty()) {
    model = named_model(o.keypoint_names);
  } else {
    const auto count = io::openpose_keypoint_count(o.observations, options);
    if (!count) return count.error();
    model = io::choose_keypoint_model(o.pose_model, *count);
  }
  if (!model) return model.error();
  source.model = model->name;
  return io::read_openpose_directory(o.observations, *model, options);
}

// The observations: a directory of OpenPose output — its cameras paired with the rig's in sorted
// order (Pose2Sim's rule: their folder names rarely match) —, a directory of DeepLabCut CSV files
// (one per camera, named as the rig's) or kinema's JSON, matched by name.
core::Result<mocap::TakeObservations> read_observations(const TriangulateOptions& o,
                                                        const mocap::Rig& rig,
                                                        ObservationSource& source) {
  std::error_code ec;
  const bool directory = fs::is_directory(o.observations, ec);
  source.format = !directory                                    ? "kinema"
                  : io::is_deeplabcut_directory(o.observations) ? "deeplabcut"
                                                                : "openpose";
  if (source.format != "openpose" && (!o.keypoint_names.empty() || o.pose_model != "auto"))
    return core::invalid_argument(
        "--pose-model and --keypoint-names name OpenPose keypoints; DeepLabCut and kinema files "
        "name their own");
  core::Result<mocap::TakeObservations> obs = core::invalid_argument("no observations");
  if (source.format == "openpose")
    obs = read_openpose(o, source);
  else if (source.format == "deeplabcut")
    obs = io::read_deeplabcut_directory(o.observations, {.individual = o.person});
  else
    obs = io::read_observations_json(o.observations);
  if (!obs) return obs.error();
  const std::vector<std::string> file_cameras = obs->cameras;
  if (source.format == "openpose") {
    if (obs->cameras.size() != rig.cameras.size())
      return core::invalid_argument(
          fmt::format("the OpenPose directory has {} camera folders and the rig {} cameras",
                      obs->cameras.size(), rig.cameras.size()));
    obs->cameras.clear();
    for (const auto& c : rig.cameras) obs->cameras.push_back(c.name);
    std::sort(obs->cameras.begin(), obs->cameras.end());
  }
  for (std::size_t c = 0; c < file_cameras.size(); ++c)
    source.pairing[file_cameras[c]] = obs->cameras[c];
  return mocap::to_rig_order(*obs, rig.cameras, {.file = o.observations});
}

// --max-reprojection: "auto" (the default), "none" or pixels > 0.
core::Result<void> set_threshold(const std::string& text,
                                 mocap::TakeTriangulationOptions& options) {
  if (text == "auto") return core::ok();
  options.automatic_threshold = false;
  if (text == "none") return core::ok();
  const auto px = parse_number_list(text);
  if (!px || px->size() != 1 || !((*px)[0] > 0.0))
    return core::invalid_argument(fmt::format(
        "--max-reprojection must be auto, none or a number of pixels > 0, not '{}'", text));
  options.triangulation.max_reprojection_px = (*px)[0];
  options.triangulation.ransac.threshold_px = (*px)[0];
  return core::ok();
}

nlohmann::ordered_json summary(const TriangulateOptions& o, const mocap::TriangulatedTake& t,
                               const mocap::Rig& rig, const ObservationSource& source) {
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
  doc["trc_unit"] = "m";
  doc["observations_format"] = source.format;
  if (!source.model.empty()) doc["keypoint_model"] = source.model;
  doc["threshold"] = t.threshold_automatic           ? "automatic"
                     : std::isfinite(t.threshold_px) ? "given"
                                                     : "none";
  doc["threshold_px"] = std::isfinite(t.threshold_px) ? nlohmann::ordered_json(t.threshold_px)
                                                      : nlohmann::ordered_json();
  if (t.threshold_automatic) doc["threshold_passes"] = t.threshold_passes;
  doc["camera_pairing"] = source.pairing;
  doc["cameras"] = nlohmann::ordered_json::array();
  for (std::size_t c = 0; c < rig.cameras.size(); ++c)
    doc["cameras"].push_back({{"name", rig.cameras[c].name},
                              {"observations", t.cameras[c].observations},
                              {"observations_used", t.cameras[c].observations_used},
                              {"mean_reprojection_px", t.cameras[c].mean_reprojection_px()},
                              {"median_reprojection_px", t.cameras[c].median_reprojection_px},
                              {"dropped_fraction", t.cameras[c].dropped_fraction()}});
  doc["warnings"] = t.warnings;
  doc["points_per_marker"] = nlohmann::ordered_json::object();
  for (std::size_t m = 0; m < t.markers.markers.size(); ++m)
    doc["points_per_marker"][t.markers.markers[m]] = t.points_per_marker[m];
  return doc;
}

int run_triangulate(const TriangulateOptions& o, const CommandContext& context) {
  const char* who = "kinema mocap triangulate: ";
  auto method = mocap::parse_triangulation_method(o.method);
  if (!method) return fail(context, who, "--method: " + method.error().message);
  mocap::TakeTriangulationOptions options{.triangulation = {.method = *method,
                                                            .min_cameras = o.min_cameras,
                                                            .min_weight = o.min_confidence},
                                          .frame_rate = o.fps};
  if (auto set = set_threshold(o.max_reprojection, options); !set)
    return fail(context, who, set.error());
  // --ransac: camera-pair RANSAC whose inlier test is the reprojection threshold.
  if (o.ransac) {
    if (o.max_reprojection == "none")
      return fail(context, who, "--ransac needs a reprojection threshold (auto or pixels)");
    options.triangulation.selection = mocap::RobustSelection::kRansac;
  }
  if (auto valid = options.validate(); !valid) return fail(context, who, valid.error());
  const io::RigReadOptions rig_options{.length_unit_m = o.rig_unit};
  if (auto valid = rig_options.validate(); !valid) return fail(context, who, valid.error());
  if (fs::path(o.output).extension() != ".trc")
    return fail(context, who, "-o must name a .trc file");
  auto rig = io::read_rig(o.cameras, rig_options);
  if (!rig) return fail(context, who, rig.error());
  ObservationSource source;
  auto obs = read_observations(o, *rig, source);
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
  for (const std::string& w : triangulated->warnings)
    context.err << who << "warning: " << w << '\n';
  context.out << summary(o, *triangulated, *rig, source).dump() << '\n';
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
                                      "unlabelled blobs; OpenPose or DeepLabCut directories) "
                                      "into 3-D markers (TRC, metres); prints a JSON summary, "
                                      "warnings on stderr");
  t->add_option("--cameras", tri->cameras,
                "Camera rig: .json (kinema), .toml (Pose2Sim / anipose) or .yml (OpenCV)")
      ->required();
  t->add_option("--rig-unit", tri->rig_unit,
                "Metres per translation unit of a TOML or YAML rig (0.001 for mm)")
      ->default_val(1.0);
  t->add_option("--observations", tri->observations,
                "Observation JSON, a directory of OpenPose output (one sub-directory per camera) "
                "or a directory of DeepLabCut CSV files (one per camera, named as in the rig)")
      ->required();
  t->add_option("--pose-model", tri->pose_model,
                "OpenPose keypoint model: auto (25 keypoints: body_25b, 18: coco, any other "
                "count: kp0, kp1, ... in index order), body_25b, body_25 or coco")
      ->default_val("auto");
  t->add_option("--keypoint-names", tri->keypoint_names,
                "Names of the OpenPose keypoints in index order: a,b,c or @FILE (one a line)");
  t->add_option("--person", tri->person,
                "Which person of each OpenPose file (individual of a multi-animal DeepLabCut file)")
      ->default_val(0);
  t->add_option("--fps", tri->fps, "Frame rate (Hz), when the observations do not give one");
  t->add_option("-o,--output", tri->output, "Output TRC file (metres, whatever --rig-unit)")
      ->required();
  t->add_option("--method", tri->method, "midpoint, dlt or nonlinear")->default_val("nonlinear");
  t->add_option("--min-cameras", tri->min_cameras, "Fewest cameras a point needs")->default_val(2);
  t->add_option(
       "--max-reprojection", tri->max_reprojection,
       "Drop observations whose reprojection error exceeds this, worst first: auto (from "
       "the take's residuals: 4.18 x their first quartile, at least 1 px), none, or pixels")
      ->default_val("auto");
  t->add_option("--min-confidence", tri->min_confidence, "Ignore 2-D points below this confidence")
      ->default_val(0.0);
  t->add_flag("--ransac", tri->ransac,
              "Select cameras by RANSAC over pairs (inliers within the reprojection threshold) "
              "before the greedy rejection");
  t->add_flag("--y-up", tri->y_up,
              "Write the Z-up world as OpenSim's Y-up (x, y, z) → (y, z, x), as Pose2Sim does");
  t->footer(
      "Robust by default: with --max-reprojection auto the threshold is estimated from the take: "
      "4.18 x the first quartile of every observation's reprojection error (3.17 sigma of Gaussian "
      "pixel noise, unmoved by up to 75 % outliers), re-estimated pass by pass from 1 px up, so a "
      "camera whose calibration is off is dropped from the points it would spoil. A camera whose "
      "median error exceeds the threshold is named in a warning "
      "(stderr and the summary's \"warnings\"); cameras[] gives each one's median error and "
      "dropped fraction. See docs/mocap.md.");
  t->callback([tri, context, &action] {
    action = [tri, context] { return run_triangulate(*tri, context); };
  });

  add_calibrate_commands(*group, context, action);
  add_simulate_command(*group, context, action);
  add_capture_commands(*group, context, action);
  add_fill_filter_commands(*group, context, action);
  add_track_command(*group, context, action);
}

}  // namespace kinema::cli::detail
