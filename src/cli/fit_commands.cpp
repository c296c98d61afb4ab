// `kinema fit ik`: marker inverse kinematics of a TRC or C3D trial on an OpenSim model, with the
// setup's task weights and the floor (fit/marker_ik.hpp; docs/cli.md, docs/fit.md). Writes
// OpenSim's outputs: the coordinates (.mot, degrees), the marker errors and the model's marker
// locations (.sto).
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command_support.hpp"
#include "marker_file.hpp"
#include "mocap_commands.hpp"
#include "rot_commands.hpp"

#include "kinema/cli/app.hpp"
#include "kinema/fit/marker_ik.hpp"
#include "kinema/io/bvh.hpp"
#include "kinema/io/osim.hpp"
#include "kinema/io/osim_setup.hpp"
#include "kinema/io/sto.hpp"
#include "kinema/mocap/pipeline/solve_take.hpp"
#include "kinema/skeleton/osim_model.hpp"

namespace kinema::cli::detail {
namespace {

struct FitIkOptions {
  std::string model;
  std::string trial;
  std::string setup;
  std::string output;
  std::string errors;
  std::string marker_locations;
  std::string floor = "auto";
  bool json = false;
  // A kinema skeleton (.bvh) with a marker set.
  std::string model_unit = "auto";
  std::string marker_set;
  double calibration_seconds = 1.0;
};

// `fit ik` of a kinema skeleton (BVH) with a marker set: the subject calibrated on the trial's
// first seconds, every frame fitted with the floor (mocap::solve_markers); the fitted figure as
// a BVH (metres, the trial's axes; the floor normal is its z).
int run_fit_ik_skeleton(const FitIkOptions& o, const CommandContext& context) {
  constexpr std::string_view kWho = "kinema fit ik: ";
  if (o.marker_set.empty()) {
    return fail(context, kWho,
                "give --marker-set for a .bvh model: a built-in set (minimal, full, plug-in-gait) "
                "or a marker set JSON file, which says where the markers sit on the figure");
  }
  if (o.trial.empty()) return fail(context, kWho, "give --trial: the marker trial");
  if (lower_extension(o.output) != ".bvh") {
    return fail(context, kWho,
                fmt::format("-o must name a .bvh file for a .bvh model, not '{}'", o.output));
  }
  if (!o.setup.empty() || !o.errors.empty() || !o.marker_locations.empty()) {
    return fail(context, kWho,
                "--setup, --errors and --marker-locations are for .osim models (OpenSim's files)");
  }
  mocap::SolveOptions options{.calibration_seconds = o.calibration_seconds};
  if (auto floor = parse_floor_option(o.floor, options); !floor)
    return fail(context, kWho, floor.error());
  if (auto valid = options.validate(); !valid) return fail(context, kWho, valid.error());
  auto figure = read_figure(o.model, o.model_unit, "--model-unit");
  if (!figure) return fail(context, kWho, figure.error());
  auto set = marker_set_of(o.marker_set);
  if (!set) return fail(context, kWho, set.error());
  auto markers = read_marker_file(o.trial, kWho, context);
  if (!markers) return fail(context, kWho, markers.error());
  auto solved =
      mocap::solve_markers(markers->trajectories(), figure->motion.skeleton, *set, options);
  if (!solved) return fail(context, kWho, solved.error());
  if (auto w = io::write_bvh(o.output, solved->motion); !w) return fail(context, kWho, w.error());
  double worst = 0.0;
  double penetration = 0.0;
  std::size_t converged = 0;
  for (const auto& f : solved->frames) {
    worst = std::max(worst, f.max_error);
    penetration = std::max(penetration, f.floor_violation);
    converged += f.converged ? 1 : 0;
  }
  nlohmann::ordered_json summary{
      {"model", o.model},
      {"trial", o.trial},
      {"marker_set", o.marker_set},
      {"output", o.output},
      {"frames", solved->frames.size()},
      {"converged_frames", converged},
      {"restarts", solved->restarts},
      {"outliers", solved->outliers},
      {"markers_matched", solved->calibration.matched_markers},
      {"calibration_rms_m", solved->calibration.rms_m},
      {"marker_rms_m", solved->marker_rms_m},
      {"marker_error_max_m", worst},
      {"floor", solved->floor ? nlohmann::ordered_json{{"height_m", solved->floor_height_m},
                                                       {"contacts", solved->contact_markers},
                                                       {"max_penetration_m", penetration}}
                              : nlohmann::ordered_json(nullptr)}};
  if (o.json) {
    context.out << summary.dump(1) << '\n';
    return kExitOk;
  }
  context.out << fmt::format(
      "{}: {} frames fitted on {} ({} markers matched): marker RMS {:.1f} mm (largest {:.1f} mm), "
      "{} outlier samples dropped; floor {}\n",
      o.trial, solved->frames.size(), o.model, solved->calibration.matched_markers,
      1e3 * solved->marker_rms_m, 1e3 * worst, solved->outliers,
      solved->floor ? fmt::format("at z = {:.4f} m, feet at most {:.2f} mm below",
                                  solved->floor_height_m, 1e3 * penetration)
                    : std::string("none"));
  context.out << fmt::format("wrote {}\n", o.output);
  return kExitOk;
}

// The setup's IKTaskSet as solver options: marker weights by name (markers without a task weigh
// 0, as OpenSim leaves them out), coordinate tasks with their default or manual targets.
core::Result<fit::MarkerIkOptions> options_from_setup(const skeleton::OsimModel& model,
                                                      const io::OsimIkSetup& setup) {
  fit::MarkerIkOptions o;
  o.marker_weights.assign(model.markers().size(), 0.0);
  for (const io::OsimMarkerTask& t : setup.tasks.markers) {
    const std::size_t m = model.find_marker(t.name);
    if (t.apply && m < model.markers().size()) o.marker_weights[m] = t.weight;
  }
  for (const io::OsimCoordinateTask& t : setup.tasks.coordinates) {
    const skeleton::OsimCoordinateId c = model.find_coordinate(t.name);
    if (!t.apply || !c.valid() || t.weight <= 0.0) continue;
    if (t.target == io::OsimCoordinateTarget::kFromFile) {
      return core::invalid_argument(fmt::format(
          "the coordinate task of {} takes its values from a file (value_type from_file), which "
          "fit ik does not read; use default_value or manual_value",
          t.name));
    }
    const double target = t.target == io::OsimCoordinateTarget::kManualValue
                              ? t.value
                              : model.coordinates()[c.index()].default_value;
    o.coordinate_tasks.push_back({.coordinate = c, .weight = t.weight, .target = target});
  }
  return o;
}

std::string resolved(const std::string& cli, const std::string& setup_file,
                     const std::string& from_setup) {
  if (!cli.empty()) return cli;
  if (setup_file.empty() || from_setup.empty() || from_setup == "Unassigned") return {};
  return io::osim_setup_path(setup_file, from_setup).string();
}

int run_fit_ik(const FitIkOptions& o, const CommandContext& context) {
  if (lower_extension(o.model) == ".bvh") return run_fit_ik_skeleton(o, context);
  constexpr std::string_view kWho = "kinema fit ik: ";
  std::optional<io::OsimIkSetup> setup;
  if (!o.setup.empty()) {
    auto s = io::read_osim_ik_setup(o.setup);
    if (!s) return fail(context, kWho, s.error());
    setup = std::move(*s);
  }
  const std::string model_file = resolved(o.model, o.setup, setup ? setup->model_file : "");
  const std::string trial_file = resolved(o.trial, o.setup, setup ? setup->marker_file : "");
  const std::string output_file =
      resolved(o.output, o.setup, setup ? setup->output_motion_file : "");
  if (model_file.empty())
    return fail(context, kWho, "no model: give --model or a setup naming one");
  if (trial_file.empty())
    return fail(context, kWho, "no trial: give --trial or a setup naming one");
  if (output_file.empty()) return fail(context, kWho, "no output: give -o or a setup naming one");

  auto model = io::read_osim(model_file);
  if (!model) return fail(context, kWho, model.error());
  auto markers = read_marker_file(trial_file, kWho, context);
  if (!markers) return fail(context, kWho, markers.error());
  const mocap::MarkerTrajectories& trajectories = markers->trajectories();
  if (auto v = trajectories.validate(); !v) return fail(context, kWho, v.error());

  fit::MarkerIkOptions options;
  if (setup) {
    auto from_setup = options_from_setup(*model, *setup);
    if (!from_setup) return fail(context, kWho, from_setup.error());
    options = std::move(*from_setup);
  }
  const std::optional<std::pair<double, double>> time_range =
      setup ? setup->time_range : std::nullopt;

  // The floor: the frames of the range's first second (or of the whole range when shorter).
  const math::Vec3 up = fit::model_up(*model);
  std::string floor_note;
  if (o.floor == "auto") {
    std::size_t first = 0;
    const double slack = 0.5 / trajectories.frame_rate;
    while (first < trajectories.frame_count() && time_range &&
           trajectories.times[first] < time_range->first - slack) {
      ++first;
    }
    const std::size_t end =
        std::min(trajectories.frame_count(),
                 first + std::max<std::size_t>(
                             1, static_cast<std::size_t>(std::lround(trajectories.frame_rate))));
    if (fit::default_floor_contacts(*model).empty()) {
      floor_note = "none (the model has no foot marker)";
    } else if (first < end) {
      auto plane = fit::fit_floor(*model, trajectories, first, end, up);
      if (plane) {
        options.floor = std::move(*plane);
      } else {
        floor_note = "none (no foot marker seen in the first second)";
      }
    }
  } else if (o.floor != "none") {
    double height = 0.0;
    const char* begin = o.floor.data();
    const char* stop = begin + o.floor.size();
    const auto [ptr, ec] = std::from_chars(begin, stop, height);
    if (ec != std::errc{} || ptr != stop || !std::isfinite(height)) {
      return fail(
          context, kWho,
          fmt::format("--floor must be auto, none or a height in metres, not '{}'", o.floor));
    }
    options.floor = fit::FloorPlane{
        .normal = up, .height = height, .contacts = fit::default_floor_contacts(*model)};
    if (options.floor->contacts.empty()) {
      return fail(context, kWho,
                  "--floor: the model has no marker on a foot body (calcn*, toes*, foot*) to keep "
                  "on the floor");
    }
  }

  auto take = fit::solve_marker_ik(*model, trajectories, options, time_range);
  if (!take) return fail(context, kWho, take.error());

  const std::size_t n = model->coordinates().size();
  const std::size_t frames = take->times.size();
  // The coordinates, as OpenSim's IK writes them: degrees for rotational coordinates.
  io::StoTable motion;
  motion.name = "Coordinates";
  motion.in_degrees = true;
  motion.header = {{"DataType", "double"}};
  motion.labels.push_back("time");
  for (const auto& c : model->coordinates()) motion.labels.push_back(c.name);
  motion.values.reserve(frames * (n + 1));
  for (std::size_t i = 0; i < frames; ++i) {
    motion.values.push_back(take->times[i]);
    for (std::size_t c = 0; c < n; ++c) {
      const double v = take->q[i * n + c];
      motion.values.push_back(model->coordinates()[c].motion_type ==
                                      skeleton::OsimMotionType::kRotational
                                  ? math::degrees(v)
                                  : v);
    }
  }
  if (auto w = io::write_sto(output_file, motion); !w) return fail(context, kWho, w.error());
  if (!o.errors.empty()) {
    io::StoTable errors;
    errors.name = "Model Marker Errors from IK";
    errors.labels = {"time", "total_squared_error", "marker_error_RMS", "marker_error_max"};
    for (std::size_t i = 0; i < frames; ++i) {
      const fit::MarkerIkFrame& r = take->reports[i];
      errors.values.insert(errors.values.end(),
                           {take->times[i], r.total_squared_error, r.rms_error, r.max_error});
    }
    if (auto w = io::write_sto(o.errors, errors); !w) return fail(context, kWho, w.error());
  }
  if (!o.marker_locations.empty()) {
    io::StoTable locations;
    locations.name = "Model Marker Locations from IK";
    locations.labels.push_back("time");
    const std::size_t markers_count = model->markers().size();
    for (const auto& m : model->markers()) {
      for (const char* axis : {"_tx", "_ty", "_tz"}) locations.labels.push_back(m.name + axis);
    }
    for (std::size_t i = 0; i < frames; ++i) {
      locations.values.push_back(take->times[i]);
      for (std::size_t m = 0; m < markers_count; ++m) {
        const math::Vec3& p = take->model_markers[i * markers_count + m];
        locations.values.insert(locations.values.end(), {p.x(), p.y(), p.z()});
      }
    }
    if (auto w = io::write_sto(o.marker_locations, locations); !w) {
      return fail(context, kWho, w.error());
    }
  }

  double mean_rms = 0.0;
  double worst_rms = 0.0;
  double worst = 0.0;
  double floor_violation = 0.0;
  std::size_t converged = 0;
  for (const fit::MarkerIkFrame& r : take->reports) {
    mean_rms += r.rms_error;
    worst_rms = std::max(worst_rms, r.rms_error);
    worst = std::max(worst, r.max_error);
    floor_violation = std::max(floor_violation, r.floor_violation);
    converged += r.converged ? 1 : 0;
  }
  mean_rms /= static_cast<double>(frames);
  if (o.json) {
    nlohmann::ordered_json doc;
    doc["model"] = model_file;
    doc["trial"] = trial_file;
    doc["setup"] =
        o.setup.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(o.setup);
    doc["output"] = output_file;
    doc["frames"] = frames;
    doc["time_range_s"] = {take->times.front(), take->times.back()};
    doc["converged_frames"] = converged;
    doc["restarts"] = take->restarts;
    doc["marker_rms_m"] = {{"mean", mean_rms}, {"max", worst_rms}};
    doc["marker_error_max_m"] = worst;
    doc["unmatched_markers"] = take->unmatched_markers;
    if (options.floor) {
      doc["floor"] = {
          {"normal",
           {options.floor->normal.x(), options.floor->normal.y(), options.floor->normal.z()}},
          {"height_m", options.floor->height},
          {"contacts", options.floor->contacts.size()},
          {"max_penetration_m", floor_violation}};
    } else {
      doc["floor"] = nullptr;
    }
    context.out << doc.dump(1) << '\n';
    return kExitOk;
  }
  if (!take->unmatched_markers.empty()) {
    std::string names;
    for (const std::string& s : take->unmatched_markers) names += (names.empty() ? "" : ", ") + s;
    context.err << fmt::format("{}no data for the weighted model markers {}\n", kWho, names);
  }
  context.out << fmt::format(
      "{}: {} frames ({:.3f} to {:.3f} s), {} converged, {} restarts; marker RMS mean {:.2f} mm, "
      "worst frame {:.2f} mm, largest error {:.2f} mm; floor {}\n",
      output_file, frames, take->times.front(), take->times.back(), converged, take->restarts,
      1e3 * mean_rms, 1e3 * worst_rms, 1e3 * worst,
      options.floor
          ? fmt::format("at {:.4f} m ({} contacts, deepest {:.2g} mm)", options.floor->height,
                        options.floor->contacts.size(), 1e3 * floor_violation)
          : (floor_note.empty() ? std::string("none") : floor_note));
  return kExitOk;
}

}  // namespace

void add_fit_commands(CLI::App& app, const CommandContext& context, std::function<int()>& action) {
  // `fit` is shared with the subject calibration (`fit scale`): reuse the group when it exists.
  CLI::App* fit = nullptr;
  for (CLI::App* sub : app.get_subcommands([](CLI::App* a) { return a->get_name() == "fit"; })) {
    fit = sub;
  }
  if (fit == nullptr) {
    fit = app.add_subcommand(
        "fit", "Fitting skeletons (OpenSim models, kinema skeletons) to markers: scale, ik");
    fit->require_subcommand(1);
  }
  add_fit_scale_command(*fit, context, action);
  auto o = std::make_shared<FitIkOptions>();
  CLI::App* ik = fit->add_subcommand(
      "ik",
      "Marker inverse kinematics: per frame, the coordinates that minimise OpenSim's weighted "
      "marker and coordinate-task error, with locks, clamps, couplers and the floor as "
      "constraints; writes OpenSim's .mot (degrees) and optionally the marker errors and the "
      "model's marker locations (.sto)");
  ik->add_option("--model", o->model,
                 ".osim model (overrides the setup's model_file), or a kinema skeleton (.bvh, "
                 "standing at rest) with --marker-set: then the subject is calibrated on the "
                 "trial's first seconds and -o names the fitted figure's .bvh");
  ik->add_option("--model-unit", o->model_unit,
                 "Length unit of a .bvh model: auto, m, cm, mm, in or cmu")
      ->default_val("auto");
  ik->add_option("--marker-set", o->marker_set,
                 "For a .bvh model: a built-in set (minimal, full, plug-in-gait) or a marker set "
                 "JSON file");
  ik->add_option("--calibration-seconds", o->calibration_seconds,
                 "For a .bvh model: the trial's first seconds that calibrate the subject")
      ->default_val(1.0);
  ik->add_option("--trial", o->trial,
                 "Marker trial, .trc or .c3d (overrides the setup's marker_file)");
  ik->add_option("--setup", o->setup,
                 "OpenSim IK setup (Setup_IK.xml): marker and coordinate task weights, time_range, "
                 "files; without it every model marker weighs 1 and the whole trial is solved");
  ik->add_option("-o,--output", o->output,
                 ".mot of the coordinates per frame (overrides the setup's output_motion_file)");
  ik->add_option("--errors", o->errors,
                 ".sto of the marker errors per frame: total_squared_error, marker_error_RMS, "
                 "marker_error_max (metres)");
  ik->add_option("--marker-locations", o->marker_locations,
                 ".sto of every model marker in ground per frame: NAME_tx NAME_ty NAME_tz "
                 "(metres)");
  ik->add_option("--floor", o->floor,
                 "auto (default: a plane at the lowest foot marker of the first second, normal "
                 "against gravity), a height in metres, or none; the model's foot markers stay on "
                 "or above it");
  ik->add_flag("--json", o->json,
               "One JSON summary: model, trial, setup, output, frames, time_range_s, "
               "converged_frames, restarts, marker_rms_m {mean, max}, marker_error_max_m, "
               "unmatched_markers, floor {normal, height_m, contacts, max_penetration_m} or null");
  ik->callback(
      [o, context, &action] { action = [o, context] { return run_fit_ik(*o, context); }; });
}

}  // namespace kinema::cli::detail
