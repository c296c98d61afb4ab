// `kinema fit scale`: OpenSim's Scale tool's model scaling (the ModelScaler) from a Scale setup
// and a static trial: per-body factors from marker-pair measurements and manual scales, the scaled
// model written into the generic model's .osim document, or the factors as JSON (fit/scale.hpp,
// io/osim_write.hpp; docs/cli.md, docs/fit.md). Marker placement (the MarkerPlacer) is not run.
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
#include "kinema/fit/scale.hpp"
#include "kinema/fit/skeleton_calibration.hpp"
#include "kinema/io/bvh.hpp"
#include "kinema/io/marker_set_json.hpp"
#include "kinema/io/osim.hpp"
#include "kinema/io/osim_setup.hpp"
#include "kinema/io/osim_write.hpp"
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
  std::optional<double> mass;
  bool json = false;
};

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
                                   const mocap::MarkerTrajectories& trial, bool placement_asked) {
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
  doc["marker_placement"] = placement_asked ? "not run (the setup asks for it): kinema fit scale "
                                              "applies the ModelScaler only"
                                            : "not asked";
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
  const bool placement = setup->placer_apply;
  if (placement) {
    context.err << kWho
                << "note: the setup's MarkerPlacer is not run (marker placement needs marker IK, "
                   "which comes with `kinema fit ik`): the model written is scaled, its markers "
                   "not placed\n";
  }
  const auto report = report_json(o, options, *factors, *scaled, trial, placement);
  if (extension == ".json") {
    const auto written = core::write_file_atomic(o.output, report.dump(1) + "\n");
    if (!written) return fail(context, kWho, written.error());
  } else {
    const auto written = io::write_osim(o.output, o.model, *scaled);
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
  context.out << fmt::format("wrote {} ({:.4f} kg)\n", o.output, total);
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
      "masses and inertias (preserve_mass_distribution, subject mass). Marker placement (the "
      "MarkerPlacer) is not run: it follows when `kinema fit ik` lands, and the command says so "
      "when the setup asks for it. Muscle paths, wrap objects and geometry are written unscaled. "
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
                "Static trial (.trc or .c3d); default: the ModelScaler's marker_file");
  s->add_option("--marker-set", o->marker_set,
                "Marker set file put on the .osim model first (default: the setup's "
                "marker_set_file); for a .bvh model: a built-in set (minimal, full, plug-in-gait) "
                "or a marker set JSON");
  s->add_option("--mass", o->mass, "Subject mass in kg (overrides the setup's <mass>)");
  s->add_option("-o,--output", o->output,
                "SCALED.osim: the scaled model (the generic model's document with the scaled "
                "values, written atomically); or FACTORS.json: the report below; for a .bvh "
                "model SCALED.bvh or CALIBRATION.json (model, static, marker_set, model_unit_m, "
                "matched_markers, frames, marker_rms_m, common_scale, locked_joints, bones "
                "[{joint, scale, length_m}], markers [{name, joint, offset_in_joint_m}])")
      ->required();
  s->add_flag("--json", o->json,
              "Print one JSON document: model, static, setup, marker_set, frames [first, last], "
              "frame_times_s, subject_mass_kg, preserve_mass_distribution, measurements [{name, "
              "used, factor, reason, pairs [{markers, model_m, experimental_m, frames}]}], bodies "
              "[{name, factors [x, y, z], mass_kg}], mass_kg, warnings, marker_placement");
  s->callback(
      [o, context, &action] { action = [o, context] { return run_fit_scale(*o, context); }; });
}

}  // namespace kinema::cli::detail
