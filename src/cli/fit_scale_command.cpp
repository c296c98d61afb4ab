// `kinema fit scale`: OpenSim's Scale tool's model scaling (the ModelScaler) from a Scale setup
// and a static trial: per-body factors from marker-pair measurements and manual scales, the scaled
// model written into the generic model's .osim document, or the factors as JSON (fit/scale.hpp,
// io/osim_write.hpp; docs/cli.md, docs/fit.md). Marker placement (the MarkerPlacer) is not run.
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
#include "kinema/io/osim.hpp"
#include "kinema/io/osim_setup.hpp"
#include "kinema/io/osim_write.hpp"

namespace kinema::cli::detail {
namespace {

constexpr std::string_view kWho = "kinema fit scale: ";

struct FitScaleOptions {
  std::string model;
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

int run_fit_scale(FitScaleOptions o, const CommandContext& context) {
  if (o.setup.empty()) {
    return fail(context, kWho,
                "give --setup: an OpenSim model is scaled by the measurements, manual scales, "
                "scaling order and mass of a Scale setup (Setup_Scale.xml); scaling kinema "
                "skeletons (BVH with a marker set) is not there yet");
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
      "when the setup asks for it. Muscle paths, wrap objects and geometry are written unscaled");
  s->add_option("--setup", o->setup,
                "OpenSim Scale setup (Setup_Scale.xml, 2.x-4.x): its measurements, manual scales, "
                "scaling order, time range and mass; needed for an .osim model");
  s->add_option("--model", o->model,
                "Generic model (.osim 4.x); default: the setup's model_file (relative to the "
                "setup's folder)");
  s->add_option("--static", o->static_trial,
                "Static trial (.trc or .c3d); default: the ModelScaler's marker_file");
  s->add_option("--marker-set", o->marker_set,
                "Marker set file put on the model first; default: the setup's marker_set_file");
  s->add_option("--mass", o->mass, "Subject mass in kg (overrides the setup's <mass>)");
  s->add_option("-o,--output", o->output,
                "SCALED.osim: the scaled model (the generic model's document with the scaled "
                "values, written atomically); or FACTORS.json: the report below")
      ->required();
  s->add_flag("--json", o->json,
              "Print one JSON document: model, static, setup, marker_set, frames [first, last], "
              "frame_times_s, subject_mass_kg, preserve_mass_distribution, measurements [{name, "
              "used, factor, reason, pairs [{markers, model_m, experimental_m, frames}]}], bodies "
              "[{name, factors [x, y, z], mass_kg}], mass_kg, warnings, marker_placement");
  s->callback(
      [o, context, &action] { action = [o, context] { return run_fit_scale(*o, context); }; });
}

void add_fit_commands(CLI::App& app, const CommandContext& context, std::function<int()>& action) {
  CLI::App* fit = app.add_subcommand("fit", "Fitting OpenSim models to marker data");
  fit->require_subcommand(1);
  add_fit_scale_command(*fit, context, action);
}

}  // namespace kinema::cli::detail
