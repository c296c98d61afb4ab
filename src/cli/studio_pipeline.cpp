// Detection over camera-frame directories, and `kinema mocap reconstruct`: calibrate from a take's
// wand and L-frame, detect, match and triangulate, and report against the ground truth.
#include "studio_pipeline.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <numeric>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "kinema/cli/app.hpp"
#include "kinema/core/file.hpp"
#include "kinema/io/calibration_input.hpp"
#include "kinema/io/image.hpp"
#include "kinema/io/observations.hpp"
#include "kinema/io/rig.hpp"
#include "kinema/io/take.hpp"
#include "kinema/io/trc.hpp"
#include "kinema/mocap/calibrate/wand.hpp"
#include "kinema/mocap/detect/background.hpp"
#include "kinema/mocap/triangulate/correspondence.hpp"

namespace kinema::cli::detail {
namespace {

namespace fs = std::filesystem;
using core::ErrorCode;
using core::make_error;
using math::Vec2;
using math::Vec3;

core::Result<std::vector<fs::path>> sorted_entries(const fs::path& dir, bool directories,
                                                   std::string_view extension) {
  std::error_code ec;
  std::vector<fs::path> out;
  fs::directory_iterator it(dir, ec);
  if (ec)
    return make_error(ErrorCode::kIo, fmt::format("cannot list the directory: {}", ec.message()),
                      {.file = dir.string()});
  for (const auto& entry : it) {
    if (directories ? entry.is_directory(ec)
                    : (entry.is_regular_file(ec) && entry.path().extension() == extension))
      out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

core::Result<BackgroundMode> background_mode(std::string_view name) {
  if (name == "median") return BackgroundMode::kMedian;
  if (name == "running") return BackgroundMode::kRunning;
  if (name == "none") return BackgroundMode::kNone;
  return make_error(ErrorCode::kInvalidArgument,
                    fmt::format("--background must be median, running or none, not '{}'", name));
}

core::Result<DirectoryDetections> detect_image_directory(const fs::path& dir, BackgroundMode mode,
                                                         const mocap::DetectOptions& options,
                                                         int threads, std::ostream& progress,
                                                         const fs::path& empty_volume) {
  if (auto valid = options.validate(); !valid) return valid.error();
  auto cameras = sorted_entries(dir, true, "");
  if (!cameras) return cameras.error();
  if (cameras->empty())
    return make_error(ErrorCode::kInvalidArgument, "no camera sub-directories of PNG frames",
                      {.file = dir.string()});
  DirectoryDetections out;
  std::vector<std::vector<fs::path>> frames;
  for (const fs::path& c : *cameras) {
    auto files = sorted_entries(c, false, ".png");
    if (!files) return files.error();
    if (files->empty())
      return make_error(ErrorCode::kInvalidArgument, "no .png frames", {.file = c.string()});
    if (!frames.empty() && files->size() != frames[0].size())
      return make_error(ErrorCode::kInvalidArgument,
                        fmt::format("{} frames, but camera '{}' has {}", files->size(),
                                    (*cameras)[0].filename().string(), frames[0].size()),
                        {.file = c.string()});
    out.observations.cameras.push_back(c.filename().string());
    frames.push_back(std::move(*files));
  }
  const std::size_t n_frames = frames[0].size();
  const std::size_t n_cameras = frames.size();
  // Per frame and camera while the threads detect; joined camera by camera at the end.
  std::vector<std::vector<std::vector<mocap::Detection>>> found(
      n_frames, std::vector<std::vector<mocap::Detection>>(n_cameras));
  std::mutex lock;
  std::string first_error;
  std::atomic<std::int64_t> detect_ns{0};
  std::atomic<std::size_t> detections{0}, merged{0}, split_halves{0};
  const auto record = [&](std::size_t f, std::size_t c, const std::vector<mocap::Detection>& d) {
    found[f][c] = d;
    detections += d.size();
    // A merged blob is flagged once, or (split) counted by its two halves.
    merged += static_cast<std::size_t>(
        std::count_if(d.begin(), d.end(), [](const auto& x) { return x.merged; }));
    split_halves += static_cast<std::size_t>(
        std::count_if(d.begin(), d.end(), [](const auto& x) { return x.split; }));
  };
  const auto fail_once = [&](const core::Error& e) {
    std::lock_guard<std::mutex> guard(lock);
    if (first_error.empty()) first_error = e.to_string();
  };
  const auto timed_detect = [&](const core::Image8& image, mocap::DetectScratch& scratch,
                                std::vector<mocap::Detection>& d, const mocap::Subtraction* s) {
    const auto t0 = std::chrono::steady_clock::now();
    (void)mocap::detect_markers(image.view(), options, scratch, d, s);
    detect_ns +=
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0)
            .count();
  };
  for (std::size_t c = 0; c < n_cameras; ++c) {
    const auto& files = frames[c];
    std::unique_ptr<mocap::Subtraction> subtraction;
    if (mode == BackgroundMode::kMedian) {
      std::vector<fs::path> source = files;
      if (!empty_volume.empty()) {
        auto empty = sorted_entries(empty_volume / (*cameras)[c].filename(), false, ".png");
        if (!empty) return empty.error();
        if (empty->empty())
          return make_error(ErrorCode::kInvalidArgument, "no .png frames of the empty volume",
                            {.file = (empty_volume / (*cameras)[c].filename()).string()});
        source = std::move(*empty);
      }
      const std::size_t n = std::min<std::size_t>(25, source.size());
      std::vector<core::Image8> sample(n);
      parallel_for(static_cast<int>(n), threads, [&](int i) {
        auto image = io::read_png8(source[static_cast<std::size_t>(i) * source.size() / n]);
        if (!image) return fail_once(image.error());
        sample[static_cast<std::size_t>(i)] = std::move(*image);
      });
      if (!first_error.empty()) break;
      std::vector<core::ImageView8> views;
      for (const auto& s : sample) views.push_back(s.view());
      auto bg = mocap::median_background(views);
      if (!bg)
        return make_error(bg.error().code, bg.error().message,
                          {.file = files[0].parent_path().string()});
      subtraction = std::make_unique<mocap::Subtraction>(mocap::prepare_subtraction(*bg, options));
    }
    if (mode == BackgroundMode::kRunning) {
      // Sequential by nature: each frame is detected against the background learnt so far.
      mocap::RunningBackground running;
      mocap::DetectScratch scratch = mocap::make_detect_scratch(0, 0, options);
      std::vector<mocap::Detection> d;
      for (std::size_t f = 0; f < files.size(); ++f) {
        auto image = io::read_png8(files[f]);
        if (!image) return image.error();
        if (running.frames >= 8) {
          const mocap::Subtraction s = mocap::prepare_subtraction(running.background(), options);
          timed_detect(*image, scratch, d, &s);
        } else {
          timed_detect(*image, scratch, d, nullptr);
        }
        record(f, c, d);
        if (auto u = running.update(image->view(), 0.05); !u)
          return make_error(u.error().code, u.error().message, {.file = files[f].string()});
      }
    } else {
      parallel_for(static_cast<int>(files.size()), threads, [&](int i) {
        thread_local std::vector<mocap::Detection> d;
        auto image = io::read_png8(files[static_cast<std::size_t>(i)]);
        if (!image) return fail_once(image.error());
        thread_local mocap::DetectScratch scratch =
            mocap::make_detect_scratch(image->width, image->height, options);
        if (subtraction &&
            (image->width != subtraction->width || image->height != subtraction->height))
          return fail_once(make_error(ErrorCode::kInvalidArgument,
                                      "the frame's size differs from the camera's others",
                                      {.file = files[static_cast<std::size_t>(i)].string()}));
        timed_detect(*image, scratch, d, subtraction.get());
        record(static_cast<std::size_t>(i), c, d);
      });
    }
    if (!first_error.empty()) break;
    progress << fmt::format("kinema mocap detect: {} ({}/{}): {} frames\n",
                            out.observations.cameras[c], c + 1, n_cameras, files.size());
  }
  if (!first_error.empty()) return make_error(ErrorCode::kParse, first_error);
  out.observations.frames.resize(n_frames);
  for (std::size_t f = 0; f < n_frames; ++f)
    for (std::size_t c = 0; c < n_cameras; ++c)
      mocap::append_observations(found[f][c], static_cast<int>(c), out.observations.frames[f]);
  out.images = n_frames * n_cameras;
  out.detections = detections;
  out.merged = merged + split_halves / 2;
  out.detect_seconds = static_cast<double>(detect_ns.load()) * 1e-9;
  return out;
}

namespace {

struct ReconstructOptions {
  std::string take;
  std::string output;
  int min_cameras = 2;
  double max_reprojection = 1.5;
  std::string background = "median";
  int threshold = 40;
  int threads = 0;
  std::string merged = "split";
};

int fail(const CommandContext& context, const char* who, const std::string& message) {
  context.err << who << message << '\n';
  return kExitUsage;
}

struct Summary {
  double mean = 0.0, p95 = 0.0, max = 0.0;
  std::size_t count = 0;
};

Summary summarise(std::vector<double> v) {
  Summary s;
  s.count = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  double sum = 0.0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  s.p95 = v[std::min(
      v.size() - 1, static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(v.size()))) - 1)];
  s.max = v.back();
  return s;
}

nlohmann::ordered_json to_json(const Summary& s, double scale) {
  return {
      {"mean", s.mean * scale}, {"p95", s.p95 * scale}, {"max", s.max * scale}, {"count", s.count}};
}

int run_reconstruct(const ReconstructOptions& o, const CommandContext& context) {
  const char* who = "kinema mocap reconstruct: ";
  auto mode = background_mode(o.background);
  if (!mode) return fail(context, who, mode.error().message);
  if (o.min_cameras < 2) return fail(context, who, "--min-cameras must be at least 2");
  if (o.merged != "split" && o.merged != "drop")
    return fail(context, who, fmt::format("--merged must be split or drop, not '{}'", o.merged));
  if (!(o.max_reprojection > 0.0) || !std::isfinite(o.max_reprojection))
    return fail(context, who, "--max-reprojection must be a positive number of pixels");
  const fs::path take(o.take);
  const fs::path out(o.output);
  auto manifest = io::read_take_manifest(take / "take.json");
  if (!manifest) return fail(context, who, manifest.error().to_string());
  const int threads = thread_count(o.threads);

  // 1. Calibration from the wand and the L-frame.
  context.err << "kinema mocap reconstruct: calibrating from the wand take\n";
  auto nominal = io::read_rig(take / "calibration/cameras.json");
  if (!nominal) return fail(context, who, nominal.error().to_string());
  auto wand_obs = io::read_observations_json(take / "calibration/wand.json");
  if (!wand_obs) return fail(context, who, wand_obs.error().to_string());
  auto wand_frames = mocap::to_rig_order(*wand_obs, nominal->cameras,
                                         {.file = (take / "calibration/wand.json").string()});
  if (!wand_frames) return fail(context, who, wand_frames.error().to_string());
  auto lframe_input = io::read_lframe_json(take / "calibration/lframe.json");
  if (!lframe_input) return fail(context, who, lframe_input.error().to_string());
  auto lframe_obs = io::read_observations_json(lframe_input->observations);
  if (!lframe_obs) return fail(context, who, lframe_obs.error().to_string());
  auto lframe_frames = mocap::to_rig_order(*lframe_obs, nominal->cameras,
                                           {.file = lframe_input->observations.string()});
  if (!lframe_frames) return fail(context, who, lframe_frames.error().to_string());
  const auto t_calibration = std::chrono::steady_clock::now();
  auto cal = mocap::calibrate_wand(
      nominal->cameras, wand_frames->frames, {.a = manifest->wand_a, .b = manifest->wand_b}, {},
      {.markers_in_world = lframe_input->markers_in_world}, lframe_frames->frames);
  if (!cal) return fail(context, who, fmt::format("calibration: {}", cal.error().to_string()));
  const double calibration_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_calibration).count();
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec)
    return fail(
        context, who,
        fmt::format("{}: cannot create the output directory: {}", out.string(), ec.message()));
  {
    io::Rig rig;
    rig.cameras = cal->cameras;
    if (auto w = io::write_rig(out / "cameras.json", rig); !w)
      return fail(context, who, w.error().to_string());
  }
  const std::vector<mocap::Camera>& rig = cal->cameras;

  // 2. 2-D markers: detected in the images when the take has them, else the cameras' blobs.
  mocap::TakeObservations observations;
  std::size_t merged = 0;
  double detect_us = 0.0;
  const bool images = fs::is_directory(take / "images", ec);
  if (images) {
    context.err << "kinema mocap reconstruct: detecting markers in the images\n";
    const fs::path empty =
        fs::is_directory(take / "background", ec) ? take / "background" : fs::path();
    auto detected = detect_image_directory(
        take / "images", *mode, {.threshold = o.threshold, .split_merged = o.merged == "split"},
        threads, context.err, empty);
    if (!detected) return fail(context, who, detected.error().to_string());
    observations = std::move(detected->observations);
    merged = detected->merged;
    detect_us = detected->detect_seconds * 1e6 /
                static_cast<double>(std::max<std::size_t>(1, detected->images));
    if (auto w = io::write_observations_json(out / "detections.json", observations); !w)
      return fail(context, who, w.error().to_string());
  } else {
    auto blobs = io::read_observations_json(take / "blobs.json");
    if (!blobs) return fail(context, who, blobs.error().to_string());
    observations = std::move(*blobs);
  }
  // Detected blobs flagged as merged (weight = roundness below DetectOptions::merged_roundness)
  // are two markers at once: their centroid is neither, so they are left out of the matching.
  const double min_roundness = images ? mocap::DetectOptions{}.merged_roundness : 0.0;
  auto blob_frames = mocap::to_rig_order(
      observations, rig, {.file = images ? "detections" : (take / "blobs.json").string()});
  if (!blob_frames) return fail(context, who, blob_frames.error().to_string());
  for (auto& frame : blob_frames->frames) {
    std::erase_if(frame, [&](const mocap::Observation& b) { return b.weight < min_roundness; });
    for (auto& b : frame) b.weight = 1.0;
  }

  // 3. Correspondence and triangulation, frame by frame (frames in parallel).
  context.err << "kinema mocap reconstruct: matching and triangulating\n";
  mocap::CorrespondenceOptions matching;
  matching.min_rays = o.min_cameras;
  matching.max_epipolar_px = o.max_reprojection;
  matching.max_reprojection_px = o.max_reprojection;
  const std::size_t n_frames = blob_frames->frames.size();
  std::vector<std::vector<Vec3>> points(n_frames);
  std::vector<int> ghosts_rejected(n_frames, 0);
  const auto t_match = std::chrono::steady_clock::now();
  parallel_for(static_cast<int>(n_frames), threads, [&](int i) {
    const auto& blobs = blob_frames->frames[static_cast<std::size_t>(i)];
    const mocap::CorrespondenceResult r = mocap::match_unlabelled(rig, blobs, matching);
    for (const auto& m : r.points)
      points[static_cast<std::size_t>(i)].push_back(m.point.point_in_world);
    std::sort(points[static_cast<std::size_t>(i)].begin(),
              points[static_cast<std::size_t>(i)].end(),
              [](const Vec3& a, const Vec3& b) { return a.x() < b.x(); });
    ghosts_rejected[static_cast<std::size_t>(i)] = r.ghosts_rejected;
  });
  const double match_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_match).count();
  std::size_t most = 0;
  for (const auto& p : points) most = std::max(most, p.size());
  io::TrcData trc;
  trc.data_rate = trc.camera_rate = trc.orig_data_rate = manifest->frame_rate;
  trc.orig_num_frames = static_cast<int>(n_frames);
  trc.source_name = "markers.trc";
  for (std::size_t i = 0; i < most; ++i) trc.markers.push_back(fmt::format("U{}", i + 1));
  trc.positions.assign(n_frames * most, Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
  std::size_t point_count = 0;
  for (std::size_t f = 0; f < n_frames; ++f) {
    trc.frame_numbers.push_back(static_cast<int>(f) + 1);
    trc.times.push_back(static_cast<double>(f) / manifest->frame_rate);
    for (std::size_t m = 0; m < points[f].size(); ++m) trc.positions[f * most + m] = points[f][m];
    point_count += points[f].size();
  }
  if (auto w = io::write_trc(out / "markers.trc", trc, {.decimals = 7}); !w)
    return fail(context, who, w.error().to_string());

  nlohmann::ordered_json report;
  report["take"] = o.take;
  report["output"] = o.output;
  report["frames"] = n_frames;
  report["source"] = images ? "images" : "blobs.json";
  report["calibration"] = {{"rms_px", cal->rms_px},
                           {"frames_used", cal->frames_used},
                           {"wand_length_error_mm",
                            {{"mean", cal->wand_length_mean_error_m * 1e3},
                             {"rms", cal->wand_length_rms_error_m * 1e3}}},
                           {"lframe_rms_mm", cal->lframe_rms_m * 1e3},
                           {"seconds", calibration_s}};
  report["points"] = point_count;
  report["ghosts_rejected"] = std::accumulate(ghosts_rejected.begin(), ghosts_rejected.end(), 0);
  report["match_ms_per_frame"] =
      n_frames == 0 ? 0.0 : match_s * 1e3 / static_cast<double>(n_frames);
  if (images) report["detection"] = {{"merged", merged}, {"detect_us_per_image", detect_us}};

  // 4. The report against the ground truth, when the take has it.
  auto truth_rig = io::read_rig(take / "cameras.json");
  auto truth_markers = io::read_trc(take / "markers.trc");
  auto projections = io::read_observations_json(take / "projections.json");
  nlohmann::ordered_json cameras = nlohmann::ordered_json::array();
  for (std::size_t c = 0; c < rig.size(); ++c) {
    nlohmann::ordered_json j = {{"name", rig[c].name}, {"rms_px", cal->per_camera[c].rms_px}};
    if (truth_rig && c < truth_rig->cameras.size() && truth_rig->cameras[c].name == rig[c].name) {
      const auto& t = truth_rig->cameras[c];
      j["position_error_mm"] =
          (mocap::center_in_world(t) - mocap::center_in_world(rig[c])).norm() * 1e3;
      j["rotation_error_deg"] =
          t.cam_from_world.rotation.angularDistance(rig[c].cam_from_world.rotation) * 180.0 / M_PI;
      j["focal_error_px"] = rig[c].intrinsics.fx - t.intrinsics.fx;
    }
    cameras.push_back(j);
  }
  report["cameras"] = cameras;
  if (truth_rig && truth_markers && projections && projections->labelled() &&
      truth_markers->frame_count() == n_frames && projections->frame_count() == n_frames &&
      truth_markers->markers.size() == projections->markers.size()) {
    const std::size_t n_markers = truth_markers->markers.size();
    const std::vector<mocap::Camera>& truth_cameras = truth_rig->cameras;
    auto truth_2d = mocap::to_rig_order(*projections, truth_cameras);
    auto found_2d = mocap::to_rig_order(observations, truth_cameras);
    // The true projections of frame f in camera c, one per marker (NaN: not visible).
    const auto truth_pixels = [&](std::size_t f, int c) {
      std::vector<Vec2> pixels(n_markers, Vec2::Constant(std::numeric_limits<double>::quiet_NaN()));
      for (const mocap::Observation& t : truth_2d->frames[f])
        if (t.camera == c) pixels[static_cast<std::size_t>(t.marker)] = t.pixel;
      return pixels;
    };
    // 2-D: detections against the projections of the visible markers.
    if (images && truth_2d && found_2d) {
      std::size_t isolated = 0, found = 0, matched_detections = 0, total_detections = 0;
      std::vector<double> centroid_errors;
      for (std::size_t f = 0; f < n_frames; ++f)
        for (std::size_t c = 0; c < truth_cameras.size(); ++c) {
          const auto& cam = truth_cameras[c];
          const std::vector<Vec2> truth = truth_pixels(f, static_cast<int>(c));
          const std::vector<Vec2> found_points =
              mocap::camera_pixels(found_2d->frames[f], static_cast<int>(c));
          std::vector<double> radius(truth.size(), 0.0);
          for (std::size_t m = 0; m < truth.size(); ++m) {
            if (!truth[m].allFinite()) continue;
            const Vec3 in_cam = cam.cam_from_world.apply(truth_markers->at(f, m));
            radius[m] =
                cam.intrinsics.fx * 0.5 * manifest->marker_diameter_m / std::max(in_cam.z(), 1e-3);
          }
          std::vector<char> used(found_points.size(), 0);
          for (std::size_t m = 0; m < truth.size(); ++m) {
            if (!truth[m].allFinite()) continue;
            bool alone = true;
            for (std::size_t k = 0; k < truth.size(); ++k)
              if (k != m && truth[k].allFinite() &&
                  (truth[k] - truth[m]).norm() < radius[m] + radius[k] + 2.0)
                alone = false;
            int best = -1;
            double best_d = radius[m] + 1.0;
            for (std::size_t d = 0; d < found_points.size(); ++d) {
              const double e = (found_points[d] - truth[m]).norm();
              if (e < best_d) {
                best_d = e;
                best = static_cast<int>(d);
              }
            }
            if (best >= 0) used[static_cast<std::size_t>(best)] = 1;
            if (!alone) continue;
            ++isolated;
            if (best >= 0) {
              ++found;
              centroid_errors.push_back(best_d);
            }
          }
          total_detections += found_points.size();
          matched_detections += static_cast<std::size_t>(std::count(used.begin(), used.end(), 1));
        }
      const Summary s = summarise(centroid_errors);
      report["detection"]["recall"] =
          isolated == 0 ? 0.0 : static_cast<double>(found) / static_cast<double>(isolated);
      report["detection"]["precision"] =
          total_detections == 0
              ? 0.0
              : static_cast<double>(matched_detections) / static_cast<double>(total_detections);
      report["detection"]["centroid_error_px"] = to_json(s, 1.0);
    }
    // 3-D: every marker seen by ≥ 2 cameras should be reconstructed; anything else is a ghost.
    constexpr double kMatch = 0.01;  // metres
    std::vector<double> errors;
    std::size_t expected = 0, reconstructed = 0, ghosts = 0;
    nlohmann::ordered_json gap_examples = nlohmann::ordered_json::array();
    for (std::size_t f = 0; f < n_frames; ++f) {
      std::vector<char> claimed(points[f].size(), 0);
      for (std::size_t m = 0; m < n_markers; ++m) {
        int seen = 0;
        for (const mocap::Observation& t : projections->frames[f])
          seen += t.marker == static_cast<int>(m);
        const Vec3& x = truth_markers->at(f, m);
        int best = -1;
        double best_d = kMatch;
        for (std::size_t p = 0; p < points[f].size(); ++p) {
          const double d = (points[f][p] - x).norm();
          if (d < best_d) {
            best_d = d;
            best = static_cast<int>(p);
          }
        }
        if (best >= 0) claimed[static_cast<std::size_t>(best)] = 1;
        if (seen < 2) continue;
        ++expected;
        if (best >= 0) {
          ++reconstructed;
          errors.push_back(best_d);
        } else if (gap_examples.size() < 10) {
          gap_examples.push_back(
              {{"frame", f}, {"marker", truth_markers->markers[m]}, {"cameras", seen}});
        }
      }
      ghosts += static_cast<std::size_t>(std::count(claimed.begin(), claimed.end(), 0));
    }
    const Summary s = summarise(errors);
    report["markers_3d"] = {
        {"expected", expected},
        {"reconstructed", reconstructed},
        {"completeness",
         expected == 0 ? 0.0 : static_cast<double>(reconstructed) / static_cast<double>(expected)},
        {"gaps", expected - reconstructed},
        {"gap_examples", gap_examples},
        {"ghosts", ghosts},
        {"ghost_rate",
         point_count == 0 ? 0.0 : static_cast<double>(ghosts) / static_cast<double>(point_count)},
        {"error_mm", to_json(s, 1e3)}};
  } else {
    report["ground_truth"] =
        "not found (cameras.json, markers.trc and projections.json of a simulated take)";
  }
  const std::string text = report.dump(2) + "\n";
  if (auto w = core::write_file_atomic(out / "report.json", text); !w)
    return fail(context, who, w.error().to_string());
  context.out << report.dump() << '\n';
  return kExitOk;
}

}  // namespace

void add_reconstruct_command(CLI::App& mocap, const CommandContext& context,
                             std::function<int()>& action) {
  auto r = std::make_shared<ReconstructOptions>();
  CLI::App* c = mocap.add_subcommand("reconstruct",
                                     "The optical pipeline on a take directory: calibrate from its "
                                     "wand and L-frame takes, detect markers in its "
                                     "images (or use its blobs), match and triangulate unlabelled "
                                     "markers (TRC), and report against the ground truth");
  c->add_option("take", r->take, "Take directory (kinema mocap simulate)")->required();
  c->add_option("-o,--output", r->output,
                "Output directory: cameras.json, markers.trc, detections.json, report.json")
      ->required();
  c->add_option("--min-cameras", r->min_cameras, "Fewest cameras a marker needs")->default_val(2);
  c->add_option("--max-reprojection", r->max_reprojection,
                "Epipolar and reprojection tolerance, pixels")
      ->default_val(1.5);
  c->add_option("--background", r->background, "Detection background: median, running or none")
      ->default_val("median");
  c->add_option("--threshold", r->threshold,
                "Detection threshold, grey levels above the background")
      ->default_val(40);
  c->add_option("--threads", r->threads, "Threads (0: all)")->default_val(0);
  c->add_option(
       "--merged", r->merged,
       "Blobs of two touching markers: split (a two-centre fit) or drop (left out of the matching)")
      ->default_val("split");
  c->callback(
      [r, context, &action] { action = [r, context] { return run_reconstruct(*r, context); }; });
}

}  // namespace kinema::cli::detail
