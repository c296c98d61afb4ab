// `kinema mocap simulate | detect | reconstruct`: the virtual capture studio, marker detection in
// camera frames, and the whole optical pipeline on a take (docs/cli.md, docs/mocap.md).
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "rot_commands.hpp"
#include "studio_pipeline.hpp"

#include "kinema/cli/app.hpp"
#include "kinema/core/file.hpp"
#include "kinema/io/bvh.hpp"
#include "kinema/io/calibration_input.hpp"
#include "kinema/io/gltf.hpp"
#include "kinema/io/image.hpp"
#include "kinema/io/marker_set_json.hpp"
#include "kinema/io/observations.hpp"
#include "kinema/io/rig.hpp"
#include "kinema/io/take.hpp"
#include "kinema/io/trc.hpp"
#include "kinema/math/axis_angle.hpp"
#include "kinema/mocap/calibrate/wand.hpp"
#include "kinema/mocap/detect/detect.hpp"
#include "kinema/mocap/studio/marker_set.hpp"
#include "kinema/mocap/studio/rig_layout.hpp"
#include "kinema/mocap/studio/simulate.hpp"
#include "kinema/mocap/triangulate/correspondence.hpp"
#include "kinema/skeleton/motion.hpp"

namespace kinema::cli::detail {
namespace {

namespace fs = std::filesystem;
using math::Vec2;
using math::Vec3;

int fail(const CommandContext& context, const char* who, const std::string& message) {
  context.err << who << message << '\n';
  return kExitUsage;
}

// ---------------------------------------------------------------- simulate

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
  std::string output;
};

core::Result<std::pair<int, int>> parse_resolution(const std::string& text) {
  const auto x = text.find('x');
  const auto bad = [&] {
    return core::make_error(
        core::ErrorCode::kInvalidArgument,
        fmt::format("--resolution must be WIDTHxHEIGHT in pixels (e.g. 1280x1024), not '{}'",
                    text));
  };
  if (x == std::string::npos) return bad();
  const std::string w = text.substr(0, x);
  const std::string h = text.substr(x + 1);
  char* end = nullptr;
  const long width = std::strtol(w.c_str(), &end, 10);
  if (w.empty() || *end != '\0') return bad();
  const long height = std::strtol(h.c_str(), &end, 10);
  if (h.empty() || *end != '\0') return bad();
  if (width < 64 || height < 64 || width > io::kMaxImageSide || height > io::kMaxImageSide)
    return bad();
  return std::pair<int, int>(static_cast<int>(width), static_cast<int>(height));
}

// "A:B" → frames [A, B) of the motion (B may be left out: to the end).
core::Result<std::pair<std::size_t, std::size_t>> parse_frames(const std::string& text,
                                                               std::size_t count) {
  if (text.empty()) return std::pair<std::size_t, std::size_t>(0, count);
  const auto colon = text.find(':');
  const auto bad = [&] {
    return core::make_error(
        core::ErrorCode::kInvalidArgument,
        fmt::format("--frames must be A:B, frames A (included) to B (excluded) of the {} in the "
                    "motion, not '{}'",
                    count, text));
  };
  if (colon == std::string::npos) return bad();
  const std::string a = text.substr(0, colon);
  const std::string b = text.substr(colon + 1);
  char* end = nullptr;
  const long first = a.empty() ? 0 : std::strtol(a.c_str(), &end, 10);
  if (!a.empty() && *end != '\0') return bad();
  const long last = b.empty() ? static_cast<long>(count) : std::strtol(b.c_str(), &end, 10);
  if (!b.empty() && *end != '\0') return bad();
  if (first < 0 || last <= first || static_cast<std::size_t>(last) > count) return bad();
  return std::pair<std::size_t, std::size_t>(static_cast<std::size_t>(first),
                                             static_cast<std::size_t>(last));
}

// kinema's camera convention for glTF (+z forward, +y up) from OpenCV's (+z forward, +y down).
math::RigidTransform gltf_world_from_camera(const mocap::Camera& c) {
  const math::RigidTransform world_from_cv = c.cam_from_world.inverse();
  return world_from_cv * math::RigidTransform{math::Quat(0.0, 0.0, 0.0, 1.0), Vec3::Zero()};
}

int run_simulate(const SimulateCommandOptions& o, const CommandContext& context) {
  const char* who = "kinema mocap simulate: ";
  auto resolution = parse_resolution(o.resolution);
  if (!resolution) return fail(context, who, resolution.error().message);
  if (!(o.noise >= 0.0) || !std::isfinite(o.noise))
    return fail(context, who, "--noise must be a finite number of pixels ≥ 0");
  if (!(o.fps >= 0.0) || !std::isfinite(o.fps))
    return fail(context, who, "--fps must be a positive number");
  if (!(o.scale >= 0.0) || !std::isfinite(o.scale))
    return fail(context, who, "--scale must be a positive number of metres per unit");
  if (o.wand_frames < 50 || o.lframe_frames < 1 || o.reflections < 0)
    return fail(context, who,
                "--wand-frames must be at least 50, --lframe-frames at least 1, --reflections ≥ 0");
  std::error_code ec;
  auto set = fs::is_regular_file(o.markers, ec) ? io::read_marker_set_json(o.markers)
                                                : mocap::builtin_marker_set(o.markers);
  if (!set) return fail(context, who, set.error().to_string());
  if (o.marker_diameter > 0.0) set->diameter_m = o.marker_diameter;
  if (!(o.marker_diameter >= 0.0 && o.marker_diameter < 1.0) ||
      !(o.skin_jitter >= 0.0 && o.skin_jitter < 0.1))
    return fail(context, who, "--marker-diameter must be 0 … 1 m and --skin-jitter 0 … 0.1 m");

  auto file_motion = io::read_bvh(o.motion);
  if (!file_motion) return fail(context, who, file_motion.error().to_string());
  auto range = parse_frames(o.frames, file_motion->frame_count);
  if (!range) return fail(context, who, range.error().message);
  skeleton::Motion motion = std::move(*file_motion);
  {
    const std::size_t n = motion.skeleton.position_count();
    std::vector<double> kept(
        motion.positions.begin() + static_cast<std::ptrdiff_t>(range->first * n),
        motion.positions.begin() + static_cast<std::ptrdiff_t>(range->second * n));
    motion.positions = std::move(kept);
    motion.frame_count = range->second - range->first;
  }
  if (o.fps > 0.0) {
    auto resampled = skeleton::resample(motion, o.fps);
    if (!resampled) return fail(context, who, fmt::format("--fps: {}", resampled.error().message));
    motion = std::move(*resampled);
  }
  auto staged = mocap::stage_motion(motion, {.length_scale = o.scale});
  if (!staged) return fail(context, who, fmt::format("{}: {}", o.motion, staged.error().message));

  mocap::CameraSpec spec;
  spec.width = resolution->first;
  spec.height = resolution->second;
  spec.fps = 1.0 / staged->motion.frame_time;
  core::Result<std::vector<mocap::Camera>> rig =
      core::make_error(core::ErrorCode::kInvalidArgument, "");
  if (fs::is_regular_file(o.rig, ec)) {
    auto file = io::read_rig(o.rig);
    if (!file) return fail(context, who, file.error().to_string());
    rig = file->cameras;
  } else {
    rig = mocap::rig_from_text(o.rig, spec, o.seed);
    if (!rig)
      return fail(context, who, fmt::format("--rig: {} (or name a rig file)", rig.error().message));
  }
  auto placed = mocap::place_markers(*set, staged->motion.skeleton);
  if (!placed) return fail(context, who, fmt::format("{}: {}", o.motion, placed.error().message));
  auto take =
      mocap::simulate_take(staged->motion, *placed, *rig,
                           {.noise_px = o.noise, .skin_jitter_m = o.skin_jitter, .seed = o.seed});
  if (!take) return fail(context, who, take.error().message);

  const fs::path dir(o.output);
  fs::create_directories(dir / "calibration", ec);
  if (ec)
    return fail(
        context, who,
        fmt::format("{}: cannot create the take directory: {}", dir.string(), ec.message()));
  const double fps = 1.0 / take->frame_time;
  const auto write = [&](const core::Result<void>& r) {
    return r ? std::string() : r.error().to_string();
  };
  std::string error;

  // Ground truth: the rig, 3-D markers, joints, projections with visibility.
  mocap::Rig truth_rig;
  truth_rig.cameras = *rig;
  if (error = write(io::write_rig(dir / "cameras.json", truth_rig)); !error.empty())
    return fail(context, who, error);
  mocap::MarkerTrajectories trc =
      mocap::make_trajectories(take->marker_names, take->frame_count, fps);
  trc.positions = take->markers_in_world;
  if (error = write(io::write_trc(dir / "markers.trc", trc, {.decimals = 7})); !error.empty())
    return fail(context, who, error);
  {
    std::string joints =
        fmt::format("{{\n  \"frame_rate\": {},\n  \"joints\": {},\n  \"frames\": [", fps,
                    nlohmann::json(take->joint_names).dump());
    const std::size_t nj = take->joint_names.size();
    for (std::size_t f = 0; f < take->frame_count; ++f) {
      joints += f == 0 ? "\n    [" : ",\n    [";
      for (std::size_t j = 0; j < nj; ++j) {
        const Vec3& p = take->joints_in_world[f * nj + j];
        joints +=
            fmt::format("{}[{:.7f}, {:.7f}, {:.7f}]", j == 0 ? "" : ", ", p.x(), p.y(), p.z());
      }
      joints += "]";
    }
    joints += "\n  ]\n}\n";
    if (error = write(core::write_file_atomic(dir / "joints.json", joints)); !error.empty())
      return fail(context, who, error);
  }
  mocap::TakeObservations projections;
  projections.frame_rate = fps;
  projections.markers = take->marker_names;
  for (const auto& c : *rig) projections.cameras.push_back(c.name);
  std::string visibility = fmt::format(
      "{{\n  \"codes\": \"v visible, o occluded by the body, x outside the image, b behind the "
      "camera\",\n"
      "  \"cameras\": {},\n  \"markers\": {},\n  \"frames\": [",
      nlohmann::json(projections.cameras).dump(), nlohmann::json(take->marker_names).dump());
  // Static reflections each camera sees (lamps, shiny fittings): bright in its images and in its
  // blobs.
  std::mt19937_64 rng(o.seed ^ 0x5EF1EC7ull);
  std::vector<std::vector<mocap::MarkerSpot>> reflections(rig->size());
  for (std::size_t c = 0; c < rig->size(); ++c)
    for (int r = 0; r < o.reflections; ++r) {
      std::uniform_real_distribution<double> ux(20.0, (*rig)[c].width - 21.0),
          uy(20.0, (*rig)[c].height - 21.0), ur(2.0, 4.0);
      reflections[c].push_back({.centre_px = Vec2(ux(rng), uy(rng)), .radius_px = ur(rng)});
    }
  mocap::TakeObservations blob_observations;
  blob_observations.frame_rate = fps;
  blob_observations.cameras = projections.cameras;
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<Vec2> blobs;
  for (std::size_t f = 0; f < take->frame_count; ++f) {
    mocap::ObservationFrame exact;
    mocap::ObservationFrame sent;
    visibility += f == 0 ? "\n    {" : ",\n    {";
    for (std::size_t c = 0; c < rig->size(); ++c) {
      std::string codes;
      blobs.clear();
      for (std::size_t m = 0; m < take->marker_names.size(); ++m) {
        const mocap::MarkerView& v = take->view(f, c, m);
        if (v.visibility == mocap::Visibility::kVisible) {
          exact.push_back(
              {.camera = static_cast<int>(c), .pixel = v.pixel, .marker = static_cast<int>(m)});
          blobs.push_back(v.observed);
        }
        codes += "voxb"[static_cast<int>(v.visibility)];
      }
      for (const auto& r : reflections[c])
        blobs.push_back(r.centre_px + o.noise * Vec2(noise(rng), noise(rng)));
      std::shuffle(blobs.begin(), blobs.end(), rng);
      for (const Vec2& b : blobs) sent.push_back({.camera = static_cast<int>(c), .pixel = b});
      visibility += fmt::format("{}\"{}\": \"{}\"", c == 0 ? "" : ", ", (*rig)[c].name, codes);
    }
    visibility += "}";
    projections.frames.push_back(std::move(exact));
    blob_observations.frames.push_back(std::move(sent));
  }
  visibility += "\n  ]\n}\n";
  if (error = write(io::write_observations_json(dir / "projections.json", projections));
      !error.empty())
    return fail(context, who, error);
  if (error = write(core::write_file_atomic(dir / "visibility.json", visibility)); !error.empty())
    return fail(context, who, error);
  if (error = write(io::write_observations_json(dir / "blobs.json", blob_observations));
      !error.empty())
    return fail(context, who, error);

  // Calibration takes: nominal intrinsics (a lens data sheet), a wand waved, an L-frame on the
  // floor.
  mocap::Rig nominal;
  for (const auto& c : *rig) {
    mocap::CameraSpec s = spec;
    s.width = c.width;
    s.height = c.height;
    mocap::Camera n = mocap::nominal_camera(s);
    if (fs::is_regular_file(o.rig, ec))
      n.intrinsics = {.fx = c.intrinsics.fx,
                      .fy = c.intrinsics.fy,
                      .cx = 0.5 * (c.width - 1),
                      .cy = 0.5 * (c.height - 1)};
    n.name = c.name;
    nominal.cameras.push_back(n);
  }
  constexpr double kWandA = 0.12;
  constexpr double kWandB = 0.24;
  mocap::WandTake wand = mocap::film_wand(*rig, kWandA, kWandB, Vec3(0.0, 0.0, 1.0),
                                          Vec3(1.6, 1.6, 0.8), o.wand_frames, o.noise, o.seed + 1);
  wand.observations.frame_rate = fps;
  const std::vector<Vec3> lframe = mocap::default_lframe();
  auto lframe_blobs = mocap::film_static(*rig, lframe, o.lframe_frames, o.noise, o.seed + 2);
  lframe_blobs.frame_rate = fps;
  if (error = write(io::write_rig(dir / "calibration/cameras.json", nominal)); !error.empty())
    return fail(context, who, error);
  if (error = write(io::write_observations_json(dir / "calibration/wand.json", wand.observations));
      !error.empty())
    return fail(context, who, error);
  if (error = write(
          io::write_observations_json(dir / "calibration/lframe_observations.json", lframe_blobs));
      !error.empty())
    return fail(context, who, error);
  {
    nlohmann::ordered_json l;
    l["markers_in_world"] = nlohmann::ordered_json::array();
    for (const Vec3& p : lframe) l["markers_in_world"].push_back({p.x(), p.y(), p.z()});
    l["observations"] = "lframe_observations.json";
    if (error = write(core::write_file_atomic(dir / "calibration/lframe.json", l.dump(2) + "\n"));
        !error.empty())
      return fail(context, who, error);
  }

  // The scene for a viewer: the figure and the rig's cameras (glTF, Y-up).
  io::GltfWriteOptions gltf{.binary = true, .up = io::GltfSourceUp::kZ};
  const double duration = std::max(take->frame_time, staged->motion.duration());
  for (const auto& c : *rig) {
    io::GltfCamera g;
    g.name = c.name;
    g.yfov = 2.0 * std::atan(0.5 * c.height / c.intrinsics.fy);
    g.aspect_ratio = static_cast<double>(c.width) / c.height;
    g.times = {0.0, duration};
    g.world_from_camera = {gltf_world_from_camera(c), gltf_world_from_camera(c)};
    gltf.cameras.push_back(g);
  }
  if (error = write(io::write_gltf(dir / "scene.glb", staged->motion, gltf)); !error.empty())
    return fail(context, who, error);

  // Images: every camera's frames, rendered and written on all threads.
  std::size_t image_count = 0;
  if (o.images) {
    const int threads = thread_count(o.threads);
    std::atomic<int> done{0};
    std::mutex lock;
    std::string first_error;
    const int total = static_cast<int>(take->frame_count * rig->size());
    for (const auto& c : *rig) {
      fs::create_directories(dir / "images" / c.name, ec);
      fs::create_directories(dir / "background" / c.name, ec);
    }
    // The empty volume first, as a studio records it before the subject walks in: the background
    // detection subtracts.
    constexpr int kEmptyFrames = 10;
    parallel_for(static_cast<int>(rig->size()) * kEmptyFrames, threads, [&](int i) {
      const std::size_t c = static_cast<std::size_t>(i) % rig->size();
      core::Image8 image((*rig)[c].width, (*rig)[c].height);
      mocap::RenderOptions render;
      render.reflections = reflections[c];
      mocap::render_markers({}, render, o.seed * 7919u + static_cast<std::uint64_t>(i), image);
      auto w =
          io::write_png(dir / "background" / (*rig)[c].name /
                            fmt::format("{:06d}.png", static_cast<std::size_t>(i) / rig->size()),
                        image.view(), {.compression_level = 1});
      std::lock_guard<std::mutex> guard(lock);
      if (!w && first_error.empty()) first_error = w.error().to_string();
    });
    const auto start = std::chrono::steady_clock::now();
    parallel_for(total, threads, [&](int i) {
      const std::size_t c = static_cast<std::size_t>(i) % rig->size();
      const std::size_t f = static_cast<std::size_t>(i) / rig->size();
      core::Image8 image;
      mocap::RenderOptions render;
      render.reflections = reflections[c];
      mocap::render_take_frame(*take, f, c, spec.exposure_s, render, o.seed, image);
      auto w = io::write_png(dir / "images" / (*rig)[c].name / fmt::format("{:06d}.png", f),
                             image.view(), {.compression_level = 1});
      const int n = ++done;
      std::lock_guard<std::mutex> guard(lock);
      if (!w && first_error.empty()) first_error = w.error().to_string();
      if (n % std::max(1, total / 10) == 0 || n == total)
        context.err << fmt::format(
            "kinema mocap simulate: images {}/{} ({:.0f} s)\n", n, total,
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    });
    if (!first_error.empty()) return fail(context, who, first_error);
    image_count = static_cast<std::size_t>(total);
  }

  io::TakeManifest manifest;
  manifest.motion = fs::path(o.motion).filename().string();
  manifest.frame_rate = fps;
  manifest.frames = static_cast<int>(take->frame_count);
  manifest.first_frame = static_cast<int>(range->first);
  manifest.marker_set = set->name;
  manifest.marker_diameter_m = set->diameter_m;
  manifest.noise_px = o.noise;
  manifest.seed = o.seed;
  manifest.images = o.images;
  manifest.cameras = projections.cameras;
  manifest.wand_a = kWandA;
  manifest.wand_b = kWandB;
  manifest.lframe = lframe;
  if (error = write(io::write_take_manifest(dir / "take.json", manifest)); !error.empty())
    return fail(context, who, error);

  std::size_t visible = 0, occluded = 0, outside = 0;
  for (const auto& v : take->views) {
    visible += v.visibility == mocap::Visibility::kVisible;
    occluded += v.visibility == mocap::Visibility::kOccluded;
    outside +=
        v.visibility == mocap::Visibility::kOutside || v.visibility == mocap::Visibility::kBehind;
  }
  nlohmann::ordered_json doc;
  doc["output"] = o.output;
  doc["frames"] = take->frame_count;
  doc["frame_rate"] = fps;
  doc["cameras"] = rig->size();
  doc["markers"] = take->marker_names.size();
  doc["marker_set"] = set->name;
  doc["length_scale"] = staged->length_scale;
  doc["views"] = {{"visible", visible}, {"occluded", occluded}, {"outside", outside}};
  doc["images"] = image_count;
  doc["wand_frames"] = o.wand_frames;
  doc["lframe_frames"] = o.lframe_frames;
  doc["files"] = {"take.json",   "cameras.json",     "markers.trc",
                  "joints.json", "projections.json", "visibility.json",
                  "blobs.json",  "calibration/",     "scene.glb"};
  if (o.images) {
    doc["files"].push_back("images/");
    doc["files"].push_back("background/");
  }
  context.out << doc.dump() << '\n';
  return kExitOk;
}

// ---------------------------------------------------------------- detect

struct DetectCommandOptions {
  std::string images;
  std::string background = "median";
  std::string empty_volume;
  int threshold = 40;
  int min_area = 3;
  int threads = 0;
  bool split_merged = false;
  std::string output;
};

int run_detect(const DetectCommandOptions& o, const CommandContext& context) {
  const char* who = "kinema mocap detect: ";
  auto mode = background_mode(o.background);
  if (!mode) return fail(context, who, mode.error().message);
  if (o.threshold < 1 || o.threshold > 254)
    return fail(context, who, "--threshold must be 1 … 254 grey levels");
  if (o.min_area < 1) return fail(context, who, "--min-area must be at least 1 pixel");
  mocap::DetectOptions options{
      .threshold = o.threshold, .min_area_px = o.min_area, .split_merged = o.split_merged};
  auto result = detect_image_directory(o.images, *mode, options, thread_count(o.threads),
                                       context.err, o.empty_volume);
  if (!result) return fail(context, who, result.error().to_string());
  if (auto w = io::write_observations_json(o.output, result->observations); !w)
    return fail(context, who, w.error().to_string());
  nlohmann::ordered_json doc;
  doc["output"] = o.output;
  doc["cameras"] = result->observations.cameras.size();
  doc["frames"] = result->observations.frame_count();
  doc["detections"] = result->detections;
  doc["merged"] = result->merged;
  doc["mean_per_image"] = result->images == 0 ? 0.0
                                              : static_cast<double>(result->detections) /
                                                    static_cast<double>(result->images);
  doc["detect_us_per_image"] =
      result->detect_seconds * 1e6 / static_cast<double>(std::max<std::size_t>(1, result->images));
  doc["background"] = o.background;
  context.out << doc.dump() << '\n';
  return kExitOk;
}

}  // namespace

void add_studio_commands(CLI::App& mocap, const CommandContext& context,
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
  s->add_option("-o,--output", so->output, "Take directory to write")->required();
  s->callback(
      [so, context, &action] { action = [so, context] { return run_simulate(*so, context); }; });

  auto d = std::make_shared<DetectCommandOptions>();
  CLI::App* dc = mocap.add_subcommand(
      "detect",
      "Detect markers in camera frames (DIR/<camera>/*.png): background subtraction, threshold, "
      "connected "
      "components, subpixel centroids; writes unlabelled observation JSON, prints a JSON summary");
  dc->add_option("images", d->images, "Directory with one sub-directory of PNG frames per camera")
      ->required();
  dc->add_option("--background", d->background,
                 "median (of 25 frames), running, or none (absolute threshold)")
      ->default_val("median");
  dc->add_option(
      "--empty-volume", d->empty_volume,
      "Directory of frames of the empty volume (DIR/<camera>/*.png) for the median background");
  dc->add_option("--threshold", d->threshold,
                 "Grey levels above the background (absolute with none)")
      ->default_val(40);
  dc->add_option("--min-area", d->min_area, "Smallest blob, pixels")->default_val(3);
  dc->add_option("--threads", d->threads, "Threads (0: all)")->default_val(0);
  dc->add_flag("--split-merged", d->split_merged,
               "Split blobs of two touching markers by a two-centre fit");
  dc->add_option("-o,--output", d->output,
                 "Detections: observation JSON (confidence = blob roundness)")
      ->required();
  dc->callback(
      [d, context, &action] { action = [d, context] { return run_detect(*d, context); }; });

  add_reconstruct_command(mocap, context, action);
}

}  // namespace kinema::cli::detail
