// `kinema mocap simulate`: films a BVH motion in the virtual studio and writes the take directory
// (docs/cli.md, docs/mocap.md). The session is mocap::simulate_capture (mocap/pipeline); the
// directory is io::write_take's.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command_support.hpp"
#include "mocap_commands.hpp"

#include "kinema/cli/app.hpp"
#include "kinema/io/bvh.hpp"
#include "kinema/io/humanoid_roles_json.hpp"
#include "kinema/io/image.hpp"
#include "kinema/io/marker_set_json.hpp"
#include "kinema/io/rig.hpp"
#include "kinema/io/take.hpp"
#include "kinema/mocap/pipeline/simulate_capture.hpp"
#include "kinema/mocap/studio/rig_layout.hpp"
#include "kinema/skeleton/marker_set.hpp"

namespace kinema::cli::detail {
namespace {

namespace fs = std::filesystem;

struct SimulateCommandOptions {
  std::string motion;
  std::string rig = "ring:8";
  std::string markers = "full";
  std::string resolution = "1280x1024";
  double fps = 0.0;
  double noise = 0.2;
  bool images = false;
  std::string frames;
  std::uint64_t seed = 1;
  double scale = 0.0;
  int wand_frames = 600;
  int lframe_frames = 200;
  int reflections = 2;
  double marker_diameter = 0.0;
  double skin_jitter = 0.002;
  int threads = 0;
  std::string roles;
  std::string positions = "add";
  std::string output;
};

bool is_file(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

// The motion's chosen frames, resampled, staged (metres, Z up, centred); `first` receives the
// first frame filmed.
core::Result<mocap::StagedMotion> load_motion(const SimulateCommandOptions& o, std::size_t& first) {
  auto mode = io::parse_bvh_position_channels(o.positions);
  if (!mode) return core::invalid_argument("--positions: " + mode.error().message);
  auto file = io::read_bvh(o.motion, {.position_channels = *mode});
  if (!file) return file.error();
  auto range = parse_frame_range(o.frames, file->frame_count, "--frames");
  if (!range) return range.error();
  first = range->first;
  auto motion = mocap::select_frames(*file, range->first, range->second);
  if (!motion) return motion.error();
  if (o.fps > 0.0) {
    auto resampled = skeleton::resample(*motion, o.fps);
    if (!resampled) return core::invalid_argument("--fps: " + resampled.error().message);
    motion = std::move(*resampled);
  }
  auto staged = mocap::stage_motion(*motion, {.length_scale = o.scale});
  if (!staged) return core::invalid_argument(o.motion + ": " + staged.error().message);
  return staged;
}

// A rig file, or a layout spelled on the command line.
core::Result<std::vector<mocap::Camera>> load_rig(const SimulateCommandOptions& o,
                                                  const mocap::CameraSpec& spec) {
  if (is_file(o.rig)) {
    auto file = io::read_rig(o.rig);
    if (!file) return file.error();
    return file->cameras;
  }
  auto rig = mocap::rig_from_text(o.rig, spec, o.seed);
  if (!rig)
    return core::invalid_argument(
        fmt::format("--rig: {} (or name a rig file)", rig.error().message));
  return rig;
}

nlohmann::ordered_json summary(const SimulateCommandOptions& o, const mocap::SimulatedCapture& sim,
                               const std::string& marker_set, double length_scale) {
  const mocap::Take& take = sim.filmed;
  std::size_t visible = 0, occluded = 0, outside = 0;
  for (const auto& v : take.views) {
    visible += v.visibility == mocap::Visibility::kVisible;
    occluded += v.visibility == mocap::Visibility::kOccluded;
    outside +=
        v.visibility == mocap::Visibility::kOutside || v.visibility == mocap::Visibility::kBehind;
  }
  nlohmann::ordered_json doc;
  doc["output"] = o.output;
  doc["frames"] = take.frame_count;
  doc["frame_rate"] = sim.capture.frame_rate;
  doc["cameras"] = take.cameras.size();
  doc["markers"] = take.marker_names.size();
  doc["marker_set"] = marker_set;
  doc["length_scale"] = length_scale;
  doc["views"] = {{"visible", visible}, {"occluded", occluded}, {"outside", outside}};
  doc["images"] = o.images ? take.frame_count * take.cameras.size() : 0;
  doc["wand_frames"] = o.wand_frames;
  doc["lframe_frames"] = o.lframe_frames;
  doc["files"] = {"take.json",   "cameras.json",     "markers.trc",
                  "joints.json", "projections.json", "visibility.json",
                  "blobs.json",  "calibration/",     "scene.glb"};
  if (o.images) {
    doc["files"].push_back("images/");
    doc["files"].push_back("background/");
  }
  return doc;
}

int run_simulate(const SimulateCommandOptions& o, const CommandContext& context) {
  const char* who = "kinema mocap simulate: ";
  auto resolution = parse_resolution(o.resolution, "--resolution", 64, io::kMaxImageSide);
  if (!resolution) return fail(context, who, resolution.error().message);
  if (!(o.fps >= 0.0) || !std::isfinite(o.fps))
    return fail(context, who, "--fps must be a positive number");
  if (!(o.marker_diameter >= 0.0 && o.marker_diameter < 1.0))
    return fail(context, who, "--marker-diameter must be 0 … 1 m");
  mocap::CaptureSimulationOptions options{
      .film = {.noise_px = o.noise, .skin_jitter_m = o.skin_jitter, .seed = o.seed},
      .reflections = o.reflections,
      .wand_frames = o.wand_frames,
      .lframe_frames = o.lframe_frames,
      .lens = {.width = resolution->first, .height = resolution->second},
      .nominal_focal_from_rig = is_file(o.rig)};
  if (auto valid = options.validate(); !valid) return fail(context, who, valid.error());
  if (auto valid = mocap::StageOptions{.length_scale = o.scale}.validate(); !valid)
    return fail(context, who, "--scale: " + valid.error().message);
  auto set = marker_set_of(o.markers);
  if (!set) return fail(context, who, set.error());
  if (o.marker_diameter > 0.0) set->diameter_m = o.marker_diameter;
  std::size_t first = 0;
  auto staged = load_motion(o, first);
  if (!staged) return fail(context, who, staged.error());
  options.lens.fps = 1.0 / staged->motion.frame_time;
  auto rig = load_rig(o, options.lens);
  if (!rig) return fail(context, who, rig.error());
  skeleton::RoleOverrides overrides;
  if (!o.roles.empty()) {
    auto read = io::read_role_overrides_json(o.roles);
    if (!read) return fail(context, who, read.error());
    overrides = std::move(*read);
  }
  auto placed = skeleton::place_markers(*set, staged->motion, overrides);
  if (!placed) return fail(context, who, o.motion + ": " + placed.error().message);
  auto sim = mocap::simulate_capture(staged->motion, *placed, *rig, options);
  if (!sim) return fail(context, who, sim.error().message);

  io::TakeDirectory take{.capture = sim->capture,
                         .truth = sim->truth,
                         .visibility = io::visibility_of(sim->filmed),
                         .scene = staged->motion};
  take.manifest = {.motion = fs::path(o.motion).filename().string(),
                   .first_frame = static_cast<int>(first),
                   .marker_set = set->name,
                   .marker_diameter_m = set->diameter_m,
                   .noise_px = o.noise,
                   .seed = o.seed};
  if (o.images) {
    take.capture.images = mocap::rendered_frames(*sim);
    take.capture.empty_volume = mocap::empty_volume_frames(*sim);
  }
  const auto progress = [&](std::string_view line) { context.err << who << line << '\n'; };
  if (auto w = io::write_take(o.output, take, {.threads = o.threads, .progress = progress}); !w)
    return fail(context, who, w.error());
  context.out << summary(o, *sim, set->name, staged->length_scale).dump() << '\n';
  return kExitOk;
}

}  // namespace

void add_simulate_command(CLI::App& mocap, const CommandContext& context,
                          std::function<int()>& action) {
  auto so = std::make_shared<SimulateCommandOptions>();
  CLI::App* s = mocap.add_subcommand(
      "simulate",
      "Film a BVH motion in a virtual capture studio: rig, markers on the skin, occlusion, 2-D "
      "blobs, images, "
      "calibration takes and the ground truth in TAKE_DIR; prints a JSON summary");
  s->add_option("--motion", so->motion,
                "BVH motion to film (units guessed from the figure's height, or --scale)")
      ->required();
  s->add_option("--rig", so->rig,
                "ring:N, ring:N:RADIUS:HEIGHT, corners:N, or a rig file (.json, .toml, .yml)")
      ->default_val("ring:8");
  s->add_option("--markers", so->markers,
                "Marker set: minimal (14), full (43), plug-in-gait (39), or a marker-set JSON file "
                "(docs/io.md)")
      ->default_val("full");
  s->add_option("--marker-diameter", so->marker_diameter,
                "Marker ball diameter, metres (default: the set's, 0.014)");
  s->add_option("--skin-jitter", so->skin_jitter,
                "RMS soft-tissue motion of the markers on their bones, metres")
      ->default_val(0.002);
  s->add_option("--resolution", so->resolution, "Camera image size WIDTHxHEIGHT")
      ->default_val("1280x1024");
  s->add_option("--fps", so->fps,
                "Film at this rate (the motion is resampled); default: the motion's");
  s->add_option("--noise", so->noise, "Centroid noise of the 2-D blobs, pixels (σ)")
      ->default_val(0.2);
  s->add_flag("--images", so->images,
              "Also render every camera's grey frames (PNG) into TAKE_DIR/images/<camera>/");
  s->add_option("--frames", so->frames,
                "A:B: film the motion's frames A (included) to B (excluded)");
  s->add_option("--seed", so->seed, "Seed of every random choice (same seed, same take)")
      ->default_val(1);
  s->add_option("--scale", so->scale, "Metres per BVH unit (default: guessed)");
  s->add_option("--wand-frames", so->wand_frames, "Frames of the wand calibration take")
      ->default_val(600);
  s->add_option("--lframe-frames", so->lframe_frames, "Frames of the L-frame take")
      ->default_val(200);
  s->add_option("--reflections", so->reflections, "Static reflections per camera")->default_val(2);
  s->add_option("--threads", so->threads, "Threads for rendering (0: all)")->default_val(0);
  s->add_option("--roles", so->roles,
                "Role file (JSON role → joint name) for a skeleton whose roles are not found "
                "(kinema bvh roles)");
  s->add_option("--positions", so->positions,
                "BVH position channels: add (to the OFFSET) or replace (the OFFSET, as in files "
                "with six channels on every joint, e.g. Bandai Namco's)")
      ->default_val("add");
  s->add_option("-o,--output", so->output, "Take directory to write")->required();
  s->callback(
      [so, context, &action] { action = [so, context] { return run_simulate(*so, context); }; });
}

}  // namespace kinema::cli::detail
