// `kinema osim info`: what an OpenSim model holds — bodies, joints, coordinates with their ranges,
// markers (io/osim.hpp; docs/cli.md, docs/skeleton.md).
#include <fmt/format.h>

#include <array>
#include <cmath>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command_support.hpp"
#include "mocap_commands.hpp"
#include "rot_commands.hpp"

#include "kinema/cli/app.hpp"
#include "kinema/io/osim.hpp"
#include "kinema/skeleton/osim_model.hpp"

namespace kinema::cli::detail {
namespace {

struct OsimInfoOptions {
  std::string file;
  bool json = false;
};

// A range end for JSON: a number, or null when unbounded.
nlohmann::ordered_json bound(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

// "rotation1 hip_flexion_r about (0, 0, 1) by LinearFunction" and the like.
std::string describe_axis(const skeleton::OsimModel& model, const skeleton::OsimTransformAxis& a) {
  const std::string driver =
      a.coordinate.valid() ? model.coordinates()[a.coordinate.index()].name : std::string("-");
  return fmt::format("{} ({:.4g}, {:.4g}, {:.4g}) {}{}", driver, a.axis.x(), a.axis.y(), a.axis.z(),
                     skeleton::osim_function_name(a.function),
                     a.function.multiplier ? fmt::format(" x {:.6g}", a.function.scale) : "");
}

constexpr std::array<const char*, 6> kAxisNames = {"rotation1",    "rotation2",    "rotation3",
                                                   "translation1", "translation2", "translation3"};

int run_osim_info(const OsimInfoOptions& o, const CommandContext& context) {
  constexpr std::string_view kWho = "kinema osim info: ";
  const auto model = io::read_osim(o.file);
  if (!model) return fail(context, kWho, model.error());
  const auto frame_body = [&](skeleton::OsimFrameId f) -> const std::string& {
    return model->bodies()[model->frames()[f.index()].body.index()].name;
  };
  double mass = 0.0;
  for (const auto& b : model->bodies()) mass += b.mass;
  if (o.json) {
    nlohmann::ordered_json doc;
    doc["file"] = o.file;
    doc["name"] = model->name();
    doc["mass_kg"] = mass;
    nlohmann::ordered_json bodies = nlohmann::ordered_json::array();
    for (const auto& b : model->bodies()) {
      bodies.push_back(
          {{"name", b.name},
           {"mass_kg", b.mass},
           {"mass_center_m", {b.mass_center.x(), b.mass_center.y(), b.mass_center.z()}}});
    }
    doc["bodies"] = bodies;
    nlohmann::ordered_json joints = nlohmann::ordered_json::array();
    for (const auto& j : model->joints()) {
      nlohmann::ordered_json coordinates = nlohmann::ordered_json::array();
      for (auto c : j.coordinates) coordinates.push_back(model->coordinates()[c.index()].name);
      nlohmann::ordered_json axes = nlohmann::ordered_json::array();
      for (std::size_t a = 0; a < 6; ++a) {
        const auto& t = j.transform[a];
        axes.push_back({{"name", kAxisNames[a]},
                        {"axis", {t.axis.x(), t.axis.y(), t.axis.z()}},
                        {"coordinate", t.coordinate.valid()
                                           ? nlohmann::ordered_json(
                                                 model->coordinates()[t.coordinate.index()].name)
                                           : nlohmann::ordered_json(nullptr)},
                        {"function", skeleton::osim_function_name(t.function)},
                        {"scale", t.function.scale}});
      }
      joints.push_back({{"name", j.name},
                        {"type", skeleton::to_string(j.type)},
                        {"parent", frame_body(j.parent_frame)},
                        {"child", frame_body(j.child_frame)},
                        {"coordinates", coordinates},
                        {"spatial_transform", axes}});
    }
    doc["joints"] = joints;
    nlohmann::ordered_json coordinates = nlohmann::ordered_json::array();
    for (const auto& c : model->coordinates()) {
      coordinates.push_back({{"name", c.name},
                             {"joint", model->joints()[c.joint].name},
                             {"motion", skeleton::to_string(c.motion_type)},
                             {"default", c.default_value},
                             {"range", {bound(c.range.lower), bound(c.range.upper)}},
                             {"clamped", c.clamped},
                             {"locked", c.locked}});
    }
    doc["coordinates"] = coordinates;
    nlohmann::ordered_json couplers = nlohmann::ordered_json::array();
    for (const auto& k : model->couplers()) {
      couplers.push_back({{"name", k.name},
                          {"independent", model->coordinates()[k.independent.index()].name},
                          {"dependent", model->coordinates()[k.dependent.index()].name},
                          {"function", skeleton::osim_function_name(k.function)},
                          {"enforced", k.enforced}});
    }
    doc["couplers"] = couplers;
    nlohmann::ordered_json markers = nlohmann::ordered_json::array();
    for (const auto& m : model->markers()) {
      markers.push_back({{"name", m.name},
                         {"frame", model->frames()[m.frame.index()].path},
                         {"body", frame_body(m.frame)},
                         {"location_m", {m.location.x(), m.location.y(), m.location.z()}},
                         {"fixed", m.fixed}});
    }
    doc["markers"] = markers;
    context.out << doc.dump(1) << '\n';
    return kExitOk;
  }
  context.out << fmt::format(
      "{}: model '{}', {} bodies (ground included, {:.3f} kg), {} joints, {} coordinates, {} "
      "couplers, {} markers\n",
      o.file, model->name(), model->bodies().size(), mass, model->joints().size(),
      model->coordinates().size(), model->couplers().size(), model->markers().size());
  context.out << "bodies:\n";
  for (const auto& b : model->bodies())
    context.out << fmt::format("  {:<16} {:>9.4f} kg\n", b.name, b.mass);
  context.out << "joints:\n";
  for (const auto& j : model->joints()) {
    context.out << fmt::format("  {:<16} {:<14} {} -> {}\n", j.name, skeleton::to_string(j.type),
                               frame_body(j.parent_frame), frame_body(j.child_frame));
    if (j.type != skeleton::OsimJointType::kCustom) continue;
    for (std::size_t a = 0; a < 6; ++a) {
      const auto& t = j.transform[a];
      if (!t.coordinate.valid() && skeleton::value(t.function, 0.0) == 0.0) continue;
      context.out << fmt::format("    {:<13} {}\n", kAxisNames[a], describe_axis(*model, t));
    }
  }
  context.out << "coordinates:\n";
  for (const auto& c : model->coordinates()) {
    const bool angle = c.motion_type == skeleton::OsimMotionType::kRotational;
    const auto shown = [angle](double v) {
      return angle ? fmt::format("{:.2f} deg", math::degrees(v)) : fmt::format("{:.4f} m", v);
    };
    context.out << fmt::format("  {:<18} {:<13} [{}, {}] default {}{}{}\n", c.name,
                               skeleton::to_string(c.motion_type), shown(c.range.lower),
                               shown(c.range.upper), shown(c.default_value),
                               c.clamped ? " clamped" : "", c.locked ? " locked" : "");
  }
  for (const auto& k : model->couplers()) {
    context.out << fmt::format("coupler {}: {} = {:.6g} x {}({})\n", k.name,
                               model->coordinates()[k.dependent.index()].name, k.scale_factor,
                               skeleton::osim_function_name(k.function),
                               model->coordinates()[k.independent.index()].name);
  }
  context.out << "markers:\n";
  for (const auto& m : model->markers()) {
    context.out << fmt::format("  {:<16} {:<28} ({:.4f}, {:.4f}, {:.4f}) m{}\n", m.name,
                               model->frames()[m.frame.index()].path, m.location.x(),
                               m.location.y(), m.location.z(), m.fixed ? " fixed" : "");
  }
  return kExitOk;
}

}  // namespace

void add_osim_commands(CLI::App& app, const CommandContext& context, std::function<int()>& action) {
  CLI::App* osim = app.add_subcommand("osim", "OpenSim models (.osim, format 4.x)");
  osim->require_subcommand(1);
  auto o = std::make_shared<OsimInfoOptions>();
  CLI::App* i = osim->add_subcommand(
      "info",
      "Bodies (mass), joints (type, parent -> child, a CustomJoint's driven axes with their "
      "coordinate and function), coordinates (motion type, range, default, clamped, locked), "
      "couplers and markers (frame, location) of an OpenSim model");
  i->add_option("model", o->file, ".osim file (OpenSim 4.x)")->required();
  i->add_flag("--json", o->json,
              "One JSON document: file, name, mass_kg, bodies [{name, mass_kg, mass_center_m}], "
              "joints [{name, type, parent, child, coordinates, spatial_transform [{name, axis, "
              "coordinate, function, scale}]}], coordinates [{name, joint, motion, default, "
              "range [lower, upper] (null: unbounded), clamped, locked}], couplers [{name, "
              "independent, dependent, function, enforced}], markers [{name, frame, body, "
              "location_m, fixed}]; radians and metres");
  i->callback(
      [o, context, &action] { action = [o, context] { return run_osim_info(*o, context); }; });
}

}  // namespace kinema::cli::detail
