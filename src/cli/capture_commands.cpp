// `kinema mocap detect | reconstruct`: marker detection in directories of camera frames, and the
// optical pipeline on a take directory (docs/cli.md, docs/mocap.md). The work is mocap/pipeline's
// (detect_frames, reconstruct, evaluate); the files are io's.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command_support.hpp"
#include "mocap_commands.hpp"

#include "kinema/cli/app.hpp"
#include "kinema/io/bvh.hpp"
#include "kinema/io/frame_sources.hpp"
#include "kinema/io/observations.hpp"
#include "kinema/io/take.hpp"
#include "kinema/mocap/pipeline/detect_frames.hpp"
#include "kinema/mocap/pipeline/evaluate.hpp"
#include "kinema/mocap/pipeline/reconstruct.hpp"
#include "kinema/mocap/pipeline/solve_take.hpp"
#include "kinema/skeleton/generic_humanoid.hpp"
#include "kinema/skeleton/humanoid.hpp"
#include "kinema/skeleton/motion.hpp"
#include "kinema/skeleton/pose.hpp"

namespace kinema::cli::detail {
namespace {

// A progress callback writing "<who><line>" to stderr.
mocap::Progress progress_to(const CommandContext& context, const char* who) {
  return [&context, who](std::string_view line) { context.err << who << line << '\n'; };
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
  auto mode = mocap::parse_background_mode(o.background);
  if (!mode) return fail(context, who, "--background: " + mode.error().message);
  const mocap::FrameDetectionOptions options{.detect = {.threshold = o.threshold,
                                                        .min_area_px = o.min_area,
                                                        .split_merged = o.split_merged},
                                             .background = *mode,
                                             .threads = o.threads};
  if (auto valid = options.validate(); !valid) return fail(context, who, valid.error());
  auto frames = io::open_png_directory(o.images);
  if (!frames) return fail(context, who, frames.error());
  std::shared_ptr<const mocap::FrameSource> empty;
  if (!o.empty_volume.empty() && *mode == mocap::BackgroundMode::kMedian) {
    auto volume = io::open_png_directory(o.empty_volume);
    if (!volume) return fail(context, who, volume.error());
    empty = std::move(*volume);
  }
  auto result = mocap::detect_frames(**frames, empty.get(), options, progress_to(context, who));
  if (!result) return fail(context, who, result.error());
  if (auto w = io::write_observations_json(o.output, result->observations); !w)
    return fail(context, who, w.error());
  const double images = static_cast<double>(std::max<std::size_t>(1, result->images));
  nlohmann::ordered_json doc;
  doc["output"] = o.output;
  doc["cameras"] = result->observations.cameras.size();
  doc["frames"] = result->observations.frame_count();
  doc["detections"] = result->detections;
  doc["merged"] = result->merged;
  doc["mean_per_image"] =
      result->images == 0 ? 0.0 : static_cast<double>(result->detections) / images;
  doc["detect_us_per_image"] = result->detect_seconds * 1e6 / images;
  doc["background"] = o.background;
  context.out << doc.dump() << '\n';
  return kExitOk;
}

// ---------------------------------------------------------------- reconstruct

struct ReconstructCommandOptions {
  std::string take;
  std::string output;
  int min_cameras = 2;
  double max_reprojection = 1.5;
  std::string background = "median";
  int threshold = 40;
  int threads = 0;
  std::string merged = "split";
  std::string marker_set;  // empty: the take's (take.json)
  bool no_track = false;
  // mocap solve
  bool solve = false;
  std::string skeleton;  // empty: the generic humanoid
  std::string skeleton_unit = "auto";
  double calibration_seconds = 1.0;
  std::string floor = "auto";
};

// The figure to fit: a BVH (lengths to metres by --skeleton-unit) or the generic humanoid.
core::Result<skeleton::Skeleton> figure_of(const ReconstructCommandOptions& o) {
  if (o.skeleton.empty()) {
    auto generic = skeleton::generic_humanoid(1.75);
    if (!generic) return generic.error();
    return generic->skeleton;
  }
  auto figure = read_figure(o.skeleton, o.skeleton_unit, "--skeleton-unit");
  if (!figure) return figure.error();
  return figure->motion.skeleton;
}

int run_reconstruct(const ReconstructCommandOptions& o, const CommandContext& context) {
  const char* who = o.solve ? "kinema mocap solve: " : "kinema mocap reconstruct: ";
  mocap::SolveOptions solve_options{.calibration_seconds = o.calibration_seconds};
  if (auto floor = parse_floor_option(o.floor, solve_options); !floor)
    return fail(context, who, floor.error());
  if (o.solve) {
    if (auto valid = solve_options.validate(); !valid) return fail(context, who, valid.error());
  }
  std::optional<skeleton::Skeleton> figure;
  if (o.solve) {
    auto f = figure_of(o);
    if (!f) return fail(context, who, f.error());
    figure = std::move(*f);
  }
  auto mode = mocap::parse_background_mode(o.background);
  if (!mode) return fail(context, who, "--background: " + mode.error().message);
  auto merged = mocap::parse_merged_blobs(o.merged);
  if (!merged) return fail(context, who, "--merged: " + merged.error().message);
  mocap::ReconstructOptions options{
      .min_cameras = o.min_cameras,
      .max_reprojection_px = o.max_reprojection,
      .merged = *merged,
      .detection = {.detect = {.threshold = o.threshold}, .background = *mode},
      .threads = o.threads};
  if (auto valid = options.validate(); !valid) return fail(context, who, valid.error());
  auto take = io::read_take(o.take);
  if (!take) return fail(context, who, take.error());
  const std::string set_name = o.marker_set.empty() ? take->manifest.marker_set : o.marker_set;
  if (o.solve && set_name.empty()) {
    return fail(context, who,
                "the take names no marker set (take.json) and --marker-set was not given: the "
                "skeleton is fitted to the set's markers");
  }
  if (!o.no_track && !set_name.empty()) {
    auto set = marker_set_of(set_name);
    if (!set) return fail(context, who, "--marker-set: " + set.error().message);
    options.marker_set = std::move(*set);
  }
  auto reconstruction = mocap::reconstruct(take->capture, options, progress_to(context, who));
  if (!reconstruction) return fail(context, who, reconstruction.error());
  mocap::Report report = mocap::evaluate(*reconstruction, take->truth);
  if (!report.markers_3d && take->truth.markers.markers.empty())
    report.ground_truth =
        "not found (cameras.json, markers.trc and projections.json of a simulated take)";
  std::optional<mocap::SolvedMotion> solved;
  if (o.solve) {
    if (!reconstruction->tracked) {
      return fail(context, who,
                  fmt::format("the markers could not be tracked and named, so no skeleton can be "
                              "fitted: {}",
                              reconstruction->tracking_error));
    }
    auto fitted = mocap::solve_markers(reconstruction->tracked->filled, *figure,
                                       *options.marker_set, solve_options);
    if (!fitted) return fail(context, who, fitted.error());
    solved = std::move(*fitted);
    if (!take->truth.joints.markers.empty()) {
      report.skeleton = mocap::evaluate_skeleton(*solved, take->truth.joints);
    }
  }
  const io::ReconstructionFiles files{.take = o.take, .output = o.output};
  if (auto w = io::write_reconstruction(o.output, *reconstruction, report, files); !w)
    return fail(context, who, w.error());
  if (solved) {
    const std::filesystem::path bvh = std::filesystem::path(o.output) / "skeleton.bvh";
    if (auto w = io::write_bvh(bvh, solved->motion); !w) return fail(context, who, w.error());
  }
  context.out << io::format_report_json(report, files, -1) << '\n';
  return kExitOk;
}

}  // namespace

void add_capture_commands(CLI::App& mocap, const CommandContext& context,
                          std::function<int()>& action) {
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

  auto r = std::make_shared<ReconstructCommandOptions>();
  CLI::App* c = mocap.add_subcommand("reconstruct",
                                     "The optical pipeline on a take directory: calibrate from its "
                                     "wand and L-frame takes, detect markers in its "
                                     "images (or use its blobs), match and triangulate unlabelled "
                                     "markers (TRC), and report against the ground truth");
  c->add_option("take", r->take, "Take directory (kinema mocap simulate)")->required();
  c->add_option(
       "-o,--output", r->output,
       "Output directory: cameras.json, markers.trc (the marker set's names, gaps filled), "
       "points.trc (unlabelled), detections.json, report.json")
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
  c->add_option("--marker-set", r->marker_set,
                "Marker set the subject wears (a built-in name or a marker-set JSON file) for "
                "tracking, labelling and gap filling; default: the take's (take.json)");
  c->add_flag("--no-track", r->no_track,
              "Leave the points unlabelled (markers.trc: U1…Un), no tracking or filling");
  c->callback(
      [r, context, &action] { action = [r, context] { return run_reconstruct(*r, context); }; });

  auto sv = std::make_shared<ReconstructCommandOptions>();
  sv->solve = true;
  CLI::App* so = mocap.add_subcommand(
      "solve",
      "The main job, images to a moving skeleton: everything reconstruct does (calibrate, "
      "detect, match and triangulate, track, label with the take's marker set, fill), then the "
      "subject calibrated from the first second (bone lengths and marker offsets from the data) "
      "and every frame fitted by marker inverse kinematics with the feet kept on the floor; "
      "writes reconstruct's files plus skeleton.bvh (metres, the world's Z up) and the report's "
      "skeleton section against the truth");
  so->add_option("take", sv->take, "Take directory (kinema mocap simulate)")->required();
  so->add_option("-o,--output", sv->output,
                 "Output directory: skeleton.bvh, markers.trc, points.trc, cameras.json, "
                 "detections.json, report.json")
      ->required();
  so->add_option("--skeleton", sv->skeleton,
                 "Figure to fit (a BVH standing at rest; its proportions are only the start: the "
                 "bones come from the data); default: kinema's generic humanoid");
  so->add_option("--skeleton-unit", sv->skeleton_unit,
                 "Length unit of --skeleton: auto (the unit in which it stands 0.8-2.6 m tall) or "
                 "a length unit (m, cm, mm, in)")
      ->default_val("auto");
  so->add_option("--calibration-seconds", sv->calibration_seconds,
                 "The first seconds that calibrate the subject")
      ->default_val(1.0);
  so->add_option("--floor", sv->floor,
                 "auto (under the lowest foot marker of the calibration seconds), none, or the "
                 "floor's height (metres, world z)")
      ->default_val("auto");
  so->add_option("--min-cameras", sv->min_cameras, "Fewest cameras a marker needs")->default_val(2);
  so->add_option("--max-reprojection", sv->max_reprojection,
                 "Epipolar and reprojection tolerance, pixels")
      ->default_val(1.5);
  so->add_option("--threads", sv->threads, "Threads (0: all)")->default_val(0);
  so->add_option("--marker-set", sv->marker_set,
                 "Marker set the subject wears (a built-in name or a marker-set JSON file); "
                 "default: the take's (take.json)");
  so->callback(
      [sv, context, &action] { action = [sv, context] { return run_reconstruct(*sv, context); }; });
}

}  // namespace kinema::cli::detail
