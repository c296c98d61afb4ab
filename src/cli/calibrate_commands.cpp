// `kinema mocap calibrate points | planar | wand`: one camera from known 3-D points or a planar
// board, or a whole rig from a wand take (docs/cli.md); the work is mocap/calibrate's.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command_support.hpp"
#include "mocap_commands.hpp"

#include "kinema/cli/app.hpp"
#include "kinema/io/calibration_input.hpp"
#include "kinema/io/observations.hpp"
#include "kinema/io/rig.hpp"
#include "kinema/mocap/calibrate/calibrate.hpp"
#include "kinema/mocap/calibrate/wand.hpp"

namespace kinema::cli::detail {
namespace {

namespace fs = std::filesystem;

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
  mocap::Rig rig;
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

nlohmann::ordered_json wand_summary(const WandCommandOptions& o, const mocap::WandCalibration& cal,
                                    std::size_t frames) {
  nlohmann::ordered_json doc;
  doc["output"] = o.output;
  doc["frames"] = frames;
  doc["frames_used"] = cal.frames_used;
  doc["rms_px"] = cal.rms_px;
  doc["cameras"] = nlohmann::ordered_json::array();
  for (std::size_t c = 0; c < cal.cameras.size(); ++c) {
    const math::Vec3 centre = mocap::center_in_world(cal.cameras[c]);
    doc["cameras"].push_back({{"name", cal.cameras[c].name},
                              {"rms_px", cal.per_camera[c].rms_px},
                              {"frames", cal.per_camera[c].frames},
                              {"fx", cal.cameras[c].intrinsics.fx},
                              {"center_in_world", {centre.x(), centre.y(), centre.z()}}});
  }
  doc["wand_length_error_mm"] = {{"mean", cal.wand_length_mean_error_m * 1000.0},
                                 {"rms", cal.wand_length_rms_error_m * 1000.0}};
  doc["lframe"] = {{"applied", cal.lframe_applied}, {"rms_mm", cal.lframe_rms_m * 1000.0}};
  doc["world"] =
      cal.lframe_applied ? "the L-frame's" : fmt::format("camera '{}'", cal.cameras[0].name);
  doc["iterations"] = cal.iterations;
  doc["converged"] = cal.converged;
  return doc;
}

int run_calibrate_wand(const WandCommandOptions& o, const CommandContext& context) {
  const char* who = "kinema mocap calibrate wand: ";
  if (auto f = io::rig_format_of(o.output); !f || *f == io::RigFormat::kOpenCvYaml)
    return fail(context, who, "-o must name a .json or .toml rig file");
  const char* usage = "--wand-lengths must be A,B: the two marker spacings in metres";
  const auto lengths = parse_numbers(o.wand_lengths, 2, usage);
  if (!lengths || !((*lengths)[0] > 0.0) || !((*lengths)[1] > 0.0))
    return fail(context, who, fmt::format("{}, got '{}'", usage, o.wand_lengths));
  const mocap::Wand wand{.a = (*lengths)[0], .b = (*lengths)[1]};
  const io::RigReadOptions rig_options{.length_unit_m = o.rig_unit};
  if (auto valid = rig_options.validate(); !valid) return fail(context, who, valid.error());
  const fs::path dir(o.observations);
  fs::path rig_file;
  for (const char* name : {"cameras.json", "cameras.toml"}) {
    std::error_code ec;
    if (fs::is_regular_file(dir / name, ec)) rig_file = dir / name;
  }
  if (rig_file.empty())
    return fail(context, who,
                fmt::format("{}: no cameras.json or cameras.toml (the cameras' names, image sizes "
                            "and nominal intrinsics)",
                            dir.string()));
  auto rig = io::read_rig(rig_file, rig_options);
  if (!rig) return fail(context, who, rig.error());
  auto frames = io::read_blobs_json(dir / "wand.json", rig->cameras);
  if (!frames) return fail(context, who, frames.error());
  mocap::LFrame lframe;
  std::vector<mocap::ObservationFrame> lframe_frames;
  if (!o.lframe.empty()) {
    auto l = io::read_lframe_json(o.lframe);
    if (!l) return fail(context, who, l.error());
    lframe.markers_in_world = l->markers_in_world;
    auto blobs = io::read_blobs_json(l->observations, rig->cameras);
    if (!blobs) return fail(context, who, blobs.error());
    lframe_frames = std::move(blobs->frames);
  }
  mocap::WandOptions options;
  options.refine_intrinsics = !o.fixed_intrinsics;
  auto cal =
      mocap::calibrate_wand(rig->cameras, frames->frames, wand, options, lframe, lframe_frames);
  if (!cal) return fail(context, who, cal.error());
  if (auto w = io::write_rig(o.output, {cal->cameras}); !w) return fail(context, who, w.error());
  context.out << wand_summary(o, *cal, frames->frame_count()).dump() << '\n';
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

void add_calibrate_commands(CLI::App& mocap, const CommandContext& context,
                            std::function<int()>& action) {
  CLI::App* cal = mocap.add_subcommand(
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
}

}  // namespace kinema::cli::detail
