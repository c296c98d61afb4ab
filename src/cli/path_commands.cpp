// `kinema path frames` and `kinema path surface`.
#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <optional>
#include <ostream>

#include <CLI/CLI.hpp>

#include "command_support.hpp"
#include "rot_commands.hpp"

#include "kinema/cli/app.hpp"
#include "kinema/io/mesh.hpp"
#include "kinema/io/path_json.hpp"
#include "kinema/path/surface_path.hpp"

namespace kinema::cli::detail {
namespace {

struct FramesOptions {
  std::string path;
  int samples = 100;
};

// Shortest round-trip decimal form; JSON has no NaN or infinity (never produced here).
std::string number(double x) { return fmt::format("{}", x); }

int run_frames(const FramesOptions& options, const CommandContext& context) {
  if (options.samples < 2) {
    context.err << "kinema path frames: --samples must be at least 2, got " << options.samples
                << '\n';
    return kExitUsage;
  }
  const auto spec = io::read_path_json(options.path);
  if (!spec) {
    context.err << "kinema path frames: " << spec.error().to_string() << '\n';
    return kExitUsage;
  }
  const auto frames = io::sample_frames(*spec, static_cast<std::size_t>(options.samples));
  if (!frames) {
    context.err << "kinema path frames: " << frames.error().message << '\n';
    return kExitUsage;
  }
  LineWriter output(context.out);
  for (const path::PathFrame& f : *frames) {
    std::string flags;
    for (std::string_view name : io::frame_flag_names(f.flags))
      flags += fmt::format("{}\"{}\"", flags.empty() ? "" : ",", name);
    const math::Quat& q = f.rotation;
    output.line(fmt::format(
        "{{\"s\": {}, \"u\": {}, \"position\": [{},{},{}], \"rotation\": [{},{},{},{}], \"flags\": "
        "[{}]}}",
        number(f.s), number(f.u), number(f.position.x()), number(f.position.y()),
        number(f.position.z()), number(q.w()), number(q.x()), number(q.y()), number(q.z()), flags));
  }
  return kExitOk;
}

struct SurfaceOptions {
  std::string mesh;
  std::string from, to;
  std::string method = "geodesic";
};

std::string json_vec(const math::Vec3& v) {
  return fmt::format("[{},{},{}]", number(v.x()), number(v.y()), number(v.z()));
}

int run_surface(const SurfaceOptions& options, const CommandContext& context) {
  const char* const who = "kinema path surface: ";
  const auto from = parse_point(options.from, "--from must be three numbers x,y,z");
  if (!from) return fail(context, who, from.error());
  const auto to = parse_point(options.to, "--to must be three numbers x,y,z");
  if (!to) return fail(context, who, to.error());
  const auto parsed = path::parse_surface_method(options.method);
  if (!parsed) {
    context.err << who << "--method must be plane, valley or geodesic, got '" << options.method
                << "'\n";
    return kExitUsage;
  }
  const path::SurfaceMethod method = *parsed;
  const auto mesh = io::read_mesh(options.mesh);
  if (!mesh) {
    context.err << who << mesh.error().to_string() << '\n';
    return kExitUsage;
  }
  const auto result = path::surface_path(*mesh, *from, *to, method);
  if (!result) {
    context.err << who << result.error().message << '\n';
    return kExitFailure;
  }
  const auto rotations = path::surface_path_rotations(*result);
  LineWriter output(context.out);
  for (std::size_t i = 0; i < result->points.size(); ++i) {
    const path::SurfacePathPoint& p = result->points[i];
    const math::Quat& q = rotations[i];
    output.line(
        fmt::format("{{\"s\": {}, \"position\": {}, \"normal\": {}, \"rotation\": [{},{},{},{}]}}",
                    number(p.s), json_vec(p.position), json_vec(p.normal), number(q.w()),
                    number(q.x()), number(q.y()), number(q.z())));
  }
  output.line(fmt::format(
      "{{\"length\": {}, \"points\": {}, \"method\": \"{}\", \"from_snap\": {}, \"to_snap\": {}}}",
      number(result->length), result->points.size(), path::to_string(method),
      number(result->from_snap), number(result->to_snap)));
  return kExitOk;
}

}  // namespace

void add_path_commands(CLI::App& app, const CommandContext& context, std::function<int()>& action) {
  CLI::App* group = app.add_subcommand(
      "path", "Paths: oriented frames along curves (docs/path-format.md) and paths on surfaces");
  group->require_subcommand(1);
  auto frames = std::make_shared<FramesOptions>();
  CLI::App* f = group->add_subcommand(
      "frames",
      "Sample a path file and print one JSON object per line: {\"s\": <arc length>, \"u\": "
      "<parameter>, "
      "\"position\": [x,y,z], \"rotation\": [w,x,y,z], \"flags\": [...]} (rotation = "
      "world_from_body: "
      "+z forward, +y up; flags: straight, curvature_jump, flip, no_tangent, view_along_up, "
      "coi_at_camera, "
      "speed_limited). Samples are evenly spread in time over the file's speed profile.");
  f->add_option("path", frames->path, "Path JSON file")->required();
  f->add_option("--samples", frames->samples, "Number of frames N (≥ 2)")->default_val(100);
  f->callback([frames, context, &action] {
    action = [frames, context] { return run_frames(*frames, context); };
  });

  auto surface = std::make_shared<SurfaceOptions>();
  CLI::App* s = group->add_subcommand(
      "surface",
      "A path on a triangle mesh from one point to another (both snapped onto the mesh). Prints "
      "one JSON "
      "object per point: {\"s\": <arc length>, \"position\": [x,y,z], \"normal\": [x,y,z], "
      "\"rotation\": "
      "[w,x,y,z]} (rotation = world_from_body: +z along the travel, +y along the normal), then "
      "{\"length\": <total>, \"points\": N, \"method\": ..., \"from_snap\": d, \"to_snap\": d}. "
      "Methods: plane "
      "(the slice by the plane through both points containing their mean normal), valley (a walk "
      "towards "
      "the end bent downhill, world +z up), geodesic (the shortest path on the mesh). Exit status "
      "1 when "
      "the method finds no path.");
  s->add_option("mesh", surface->mesh, "Mesh file, .obj or .ply (metres)")->required();
  s->add_option("--from", surface->from, "Start point x,y,z")->required();
  s->add_option("--to", surface->to, "End point x,y,z")->required();
  s->add_option("--method", surface->method, "plane | valley | geodesic")->default_val("geodesic");
  s->callback([surface, context, &action] {
    action = [surface, context] { return run_surface(*surface, context); };
  });
}

}  // namespace kinema::cli::detail
