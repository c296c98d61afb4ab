// `kinema fit scale`: OpenSim's Scale tool's model scaling (the ModelScaler) from a Scale setup
// and a static trial: per-body factors from marker-pair measurements and manual scales, the scaled
// model written into the generic model's .osim document, or the factors as JSON (fit/scale.hpp,
// io/osim_write.hpp; docs/cli.md, docs/fit.md), then, when the setup's MarkerPlacer applies, the
// markers placed on the static pose (fit/marker_placer.hpp) and that pose written as a .mot.
// A kinema skeleton (BVH) with a marker set is calibrated instead (fit/skeleton_calibration.hpp).
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command_support.hpp"
#include "marker_file.hpp"
#include "mocap_commands.hpp"
#include "rot_commands.hpp"

#include "kinema/cli/app.hpp"
#include "kinema/core/file.hpp"
#include "kinema/fit/marker_placer.hpp"
#include "kinema/fit/scale.hpp"
#include "kinema/fit/skeleton_calibration.hpp"
#include "kinema/io/bvh.hpp"
#include "kinema/io/marker_set_json.hpp"
#include "kinema/io/osim.hpp"
#include "kinema/io/osim_setup.hpp"
#include "kinema/io/osim_write.hpp"
#include "kinema/io/sto.hpp"
#include "kinema/math/types.hpp"
#include "kinema/skeleton/humanoid.hpp"
#include "kinema/skeleton/marker_set.hpp"
#include "kinema/skeleton/motion.hpp"
#include "kinema/skeleton/pose.hpp"

namespace kinema::cli::detail {
namespace {

constexpr std::string_view kWho = "kinema fit scale: ";

struct FitScaleOptions {
  std::string model;
  std::string model_unit = "auto";
  std::string static_trial;
  std::string setup;
  std::string marker_set;
  std::string output;
  std::string static_pose;
  std::optional<double> mass;
  bool no_placement = false;
  bool json = false;
};

// A from_file task's target: the coordinate file's column at `time` (linear between rows, the
// first or last row outside them; OpenSim fits a GCV spline), radians when the file is in degrees
// and the coordinate rotational.
core::Result<double> coordinate_from_file(const io::StoTable& table, const std::string& file,
                                          const skeleton::OsimCoordinate& coordinate, double time) {
  const auto column = table.column(coordinate.name);
  const auto time_column = table.column("time");
  if (!column || !time_column || table.rows() == 0) {
    return core::invalid_argument(
        fmt::format("the MarkerPlacer's coordinate_file {} has no time or no {} column", file,
                    coordinate.name));
  }
  std::size_t row = 0;
  while (row + 1 < table.rows() && table.at(row + 1, *time_column) <= time) ++row;
  double value = table.at(row, *column);
  if (row + 1 < table.rows() && table.at(row, *time_column) < time) {
    const double t0 = table.at(row, *time_column);
    const double t1 = table.at(row + 1, *time_column);
    const double u = t1 > t0 ? (time - t0) / (t1 - t0) : 0.0;
    value += u * (table.at(row + 1, *column) - value);
  }
  if (table.in_degrees && coordinate.motion_type == skeleton::OsimMotionType::kRotational) {
    value = math::radians(value);
  }
  return value;
}

// The MarkerPlacer of the setup as fit's options: its IKTaskSet's marker weights by name (markers
// without a task weigh 0, as OpenSim leaves them out of the IK), its coordinate tasks with their
// default (the scaled model's), manual or from_file (`coordinates`, at the range's start) targets,
// its time range and movement limit.
core::Result<fit::MarkerPlacementOptions> placement_options_of(
    const io::OsimScaleSetup& setup, const skeleton::OsimModel& model,
    const std::optional<io::StoTable>& coordinates, const std::string& coordinate_file,
    double start_time) {
  fit::MarkerPlacementOptions o;
  o.time_range = setup.placer_time_range;
  o.max_marker_movement = setup.max_marker_movement;
  o.ik.marker_weights.assign(model.markers().size(), 0.0);
  for (const io::OsimMarkerTask& t : setup.placer_tasks.markers) {
    const std::size_t m = model.find_marker(t.name);
    if (t.apply && m < model.markers().size()) o.ik.marker_weights[m] = t.weight;
  }
  for (const io::OsimCoordinateTask& t : setup.placer_tasks.coordinates) {
    const skeleton::OsimCoordinateId c = model.find_coordinate(t.name);
    if (!t.apply || !c.valid() || t.weight <= 0.0) continue;
    double target = t.target == io::OsimCoordinateTarget::kManualValue
                        ? t.value
                        : model.coordinates()[c.index()].default_value;
    if (t.target == io::OsimCoordinateTarget::kFromFile) {
      if (!coordinates) {
        return core::invalid_argument(fmt::format(
            "the MarkerPlacer's coordinate task of {} takes its value from a file (value_type "
            "from_file) but the MarkerPlacer names no coordinate_file",
            t.name));
      }
      auto value = coordinate_from_file(*coordinates, coordinate_file,
                                        model.coordinates()[c.index()], start_time);
      if (!value) return value.error();
      target = *value;
    }
    o.ik.coordinate_tasks.push_back({.coordinate = c, .weight = t.weight, .target = target});
  }
  return o;
}

// What the placement did, for the JSON report.
nlohmann::ordered_json placement_json(const fit::MarkerPlacement& p,
                                      const mocap::MarkerTrajectories& trial,
                                      const std::string& static_file,
                                      const std::string& pose_file) {
  nlohmann::ordered_json markers = nlohmann::ordered_json::array();
  for (const auto& m : p.markers) {
    markers.push_back({{"name", m.name},
                       {"outcome", std::string(fit::to_string(m.outcome))},
                       {"movement_m", m.movement}});
  }
  return {{"static", static_file},
          {"frames", {p.first_frame, p.last_frame}},
          {"frame_times_s", {trial.times[p.first_frame], trial.times[p.last_frame]}},
          {"markers_moved", p.moved},
          {"mean_movement_m", p.mean_movement},
          {"max_movement_m", p.max_movement},
          {"ik_rms_m", p.ik.rms_error},
          {"ik_max_m", p.ik.max_error},
          {"ik_markers", p.ik.markers_used},
          {"ik_converged", p.ik.converged},
          {"static_pose",
           pose_file.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(pose_file)},
          {"markers", markers},
          {"warnings", p.warnings}};
}

// The static pose as a one-row .mot (degrees for rotational coordinates, as `fit ik` writes).
io::StoTable static_pose_table(const skeleton::OsimModel& model, const fit::MarkerPlacement& p) {
  io::StoTable t;
  t.name = "static pose";
  t.in_degrees = true;
  t.header = {{"DataType", "double"}};
  t.labels.push_back("time");
  t.values.push_back(p.time);
  for (std::size_t c = 0; c < model.coordinates().size(); ++c) {
    const auto& coordinate = model.coordinates()[c];
    t.labels.push_back(coordinate.name);
    t.values.push_back(coordinate.motion_type == skeleton::OsimMotionType::kRotational
                           ? math::degrees(p.q[c])
                           : p.q[c]);
  }
  return t;
}

// The Scale setup's ModelScaler as fit's options.
fit::ScaleOptions options_of(const io::OsimScaleSetup& setup) {
  fit::ScaleOptions o;
  o.order.clear();
  for (const auto& step : setup.scaling_order) {
    o.order.push_back(step == "manualScale" ? fit::ScaleStep::kManualScale
                                            : fit::ScaleStep::kMeasurements);
  }
  for (const auto& m : setup.measurements) {
    if (!m.apply) continue;
    fit::ScaleMeasurement out{.name = m.name, .marker_pairs = m.marker_pairs};
    for (const auto& [body, axes] : m.bodies) {
      fit::ScaleMeasurement::BodyAxes b{.body = body, .axes = {{false, false, false}}};
      for (const auto& a : axes) {
        if (a == "X" || a == "x") b.axes[0] = true;
        if (a == "Y" || a == "y") b.axes[1] = true;
        if (a == "Z" || a == "z") b.axes[2] = true;
      }
      out.bodies.push_back(std::move(b));
    }
    o.measurements.push_back(std::move(out));
  }
  for (const auto& s : setup.manual_scales) {
    if (s.apply) o.manual_scales.push_back({.body = s.segment, .factors = s.scales});
  }
  o.time_range = setup.scaler_time_range;
  o.preserve_mass_distribution = setup.preserve_mass_distribution;
  o.subject_mass = setup.mass;
  return o;
}

nlohmann::ordered_json vec_json(const math::Vec3& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::ordered_json report_json(const FitScaleOptions& o, const fit::ScaleOptions& options,
                                   const fit::ScaleFactors& f, const skeleton::OsimModel& scaled,
                                   const mocap::MarkerTrajectories& trial,
                                   nlohmann::ordered_json placement) {
  nlohmann::ordered_json doc;
  doc["model"] = o.model;
  doc["static"] = o.static_trial;
  doc["setup"] =
      o.setup.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(o.setup);
  doc["marker_set"] =
      o.marker_set.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(o.marker_set);
  if (trial.frame_count() > 0 && !options.measurements.empty()) {
    doc["frames"] = {f.first_frame, f.last_frame};
    doc["frame_times_s"] = {trial.times[f.first_frame], trial.times[f.last_frame]};
  }
  doc["subject_mass_kg"] = options.subject_mass > 0.0 ? nlohmann::ordered_json(options.subject_mass)
                                                      : nlohmann::ordered_json(nullptr);
  doc["preserve_mass_distribution"] = options.preserve_mass_distribution;
  nlohmann::ordered_json measurements = nlohmann::ordered_json::array();
  for (const auto& m : f.measurements) {
    nlohmann::ordered_json pairs = nlohmann::ordered_json::array();
    for (const auto& p : m.pairs) {
      pairs.push_back({{"markers", {p.first, p.second}},
                       {"model_m", p.model_distance},
                       {"experimental_m", p.experimental_distance},
                       {"frames", p.frames}});
    }
    measurements.push_back(
        {{"name", m.name},
         {"used", m.used},
         {"factor", m.used ? nlohmann::ordered_json(m.factor) : nlohmann::ordered_json(nullptr)},
         {"reason", m.reason},
         {"pairs", pairs}});
  }
  doc["measurements"] = measurements;
  nlohmann::ordered_json bodies = nlohmann::ordered_json::array();
  double total = 0.0;
  for (std::size_t b = 0; b < f.bodies.size(); ++b) {
    bodies.push_back({{"name", f.bodies[b]},
                      {"factors", vec_json(f.factors[b])},
                      {"mass_kg", scaled.bodies()[b].mass}});
    total += scaled.bodies()[b].mass;
  }
  doc["bodies"] = bodies;
  doc["mass_kg"] = total;
  doc["warnings"] = f.warnings;
  doc["marker_placement"] = std::move(placement);
  return doc;
}

// `fit scale` of a kinema skeleton (BVH) with a marker set: bone lengths and marker offsets from
// the static trial (fit/skeleton_calibration.hpp).
int run_fit_scale_skeleton(const FitScaleOptions& o, const CommandContext& context) {
  if (o.static_trial.empty()) return fail(context, kWho, "give --static: the static trial");
  if (o.marker_set.empty()) {
    return fail(context, kWho,
                "give --marker-set: a built-in set (minimal, full, plug-in-gait) or a marker set "
                "JSON file, which says where the markers sit on the skeleton");
  }
  const std::string extension = lower_extension(o.output);
  if (extension != ".bvh" && extension != ".json") {
    return fail(context, kWho,
                fmt::format("-o must name a .bvh (the calibrated skeleton, posed as in the static "
                            "trial's frames used) or .json (bone scales and marker offsets) file, "
                            "not '{}'",
                            o.output));
  }
  auto figure = read_figure(o.model, o.model_unit, "--model-unit");
  if (!figure) return fail(context, kWho, figure.error());
  const auto unit = std::optional<double>(figure->unit_m);
  const skeleton::Motion* motion = &figure->motion;
  auto set = marker_set_of(o.marker_set);
  if (!set) return fail(context, kWho, set.error());
  auto placed = skeleton::place_markers(*set, *motion);
  if (!placed) return fail(context, kWho, placed.error());
  auto roles = skeleton::map_humanoid(*motion);
  if (!roles) return fail(context, kWho, roles.error());
  auto trial = read_marker_file(o.static_trial, kWho, context);
  if (!trial) return fail(context, kWho, trial.error());
  fit::SkeletonCalibrationOptions options;
  options.locked_joints = fit::pelvis_internal_joints(motion->skeleton, *roles);
  const auto cal =
      fit::calibrate_skeleton(motion->skeleton, placed->markers, trial->trajectories(), options);
  if (!cal) return fail(context, kWho, cal.error());

  const skeleton::Skeleton& s = cal->skeleton;
  nlohmann::ordered_json bones = nlohmann::ordered_json::array();
  for (std::size_t j = 0; j < s.joint_count(); ++j) {
    const skeleton::JointId id{static_cast<std::int32_t>(j)};
    if (!s.parent(id).valid()) continue;
    bones.push_back(
        {{"joint", s.name(id)}, {"scale", cal->bone_scales[j]}, {"length_m", s.bone_length(id)}});
  }
  nlohmann::ordered_json markers = nlohmann::ordered_json::array();
  for (const auto& m : cal->markers) {
    markers.push_back({{"name", m.name},
                       {"joint", s.name(m.ride)},
                       {"offset_in_joint_m", vec_json(m.offset_in_joint)}});
  }
  nlohmann::ordered_json report{{"model", o.model},
                                {"static", o.static_trial},
                                {"marker_set", o.marker_set},
                                {"model_unit_m", *unit},
                                {"matched_markers", cal->matched_markers},
                                {"frames", cal->frames},
                                {"marker_rms_m", cal->rms_m},
                                {"common_scale", cal->common_scale},
                                {"locked_joints", options.locked_joints},
                                {"bones", bones},
                                {"markers", markers}};
  if (extension == ".json") {
    const auto written = core::write_file_atomic(o.output, report.dump(1) + "\n");
    if (!written) return fail(context, kWho, written.error());
  } else {
    skeleton::Motion fitted{s, 1.0 / trial->trajectories().frame_rate, cal->poses.size(), {}};
    for (const auto& pose : cal->poses)
      fitted.positions.insert(fitted.positions.end(), pose.begin(), pose.end());
    auto in_file_unit = skeleton::scale_lengths(fitted, 1.0 / *unit);
    if (!in_file_unit) return fail(context, kWho, in_file_unit.error());
    const auto written = io::write_bvh(o.output, *in_file_unit);
    if (!written) return fail(context, kWho, written.error());
  }
  if (o.json) {
    context.out << report.dump(1) << '\n';
    return kExitOk;
  }
  context.out << fmt::format(
      "{}: calibrated on {} ({} markers matched, {} frames): marker RMS {:.2f} mm, common scale "
      "{:.4f}\n",
      o.model, o.static_trial, cal->matched_markers, cal->frames.size(), 1e3 * cal->rms_m,
      cal->common_scale);
  context.out << fmt::format("wrote {}\n", o.output);
  return kExitOk;
}

int run_fit_scale(FitScaleOptions o, const CommandContext& context) {
  if (lower_extension(o.model) == ".bvh") return run_fit_scale_skeleton(o, context);
  if (o.setup.empty()) {
    return fail(context, kWho,
                "give --setup: an OpenSim model is scaled by the measurements, manual scales, "
                "scaling order and mass of a Scale setup (Setup_Scale.xml); a kinema skeleton "
                "(--model FIGURE.bvh) is calibrated with --marker-set instead");
  }
  const auto setup = io::read_osim_scale_setup(o.setup);
  if (!setup) return fail(context, kWho, setup.error());
  if (!setup->scaler_apply) {
    return fail(context, kWho,
                fmt::format("{}: the ModelScaler's <apply> is false, so there is nothing to scale",
                            o.setup));
  }
  // Command-line files win over the setup's (which are relative to the setup's folder).
  const auto from_setup = [&](std::string& given, const std::string& written) {
    if (given.empty()) given = io::osim_setup_path(o.setup, written).string();
  };
  const std::string static_given = o.static_trial;  // the command line's, before the setup's
  from_setup(o.model, setup->model_file);
  from_setup(o.marker_set, setup->marker_set_file);
  from_setup(o.static_trial, setup->scaler_marker_file);
  if (o.model.empty()) {
    return fail(context, kWho, "no model: give --model or a <model_file> in the setup");
  }
  const std::string extension = lower_extension(o.output);
  if (extension != ".osim" && extension != ".json") {
    return fail(context, kWho,
                fmt::format("-o must name a .osim (the scaled model) or .json (the factors) "
                            "file, not '{}'",
                            o.output));
  }
  fit::ScaleOptions options = options_of(*setup);
  if (o.mass) {
    if (!std::isfinite(*o.mass) || *o.mass <= 0.0) {
      return fail(context, kWho, fmt::format("--mass must be a positive number of kilograms"));
    }
    options.subject_mass = *o.mass;
  }

  auto model = io::read_osim(o.model);
  if (!model) return fail(context, kWho, model.error());
  if (!o.marker_set.empty()) {
    const auto markers = io::read_osim_marker_set(o.marker_set, *model);
    if (!markers) return fail(context, kWho, markers.error());
    auto updated = fit::update_marker_set(*model, *markers);
    if (!updated) return fail(context, kWho, updated.error());
    model = std::move(updated);
  }
  const bool measuring = !options.measurements.empty();
  mocap::MarkerTrajectories trial;
  if (measuring) {
    if (o.static_trial.empty()) {
      return fail(context, kWho,
                  "the setup has measurements but no static trial: give --static or the "
                  "ModelScaler's <marker_file>");
    }
    auto file = read_marker_file(o.static_trial, kWho, context);
    if (!file) return fail(context, kWho, file.error());
    trial = std::move(file->trajectories());
  }
  const auto factors = fit::compute_scale_factors(*model, trial, options);
  if (!factors) return fail(context, kWho, factors.error());
  auto scaled = fit::scale_model(*model, factors->factors, options);
  if (!scaled) return fail(context, kWho, scaled.error());
  if (!setup->name.empty()) {  // OpenSim names the scaled model after the ScaleTool (the subject)
    skeleton::OsimModelDesc named = scaled->description();
    named.name = setup->name;
    scaled = skeleton::OsimModel::build(std::move(named));
    if (!scaled) return fail(context, kWho, scaled.error());
  }

  for (const auto& w : factors->warnings) context.err << kWho << "warning: " << w << '\n';

  // The MarkerPlacer: the scaled model posed on the static trial, its markers moved there.
  nlohmann::ordered_json placement_report = "not asked";
  std::optional<fit::MarkerPlacement> placement;
  std::string pose_file;
  if (setup->placer_apply && o.no_placement) {
    placement_report = "skipped (--no-placement)";
  } else if (setup->placer_apply) {
    std::string placer_static = static_given;
    from_setup(placer_static, setup->placer_marker_file);
    if (placer_static.empty()) placer_static = o.static_trial;
    if (placer_static.empty()) {
      return fail(context, kWho,
                  "the setup's MarkerPlacer applies but names no static trial: give --static, the "
                  "MarkerPlacer's <marker_file>, or --no-placement");
    }
    mocap::MarkerTrajectories placer_trial;
    if (measuring && placer_static == o.static_trial) {
      placer_trial = trial;
    } else {
      auto file = read_marker_file(placer_static, kWho, context);
      if (!file) return fail(context, kWho, file.error());
      placer_trial = std::move(file->trajectories());
    }
    std::string coordinate_file;
    from_setup(coordinate_file, setup->placer_coordinate_file);
    std::optional<io::StoTable> coordinates;
    if (!coordinate_file.empty()) {
      auto table = io::read_sto(coordinate_file);
      if (!table) return fail(context, kWho, table.error());
      coordinates = std::move(*table);
    }
    // OpenSim samples the coordinate file at the range's start, clipped to the trial.
    double start_time = setup->placer_time_range ? setup->placer_time_range->first : 0.0;
    if (!placer_trial.times.empty() &&
        (!setup->placer_time_range || start_time < placer_trial.times.front())) {
      start_time = placer_trial.times.front();
    }
    auto placer_options =
        placement_options_of(*setup, *scaled, coordinates, coordinate_file, start_time);
    if (!placer_options) return fail(context, kWho, placer_options.error());
    auto placed = fit::place_model_markers(*scaled, placer_trial, *placer_options);
    if (!placed) {
      return fail(context, kWho, fmt::format("marker placement: {}", placed.error().to_string()));
    }
    pose_file = o.static_pose;
    from_setup(pose_file, setup->placer_output_motion_file);
    for (const auto& w : placed->warnings) {
      context.err << kWho << "warning: marker placement: " << w << '\n';
    }
    placement_report = placement_json(*placed, placer_trial, placer_static, pose_file);
    placement = std::move(*placed);
  }
  const skeleton::OsimModel& result = placement ? placement->model : *scaled;
  const auto report = report_json(o, options, *factors, result, trial, placement_report);
  if (extension == ".json") {
    const auto written = core::write_file_atomic(o.output, report.dump(1) + "\n");
    if (!written) return fail(context, kWho, written.error());
  } else {
    const auto written = io::write_osim(o.output, o.model, result);
    if (!written) return fail(context, kWho, written.error());
  }
  if (placement && !pose_file.empty()) {
    const auto written = io::write_sto(pose_file, static_pose_table(result, *placement));
    if (!written) return fail(context, kWho, written.error());
  }
  if (o.json) {
    context.out << report.dump(1) << '\n';
    return kExitOk;
  }
  context.out << fmt::format("{}: scaled with {} (time range frames {}..{})\n", o.model, o.setup,
                             factors->first_frame, factors->last_frame);
  for (const auto& m : factors->measurements) {
    if (m.used) {
      context.out << fmt::format("  measurement {:<12} {:.6f} ({} pairs)\n", m.name, m.factor,
                                 m.pairs.size());
    } else {
      context.out << fmt::format("  measurement {:<12} not used: {}\n", m.name, m.reason);
    }
  }
  double total = 0.0;
  for (std::size_t b = 0; b < factors->bodies.size(); ++b) {
    const math::Vec3& s = factors->factors[b];
    context.out << fmt::format("  {:<12} {:.6f} {:.6f} {:.6f}  {:.4f} kg\n", factors->bodies[b],
                               s.x(), s.y(), s.z(), scaled->bodies()[b].mass);
    total += scaled->bodies()[b].mass;
  }
  if (placement) {
    context.out << fmt::format(
        "placed {} markers on frames {}..{} (mean move {:.2f} mm, max {:.2f} mm); static-pose IK "
        "RMS {:.2f} mm, max {:.2f} mm\n",
        placement->moved, placement->first_frame, placement->last_frame,
        1e3 * placement->mean_movement, 1e3 * placement->max_movement,
        1e3 * placement->ik.rms_error, 1e3 * placement->ik.max_error);
  }
  context.out << fmt::format("wrote {} ({:.4f} kg)\n", o.output, total);
  if (placement && !pose_file.empty()) context.out << fmt::format("wrote {}\n", pose_file);
  return kExitOk;
}

}  // namespace

void add_fit_scale_command(CLI::App& fit, const CommandContext& context,
                           std::function<int()>& action) {
  auto o = std::make_shared<FitScaleOptions>();
  CLI::App* s = fit.add_subcommand(
      "scale",
      "Scale an OpenSim model to a subject as OpenSim's Scale tool's ModelScaler does: per-body "
      "factors from the setup's marker-pair measurements on a static trial (mean per-frame "
      "distance over the time range against the model's default pose) and its manual scales, in "
      "its scaling order; then frames, markers, mass centres, the joints' translation functions, "
      "masses and inertias (preserve_mass_distribution, subject mass). Then, when the setup's "
      "MarkerPlacer applies, marker placement as OpenSim's: the static trial averaged over its "
      "time range, the scaled model posed there by marker IK (its IKTaskSet's marker weights and "
      "coordinate tasks), and every marker not marked fixed moved onto its measured position in "
      "its body; the static pose is written as a .mot. Muscle paths, wrap objects and geometry "
      "are written unscaled. "
      "A kinema skeleton (--model FIGURE.bvh) with --marker-set is calibrated instead: its bone "
      "lengths (left and right alike), its markers' offsets and the trial frames' poses in one "
      "least-squares fit, written as a BVH (the calibrated figure in the static frames' poses, "
      "in the file's unit) or JSON");
  s->add_option("--setup", o->setup,
                "OpenSim Scale setup (Setup_Scale.xml, 2.x-4.x): its measurements, manual scales, "
                "scaling order, time range and mass; needed for an .osim model");
  s->add_option("--model", o->model,
                "Generic model (.osim 4.x; default: the setup's model_file, relative to the "
                "setup's folder), or a kinema skeleton (.bvh: a standing rest pose)");
  s->add_option("--model-unit", o->model_unit,
                "Length unit of a .bvh model: auto (the unit in which it stands 0.8-2.6 m "
                "tall), m, cm, mm, in or cmu (the CMU database's 0.0254/0.45 m)")
      ->default_val("auto");
  s->add_option("--static", o->static_trial,
                "Static trial (.trc or .c3d) of the scaling and the placement; default: the "
                "ModelScaler's marker_file and the MarkerPlacer's marker_file");
  s->add_option("--marker-set", o->marker_set,
                "Marker set file put on the .osim model first (default: the setup's "
                "marker_set_file); for a .bvh model: a built-in set (minimal, full, plug-in-gait) "
                "or a marker set JSON");
  s->add_option("--mass", o->mass, "Subject mass in kg (overrides the setup's <mass>)");
  s->add_option("--static-pose", o->static_pose,
                "OUT.mot: the static pose the marker placement solved (one row, degrees for "
                "rotations; default: the MarkerPlacer's output_motion_file, relative to the "
                "setup's folder; none when neither names one)");
  s->add_flag("--no-placement", o->no_placement,
              "Do not run the setup's MarkerPlacer: the model written is scaled only");
  s->add_option("-o,--output", o->output,
                "SCALED.osim: the scaled model, its markers placed when the setup's "
                "MarkerPlacer applies (the generic model's document with the new values, written "
                "atomically); or FACTORS.json: the report below; for a .bvh "
                "model SCALED.bvh or CALIBRATION.json (model, static, marker_set, model_unit_m, "
                "matched_markers, frames, marker_rms_m, common_scale, locked_joints, bones "
                "[{joint, scale, length_m}], markers [{name, joint, offset_in_joint_m}])")
      ->required();
  s->add_flag("--json", o->json,
              "Print one JSON document: model, static, setup, marker_set, frames [first, last], "
              "frame_times_s, subject_mass_kg, preserve_mass_distribution, measurements [{name, "
              "used, factor, reason, pairs [{markers, model_m, experimental_m, frames}]}], bodies "
              "[{name, factors [x, y, z], mass_kg}], mass_kg, warnings, marker_placement (\"not "
              "asked\", \"skipped (--no-placement)\", or {static, frames, frame_times_s, "
              "markers_moved, mean_movement_m, max_movement_m, ik_rms_m, ik_max_m, ik_markers, "
              "ik_converged, static_pose, markers [{name, outcome, movement_m}], warnings})");
  s->callback(
      [o, context, &action] { action = [o, context] { return run_fit_scale(*o, context); }; });
}

}  // namespace kinema::cli::detail
