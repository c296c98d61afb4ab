// `kinema mocap triangulate` (and, as they land, the calibration commands): optical capture from
// the command line. docs/cli.md and docs/mocap.md describe them.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "rot_commands.hpp"
#include "studio_pipeline.hpp"

#include "kinema/cli/app.hpp"
#include "kinema/io/calibration_input.hpp"
#include "kinema/io/observations.hpp"
#include "kinema/io/rig.hpp"
#include "kinema/io/trc.hpp"
#include "kinema/mocap/calibrate/calibrate.hpp"
#include "kinema/mocap/calibrate/wand.hpp"
#include "kinema/mocap/triangulate/correspondence.hpp"
#include "kinema/mocap/triangulate/triangulate.hpp"

namespace kinema::cli::detail {
namespace {

int fail(const CommandContext& context, const char* who, const std::string& message) {
  context.err << who << message << '\n';
  return kExitUsage;
}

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

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

int run_triangulate(const TriangulateOptions& o, const CommandContext& context) {
  const char* who = "kinema mocap triangulate: ";
  mocap::TriangulationOptions options;
  if (o.method == "midpoint")
    options.method = mocap::TriangulationMethod::kMidpoint;
  else if (o.method == "dlt")
    options.method = mocap::TriangulationMethod::kDlt;
  else if (o.method == "nonlinear")
    options.method = mocap::TriangulationMethod::kNonlinear;
  else
    return fail(context, who,
                fmt::format("--method must be midpoint, dlt or nonlinear, not '{}'", o.method));
  if (o.min_cameras < 2) return fail(context, who, "--min-cameras must be at least 2");
  if (!(o.max_reprojection > 0.0))
    return fail(context, who, "--max-reprojection must be a positive number of pixels");
  if (!(o.min_confidence >= 0.0) || !std::isfinite(o.min_confidence))
    return fail(context, who, "--min-confidence must be a finite number ≥ 0");
  if (!(o.fps >= 0.0) || !std::isfinite(o.fps))
    return fail(context, who, "--fps must be a positive number");
  if (!(o.rig_unit > 0.0) || !std::isfinite(o.rig_unit))
    return fail(context, who, "--rig-unit must be a positive number of metres");
  if (std::filesystem::path(o.output).extension() != ".trc")
    return fail(context, who, "-o must name a .trc file");
  options.min_cameras = o.min_cameras;
  options.max_reprojection_px = o.max_reprojection;
  options.min_weight = o.min_confidence;
  if (o.ransac && std::isfinite(o.max_reprojection)) {
    options.selection = mocap::RobustSelection::kRansac;
    options.ransac.threshold_px = o.max_reprojection;
  }

  auto rig = io::read_rig(o.cameras, {.length_unit_m = o.rig_unit});
  if (!rig) return fail(context, who, rig.error().to_string());

  // Observations: a directory of OpenPose output, or kinema's JSON.
  core::Result<mocap::TakeObservations> obs = core::invalid_argument("");
  std::error_code ec;
  const bool openpose = std::filesystem::is_directory(o.observations, ec);
  if (openpose) {
    auto model = io::keypoint_model(o.pose_model);
    if (!model) return fail(context, who, model.error().to_string());
    obs = io::read_openpose_directory(o.observations, *model, {.person = o.person});
  } else {
    obs = io::read_observations_json(o.observations);
  }
  if (!obs) return fail(context, who, obs.error().to_string());
  // Observation cameras → rig cameras: by name; OpenPose directories pair with the rig's cameras
  // in sorted order (Pose2Sim's rule), since their folder names rarely match.
  const std::vector<std::string> file_cameras = obs->cameras;
  if (openpose) {
    if (obs->cameras.size() != rig->cameras.size())
      return fail(context, who,
                  fmt::format("the OpenPose directory has {} camera folders and the rig {} cameras",
                              obs->cameras.size(), rig->cameras.size()));
    std::vector<std::string> sorted;
    for (const auto& c : rig->cameras) sorted.push_back(c.name);
    std::sort(sorted.begin(), sorted.end());
    obs->cameras = sorted;
  }
  auto in_rig = mocap::to_rig_order(*obs, rig->cameras, {.file = o.observations});
  if (!in_rig) return fail(context, who, in_rig.error().to_string());
  nlohmann::ordered_json pairing = nlohmann::ordered_json::object();
  for (std::size_t c = 0; c < file_cameras.size(); ++c) pairing[file_cameras[c]] = obs->cameras[c];
  obs = std::move(*in_rig);

  const double fps = o.fps > 0.0 ? o.fps : obs->frame_rate;
  if (!(fps > 0.0)) return fail(context, who, "the observations give no frame rate: pass --fps");

  // Unlabelled blobs: each frame's points by correspondence search, written as U1 … Un in a
  // deterministic order (by x); identities across frames are the tracker's job, not this one's.
  std::vector<std::vector<mocap::MatchedPoint>> unlabelled;
  std::size_t ghosts = 0;
  std::size_t unmatched = 0;
  if (!obs->labelled()) {
    mocap::CorrespondenceOptions matching;
    matching.min_rays = o.min_cameras;
    matching.triangulation = options;
    if (std::isfinite(o.max_reprojection)) {
      matching.max_reprojection_px = o.max_reprojection;
      matching.max_epipolar_px = o.max_reprojection;
    }
    std::size_t most = 0;
    std::vector<mocap::Observation> blobs;
    for (const auto& frame : obs->frames) {
      blobs.clear();
      for (const mocap::Observation& p : frame)
        if (p.weight >= o.min_confidence) blobs.push_back(p);
      mocap::CorrespondenceResult r = mocap::match_unlabelled(rig->cameras, blobs, matching);
      std::sort(r.points.begin(), r.points.end(), [](const auto& a, const auto& b) {
        return a.point.point_in_world.x() < b.point.point_in_world.x();
      });
      ghosts += static_cast<std::size_t>(r.ghosts_rejected);
      unmatched += r.unmatched.size();
      for (auto& m : r.points)  // `used` now names each kept ray's rig camera, for the report
        for (std::size_t k = 0; k < m.blobs.size(); ++k)
          m.point.used[k] = blobs[static_cast<std::size_t>(m.blobs[k])].camera;
      most = std::max(most, r.points.size());
      unlabelled.push_back(std::move(r.points));
    }
    for (std::size_t i = 0; i < most; ++i) obs->markers.push_back(fmt::format("U{}", i + 1));
  }

  const std::size_t n_markers = obs->markers.size();
  const std::size_t n_frames = obs->frame_count();
  io::TrcData trc;
  trc.data_rate = fps;
  trc.camera_rate = fps;
  trc.orig_data_rate = fps;
  trc.orig_num_frames = static_cast<int>(n_frames);
  trc.units = "m";
  trc.source_name = std::filesystem::path(o.output).filename().string();
  trc.markers = obs->markers;
  trc.positions.assign(n_frames * n_markers,
                       math::Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
  std::vector<double> errors;
  std::vector<double> camera_error_sum(rig->cameras.size(), 0.0);
  std::vector<std::size_t> camera_uses(rig->cameras.size(), 0);
  std::vector<std::size_t> marker_points(n_markers, 0);
  std::size_t cameras_used = 0;
  std::size_t too_few = 0;
  std::size_t degenerate = 0;
  std::vector<std::vector<mocap::Observation>> by_marker(n_markers);
  // A reconstructed point: into the TRC and the statistics; `camera_of(k)` names the rig camera
  // of its k-th kept observation.
  const auto record = [&](std::size_t f, std::size_t m, const mocap::TriangulatedPoint& point,
                          auto camera_of) {
    math::Vec3 x = point.point_in_world;
    if (o.y_up)
      x = math::Vec3(x.y(), x.z(), x.x());  // Z-up world → OpenSim's Y-up (Pose2Sim's mapping)
    trc.positions[f * n_markers + m] = x;
    ++marker_points[m];
    cameras_used += point.used.size();
    for (std::size_t k = 0; k < point.used.size(); ++k) {
      const auto camera = static_cast<std::size_t>(camera_of(k));
      camera_error_sum[camera] += point.reprojection_px[k];
      ++camera_uses[camera];
    }
    errors.push_back(point.mean_reprojection_px);
  };
  for (std::size_t f = 0; f < n_frames; ++f) {
    trc.frame_numbers.push_back(static_cast<int>(f) + 1);
    trc.times.push_back(static_cast<double>(f) / fps);
    if (!unlabelled.empty()) {
      const auto& points = unlabelled[f];
      for (std::size_t m = 0; m < points.size(); ++m)
        record(f, m, points[m].point, [&](std::size_t k) { return points[m].point.used[k]; });
      continue;
    }
    for (auto& v : by_marker) v.clear();
    for (const mocap::Observation& p : obs->frames[f])
      if (p.weight >= o.min_confidence) by_marker[static_cast<std::size_t>(p.marker)].push_back(p);
    for (std::size_t m = 0; m < n_markers; ++m) {
      const std::vector<mocap::Observation>& views = by_marker[m];
      if (views.size() < static_cast<std::size_t>(o.min_cameras)) {
        ++too_few;
        continue;
      }
      const mocap::TriangulatedPoint point = mocap::triangulate(rig->cameras, views, options);
      if (point.status != mocap::TriangulationStatus::kOk) {
        ++(point.status == mocap::TriangulationStatus::kTooFewCameras ? too_few : degenerate);
        continue;
      }
      record(f, m, point,
             [&](std::size_t k) { return views[static_cast<std::size_t>(point.used[k])].camera; });
    }
  }
  if (auto written = io::write_trc(o.output, trc, {.decimals = 6}); !written)
    return fail(context, who, written.error().to_string());

  nlohmann::ordered_json doc;
  doc["output"] = o.output;
  doc["frames"] = n_frames;
  doc["markers"] = n_markers;
  doc["points"] = errors.size();
  doc["gaps"] = n_frames * n_markers - errors.size();
  doc["gaps_too_few_cameras"] = too_few;
  doc["gaps_degenerate"] = degenerate;
  if (!unlabelled.empty()) {
    doc["unlabelled"] = true;
    doc["ghosts_rejected"] = ghosts;
    doc["unmatched_blobs"] = unmatched;
  }
  double sum = 0.0;
  for (double e : errors) sum += e;
  doc["mean_reprojection_px"] = errors.empty() ? 0.0 : sum / static_cast<double>(errors.size());
  doc["median_reprojection_px"] = median(errors);
  doc["mean_cameras_used"] =
      errors.empty() ? 0.0 : static_cast<double>(cameras_used) / static_cast<double>(errors.size());
  doc["camera_pairing"] = pairing;
  nlohmann::ordered_json per_camera = nlohmann::ordered_json::array();
  for (std::size_t c = 0; c < rig->cameras.size(); ++c) {
    per_camera.push_back(
        {{"name", rig->cameras[c].name},
         {"observations_used", camera_uses[c]},
         {"mean_reprojection_px",
          camera_uses[c] == 0 ? 0.0 : camera_error_sum[c] / static_cast<double>(camera_uses[c])}});
  }
  doc["cameras"] = per_camera;
  nlohmann::ordered_json per_marker = nlohmann::ordered_json::object();
  for (std::size_t m = 0; m < n_markers; ++m) per_marker[obs->markers[m]] = marker_points[m];
  doc["points_per_marker"] = per_marker;
  context.out << doc.dump() << '\n';
  return kExitOk;
}

// ---------------------------------------------------------------- calibrate

struct CalibrateOptions {
  std::string input;
  std::string output;
  bool fix_aspect = false;
  bool fix_principal_point = false;
  bool zero_tangential = false;
  bool fix_k1 = false;
  bool fix_k2 = false;
  bool fix_k3 = false;
  bool estimate_skew = false;
};

mocap::IntrinsicFlags flags_of(const CalibrateOptions& o) {
  return {.fix_aspect_ratio = o.fix_aspect,
          .fix_principal_point = o.fix_principal_point,
          .zero_tangential = o.zero_tangential,
          .fix_k1 = o.fix_k1,
          .fix_k2 = o.fix_k2,
          .fix_k3 = o.fix_k3,
          .estimate_skew = o.estimate_skew};
}

nlohmann::ordered_json camera_json(const mocap::Camera& c, const mocap::IntrinsicSigmas& s) {
  const auto& d = std::get<mocap::BrownConrady>(c.distortion);
  nlohmann::ordered_json j;
  j["name"] = c.name;
  j["intrinsics"] = {{"fx", c.intrinsics.fx},
                     {"fy", c.intrinsics.fy},
                     {"cx", c.intrinsics.cx},
                     {"cy", c.intrinsics.cy},
                     {"skew", c.intrinsics.skew}};
  j["distortion"] = {{"k1", d.k1}, {"k2", d.k2}, {"p1", d.p1}, {"p2", d.p2}, {"k3", d.k3}};
  j["standard_deviations"] = {{"fx", s.fx},     {"fy", s.fy}, {"cx", s.cx}, {"cy", s.cy},
                              {"skew", s.skew}, {"k1", s.k1}, {"k2", s.k2}, {"p1", s.p1},
                              {"p2", s.p2},     {"k3", s.k3}};
  return j;
}

core::Result<void> write_camera(const std::string& output, const mocap::Camera& camera) {
  io::Rig rig;
  rig.cameras = {camera};
  return io::write_rig(output, rig);
}

int run_calibrate_points(const CalibrateOptions& o, const CommandContext& context) {
  const char* who = "kinema mocap calibrate points: ";
  if (auto f = io::rig_format_of(o.output); !f || *f == io::RigFormat::kOpenCvYaml)
    return fail(context, who, "-o must name a .json or .toml camera file");
  auto input = io::read_known_points_json(o.input);
  if (!input) return fail(context, who, input.error().to_string());
  std::vector<mocap::PointCorrespondence> points;
  for (std::size_t i = 0; i < input->world.size(); ++i)
    points.push_back({input->world[i], input->pixels[i]});
  auto cal = mocap::calibrate_from_points(points, input->width, input->height,
                                          {.flags = flags_of(o)}, input->camera);
  if (!cal) return fail(context, who, fmt::format("{}: {}", o.input, cal.error().message));
  if (auto w = write_camera(o.output, cal->camera); !w)
    return fail(context, who, w.error().to_string());
  nlohmann::ordered_json doc;
  doc["output"] = o.output;
  doc["points"] = points.size();
  doc["rms_px"] = cal->rms_px;
  doc["dlt_rms_px"] = cal->initial_rms_px;
  doc["max_error_px"] =
      cal->error_px.empty() ? 0.0 : *std::max_element(cal->error_px.begin(), cal->error_px.end());
  doc["cameras"] =
      nlohmann::ordered_json::array({{{"name", cal->camera.name}, {"rms_px", cal->rms_px}}});
  doc["camera"] = camera_json(cal->camera, cal->sigmas);
  const math::Vec3 centre = mocap::center_in_world(cal->camera);
  doc["camera"]["center_in_world"] = {centre.x(), centre.y(), centre.z()};
  doc["camera"]["sigma_rotation_rad"] = cal->sigma_rotation_rad;
  doc["camera"]["sigma_translation_m"] = cal->sigma_translation_m;
  doc["iterations"] = cal->iterations;
  doc["converged"] = cal->converged;
  context.out << doc.dump() << '\n';
  return kExitOk;
}

int run_calibrate_planar(const CalibrateOptions& o, const CommandContext& context) {
  const char* who = "kinema mocap calibrate planar: ";
  if (auto f = io::rig_format_of(o.output); !f || *f == io::RigFormat::kOpenCvYaml)
    return fail(context, who, "-o must name a .json or .toml camera file");
  auto input = io::read_planar_views_json(o.input);
  if (!input) return fail(context, who, input.error().to_string());
  std::vector<mocap::PlanarView> views;
  for (const auto& v : input->views) views.push_back({input->board, v.pixels});
  auto cal = mocap::calibrate_planar(views, input->width, input->height, {.flags = flags_of(o)},
                                     input->camera);
  if (!cal) return fail(context, who, fmt::format("{}: {}", o.input, cal.error().message));
  if (auto w = write_camera(o.output, cal->camera); !w)
    return fail(context, who, w.error().to_string());
  nlohmann::ordered_json doc;
  doc["output"] = o.output;
  doc["views"] = nlohmann::ordered_json::array();
  for (std::size_t v = 0; v < views.size(); ++v) {
    const math::RigidTransform& t = cal->cam_from_board[v];
    doc["views"].push_back(
        {{"name", input->views[v].name},
         {"rms_px", cal->view_rms_px[v]},
         {"cam_from_board",
          {{"rotation", {t.rotation.w(), t.rotation.x(), t.rotation.y(), t.rotation.z()}},
           {"translation", {t.translation.x(), t.translation.y(), t.translation.z()}}}}});
  }
  doc["rms_px"] = cal->rms_px;
  doc["cameras"] =
      nlohmann::ordered_json::array({{{"name", cal->camera.name}, {"rms_px", cal->rms_px}}});
  doc["camera"] = camera_json(cal->camera, cal->sigmas);
  doc["iterations"] = cal->iterations;
  doc["converged"] = cal->converged;
  context.out << doc.dump() << '\n';
  return kExitOk;
}

struct WandCommandOptions {
  std::string observations;
  std::string wand_lengths;
  std::string lframe;
  std::string output;
  double rig_unit = 1.0;
  bool fixed_intrinsics = false;
};

// Unlabelled observations in rig camera order (cameras matched by name).
core::Result<mocap::TakeObservations> blob_frames(const mocap::TakeObservations& obs,
                                                  const io::Rig& rig, const std::string& file) {
  if (obs.labelled())
    return core::make_error(
        core::ErrorCode::kInvalidArgument,
        fmt::format("{}: wand observations are unlabelled blobs (leave \"markers\" out)", file));
  return mocap::to_rig_order(obs, rig.cameras, {.file = file});
}

int run_calibrate_wand(const WandCommandOptions& o, const CommandContext& context) {
  const char* who = "kinema mocap calibrate wand: ";
  if (auto f = io::rig_format_of(o.output); !f || *f == io::RigFormat::kOpenCvYaml)
    return fail(context, who, "-o must name a .json or .toml rig file");
  mocap::Wand wand;
  {
    const auto comma = o.wand_lengths.find(',');
    char* end = nullptr;
    const std::string a = o.wand_lengths.substr(0, comma);
    const std::string b = comma == std::string::npos ? "" : o.wand_lengths.substr(comma + 1);
    wand.a = std::strtod(a.c_str(), &end);
    const bool a_ok = end != a.c_str() && *end == '\0';
    wand.b = std::strtod(b.c_str(), &end);
    const bool b_ok = end != b.c_str() && *end == '\0';
    if (!a_ok || !b_ok || !(wand.a > 0.0) || !(wand.b > 0.0) || !std::isfinite(wand.a) ||
        !std::isfinite(wand.b))
      return fail(
          context, who,
          fmt::format("--wand-lengths must be A,B: the two marker spacings in metres, got '{}'",
                      o.wand_lengths));
  }
  const std::filesystem::path dir(o.observations);
  std::filesystem::path rig_file;
  for (const char* name : {"cameras.json", "cameras.toml"}) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(dir / name, ec)) rig_file = dir / name;
  }
  if (rig_file.empty())
    return fail(context, who,
                fmt::format("{}: no cameras.json or cameras.toml (the cameras' names, image sizes "
                            "and nominal intrinsics)",
                            dir.string()));
  auto rig = io::read_rig(rig_file, {.length_unit_m = o.rig_unit});
  if (!rig) return fail(context, who, rig.error().to_string());
  auto obs = io::read_observations_json(dir / "wand.json");
  if (!obs) return fail(context, who, obs.error().to_string());
  auto frames = blob_frames(*obs, *rig, (dir / "wand.json").string());
  if (!frames) return fail(context, who, frames.error().to_string());

  mocap::LFrame lframe;
  std::vector<mocap::ObservationFrame> lframe_frames;
  if (!o.lframe.empty()) {
    auto l = io::read_lframe_json(o.lframe);
    if (!l) return fail(context, who, l.error().to_string());
    lframe.markers_in_world = l->markers_in_world;
    auto lobs = io::read_observations_json(l->observations);
    if (!lobs) return fail(context, who, lobs.error().to_string());
    auto lf = blob_frames(*lobs, *rig, l->observations.string());
    if (!lf) return fail(context, who, lf.error().to_string());
    lframe_frames = std::move(lf->frames);
  }
  mocap::WandOptions options;
  options.refine_intrinsics = !o.fixed_intrinsics;
  auto cal =
      mocap::calibrate_wand(rig->cameras, frames->frames, wand, options, lframe, lframe_frames);
  if (!cal) return fail(context, who, cal.error().to_string());
  io::Rig out;
  out.cameras = cal->cameras;
  if (auto w = io::write_rig(o.output, out); !w) return fail(context, who, w.error().to_string());
  nlohmann::ordered_json doc;
  doc["output"] = o.output;
  doc["frames"] = frames->frame_count();
  doc["frames_used"] = cal->frames_used;
  doc["rms_px"] = cal->rms_px;
  doc["cameras"] = nlohmann::ordered_json::array();
  for (std::size_t c = 0; c < cal->cameras.size(); ++c) {
    const math::Vec3 centre = mocap::center_in_world(cal->cameras[c]);
    doc["cameras"].push_back({{"name", cal->cameras[c].name},
                              {"rms_px", cal->per_camera[c].rms_px},
                              {"frames", cal->per_camera[c].frames},
                              {"fx", cal->cameras[c].intrinsics.fx},
                              {"center_in_world", {centre.x(), centre.y(), centre.z()}}});
  }
  doc["wand_length_error_mm"] = {{"mean", cal->wand_length_mean_error_m * 1000.0},
                                 {"rms", cal->wand_length_rms_error_m * 1000.0}};
  doc["lframe"] = {{"applied", cal->lframe_applied}, {"rms_mm", cal->lframe_rms_m * 1000.0}};
  doc["world"] =
      cal->lframe_applied ? "the L-frame's" : fmt::format("camera '{}'", cal->cameras[0].name);
  doc["iterations"] = cal->iterations;
  doc["converged"] = cal->converged;
  context.out << doc.dump() << '\n';
  return kExitOk;
}

void add_intrinsic_flags(CLI::App* c, CalibrateOptions& o) {
  c->add_flag("--fix-aspect", o.fix_aspect, "Hold fx / fy at 1 (OpenCV's CALIB_FIX_ASPECT_RATIO)");
  c->add_flag("--fix-principal-point", o.fix_principal_point, "Hold (cx, cy) at the image centre");
  c->add_flag("--zero-tangential", o.zero_tangential, "p1 = p2 = 0");
  c->add_flag("--fix-k1", o.fix_k1, "k1 = 0");
  c->add_flag("--fix-k2", o.fix_k2, "k2 = 0");
  c->add_flag("--fix-k3", o.fix_k3, "k3 = 0");
  c->add_flag("--estimate-skew", o.estimate_skew, "Estimate the skew too (0 otherwise, as OpenCV)");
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

  CLI::App* cal = group->add_subcommand(
      "calibrate", "Calibrate cameras: from known 3-D points, a planar board, or a wand");
  cal->require_subcommand(1);
  auto pts = std::make_shared<CalibrateOptions>();
  CLI::App* p = cal->add_subcommand("points",
                                    "One camera from known 3-D points: normalised DLT, RQ, "
                                    "Levenberg–Marquardt with distortion; prints a JSON summary");
  p->add_option("--correspondences", pts->input,
                "JSON: width, height, points [{world, pixel}] (docs/mocap.md)")
      ->required();
  p->add_option("-o,--output", pts->output, "Camera file: .json or .toml")->required();
  add_intrinsic_flags(p, *pts);
  p->callback([pts, context, &action] {
    action = [pts, context] { return run_calibrate_points(*pts, context); };
  });
  auto planar = std::make_shared<CalibrateOptions>();
  CLI::App* z = cal->add_subcommand("planar",
                                    "One camera from views of a planar board (Zhang; OpenCV's "
                                    "calibrateCamera); prints a JSON summary");
  z->add_option("--views", planar->input,
                "JSON: width, height, board, views [{name, pixels}] (docs/mocap.md)")
      ->required();
  z->add_option("-o,--output", planar->output, "Camera file: .json or .toml")->required();
  add_intrinsic_flags(z, *planar);
  z->callback([planar, context, &action] {
    action = [planar, context] { return run_calibrate_planar(*planar, context); };
  });
  auto wo = std::make_shared<WandCommandOptions>();
  CLI::App* w = cal->add_subcommand("wand",
                                    "A whole rig from a waved 3-marker wand (and an L-frame for "
                                    "the world frame); prints a JSON summary");
  w->add_option("--observations", wo->observations,
                "Directory with cameras.json|.toml (names, sizes, nominal intrinsics) and "
                "wand.json (unlabelled blobs)")
      ->required();
  w->add_option("--wand-lengths", wo->wand_lengths,
                "A,B: the wand's marker spacings |AB|,|BC| in metres (unequal)")
      ->required();
  w->add_option("--lframe", wo->lframe,
                "L-frame JSON: markers_in_world and its observation file (docs/mocap.md)");
  w->add_option("--rig-unit", wo->rig_unit, "Metres per translation unit of a TOML cameras file")
      ->default_val(1.0);
  w->add_flag("--fixed-intrinsics", wo->fixed_intrinsics,
              "Keep the cameras' intrinsics; adjust poses only");
  w->add_option("-o,--output", wo->output, "Rig file: .json or .toml")->required();
  w->callback([wo, context, &action] {
    action = [wo, context] { return run_calibrate_wand(*wo, context); };
  });

  add_studio_commands(*group, context, action);
}

}  // namespace kinema::cli::detail
