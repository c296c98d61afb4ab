// `kinema bvh info`, `kinema bvh fk` and `kinema convert`.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <ostream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command_support.hpp"
#include "rot_commands.hpp"

#include "kinema/cli/app.hpp"
#include "kinema/io/bvh.hpp"
#include "kinema/io/gltf.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/motion.hpp"

namespace kinema::cli::detail {
namespace {

using skeleton::JointId;

std::string channel_list(const skeleton::Skeleton& s, JointId j) {
  std::string out;
  for (int d = 0; d < s.dof_count(j); ++d) {
    const std::string name = s.dof_name(s.dof_begin(j) + d);
    out += (out.empty() ? "" : " ") + name.substr(name.rfind('/') + 1);
  }
  return out;
}

// --positions add|replace → read options; nullopt (after a one-line error) when neither.
std::optional<io::BvhReadOptions> read_options(const std::string& positions, const char* who,
                                               const CommandContext& context) {
  if (const auto mode = io::parse_bvh_position_channels(positions))
    return io::BvhReadOptions{.position_channels = *mode};
  context.err << who << "--positions must be add or replace, got '" << positions << "'\n";
  return std::nullopt;
}

constexpr const char* kPositionsHelp =
    "Position channels on a joint: add (to the OFFSET, as three.js reads BVH) or replace (the "
    "OFFSET, as Blender reads "
    "files with six channels on every joint)";

struct InfoOptions {
  std::string file;
  bool json = false;
  std::string positions = "add";
};

int run_info(const InfoOptions& options, const CommandContext& context) {
  const auto read = read_options(options.positions, "kinema bvh info: ", context);
  if (!read) return kExitUsage;
  const auto motion = io::read_bvh(options.file, *read);
  if (!motion) {
    context.err << "kinema bvh info: " << motion.error().to_string() << '\n';
    return kExitUsage;
  }
  const skeleton::Skeleton& s = motion->skeleton;
  math::Vec3 lo = math::Vec3::Constant(std::numeric_limits<double>::infinity());
  math::Vec3 hi = -lo;
  std::vector<math::RigidTransform> world(s.joint_count());
  for (std::size_t f = 0; f < motion->frame_count; ++f) {
    skeleton::forward_kinematics(s, motion->frame(f), world);
    for (const auto& w : world) {
      lo = lo.cwiseMin(w.translation);
      hi = hi.cwiseMax(w.translation);
    }
  }
  if (motion->frame_count == 0) lo = hi = math::Vec3::Zero();
  std::size_t sites = 0;
  for (std::size_t k = 0; k < s.joint_count(); ++k)
    sites += s.joint(JointId{static_cast<int>(k)}).is_site ? 1 : 0;
  if (options.json) {
    nlohmann::ordered_json doc;
    doc["file"] = options.file;
    doc["joints"] = s.joint_count() - sites;
    doc["end_sites"] = sites;
    doc["channels"] = s.position_count();
    doc["frames"] = motion->frame_count;
    doc["frame_time"] = motion->frame_time;
    doc["fps"] = 1.0 / motion->frame_time;
    doc["duration"] = motion->duration();
    doc["bounding_box"] = {{"min", {lo.x(), lo.y(), lo.z()}}, {"max", {hi.x(), hi.y(), hi.z()}}};
    nlohmann::ordered_json joints = nlohmann::ordered_json::array();
    for (std::size_t k = 0; k < s.joint_count(); ++k) {
      const JointId j{static_cast<int>(k)};
      nlohmann::ordered_json joint;
      joint["name"] = s.name(j);
      joint["parent"] = s.parent(j).valid() ? nlohmann::ordered_json(s.name(s.parent(j)))
                                            : nlohmann::ordered_json(nullptr);
      joint["end_site"] = s.joint(j).is_site;
      const auto& t = s.joint(j).offset.translation;
      joint["offset"] = {t.x(), t.y(), t.z()};
      nlohmann::ordered_json channels = nlohmann::ordered_json::array();
      for (int d = 0; d < s.dof_count(j); ++d) {
        const std::string name = s.dof_name(s.dof_begin(j) + d);
        channels.push_back(name.substr(name.rfind('/') + 1));
      }
      joint["channels"] = channels;
      joints.push_back(joint);
    }
    doc["joint_list"] = joints;
    context.out << doc.dump(1) << '\n';
    return kExitOk;
  }
  context.out << fmt::format(
      "{}: {} joints + {} end sites, {} channels, {} frames at {} s ({:.6g} fps), {:.6g} s\n",
      options.file, s.joint_count() - sites, sites, s.position_count(), motion->frame_count,
      motion->frame_time, 1.0 / motion->frame_time, motion->duration());
  context.out << fmt::format(
      "bounding box of the joints over all frames: min ({:.6g}, {:.6g}, {:.6g}) max ({:.6g}, "
      "{:.6g}, {:.6g})\n",
      lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z());
  for (std::size_t k = 0; k < s.joint_count(); ++k) {
    const JointId j{static_cast<int>(k)};
    const std::string indent(2 * static_cast<std::size_t>(s.depth(j)), ' ');
    if (s.joint(j).is_site) {
      context.out << indent << s.name(j) << " (end site)\n";
    } else {
      context.out << indent << s.name(j) << ": " << s.dof_count(j) << " channels"
                  << (s.dof_count(j) > 0 ? " " : "") << channel_list(s, j) << '\n';
    }
  }
  return kExitOk;
}

struct FkOptions {
  std::string file;
  std::string frames;
  std::string joints;
  std::string positions = "add";
};

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> parts;
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t comma = std::min(text.find(',', at), text.size());
    parts.push_back(text.substr(at, comma - at));
    at = comma + 1;
  }
  return parts;
}

int run_fk(const FkOptions& options, const CommandContext& context) {
  const char* const who = "kinema bvh fk: ";
  const auto read = read_options(options.positions, who, context);
  if (!read) return kExitUsage;
  const auto motion = io::read_bvh(options.file, *read);
  if (!motion) {
    context.err << who << motion.error().to_string() << '\n';
    return kExitUsage;
  }
  const skeleton::Skeleton& s = motion->skeleton;
  std::vector<std::size_t> frames;
  if (options.frames == "all") {
    for (std::size_t f = 0; f < motion->frame_count; ++f) frames.push_back(f);
  } else {
    for (const std::string& part : split(options.frames)) {
      std::size_t used = 0;
      long long f = -1;
      try {
        f = std::stoll(part, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (part.empty() || used != part.size() || f < 0 ||
          static_cast<std::size_t>(f) >= motion->frame_count) {
        context.err << who << "--frames: '" << part << "' is not a frame index from 0 to "
                    << motion->frame_count - 1 << " (or use all)\n";
        return kExitUsage;
      }
      frames.push_back(static_cast<std::size_t>(f));
    }
  }
  std::vector<JointId> joints;
  if (options.joints.empty()) {
    for (std::size_t k = 0; k < s.joint_count(); ++k) joints.emplace_back(static_cast<int>(k));
  } else {
    for (const std::string& name : split(options.joints)) {
      const JointId j = s.find(name);
      if (!j.valid()) {
        context.err << who << "--joints: there is no joint '" << name
                    << "' (End Sites are <Parent>_End)\n";
        return kExitUsage;
      }
      joints.push_back(j);
    }
  }
  std::vector<math::RigidTransform> world(s.joint_count());
  LineWriter output(context.out);
  output.line("{\"frames\": [");
  for (std::size_t i = 0; i < frames.size(); ++i) {
    skeleton::forward_kinematics(s, motion->frame(frames[i]), world);
    nlohmann::ordered_json joint_map = nlohmann::ordered_json::object();
    for (const JointId j : joints) {
      const auto& w = world[j.index()];
      joint_map[s.name(j)] = {
          {"position", {w.translation.x(), w.translation.y(), w.translation.z()}},
          {"rotation", {w.rotation.w(), w.rotation.x(), w.rotation.y(), w.rotation.z()}}};
    }
    nlohmann::ordered_json frame = {{"frame", frames[i]}, {"joints", joint_map}};
    output.line(frame.dump() + (i + 1 < frames.size() ? "," : ""));
  }
  output.line("]}");
  return kExitOk;
}

struct ConvertOptions {
  std::string input;
  std::string output;
  std::optional<double> scale;
  std::string up = "y";
  std::optional<double> fps;
  int decimals = 6;
  bool lossless = false;
  std::string positions = "add";
  std::string camera;
  bool integer = false;
};

int run_convert(const ConvertOptions& options, const CommandContext& context) {
  const char* const who = "kinema convert: ";
  if (is_marker_file(options.input)) {
    if (options.scale || options.fps || options.up != "y" || !options.camera.empty())
      return fail(context, who, "--scale, --fps, --up and --camera apply to BVH input");
    return run_marker_convert(options.input, options.output, options.integer, context);
  }
  if (lower_extension(options.input) != ".bvh")
    return fail(
        context, who,
        fmt::format("the input must be a .bvh, .c3d or .trc file, got '{}'", options.input));
  if (options.integer) return fail(context, who, "--integer applies to C3D output");
  const std::string out_ext = lower_extension(options.output);
  const bool to_bvh = out_ext == ".bvh";
  const bool to_gltf = out_ext == ".gltf";
  const bool to_glb = out_ext == ".glb";
  if (!to_bvh && !to_gltf && !to_glb)
    return fail(context, who,
                fmt::format("-o must end in .bvh, .gltf or .glb, got '{}'", options.output));
  if (!options.camera.empty() && to_bvh)
    return fail(context, who, "--camera needs a .gltf or .glb output");
  if (options.up != "y" && options.up != "z")
    return fail(context, who, fmt::format("--up must be y or z, got '{}'", options.up));
  const auto read = read_options(options.positions, who, context);
  if (!read) return kExitUsage;
  auto motion = io::read_bvh(options.input, *read);
  if (!motion) return fail(context, who, motion.error());
  skeleton::Motion m = std::move(*motion);
  if (options.scale) {
    auto scaled = skeleton::scale_lengths(m, *options.scale);
    if (!scaled) return fail(context, who, "--scale: " + scaled.error().message);
    m = std::move(*scaled);
  }
  if (options.up == "z") m = skeleton::change_basis(m, skeleton::y_up_to_z_up());
  if (options.fps) {
    auto resampled = skeleton::resample(m, *options.fps);
    if (!resampled) return fail(context, who, "--fps: " + resampled.error().message);
    m = std::move(*resampled);
  }
  core::Result<void> written = core::ok();
  if (to_bvh) {
    written = io::write_bvh(options.output, m,
                            {.decimals = options.decimals, .lossless = options.lossless});
  } else {
    io::GltfWriteOptions gltf{
        .binary = to_glb, .up = options.up == "z" ? io::GltfSourceUp::kZ : io::GltfSourceUp::kY};
    if (!options.camera.empty()) {
      const auto spec = io::read_path_json(options.camera);
      if (!spec) return fail(context, who, spec.error());
      auto camera = io::camera_from_path(*spec, m.frame_time, "path_camera");
      if (!camera) return fail(context, who, "--camera: " + camera.error().message);
      gltf.cameras.push_back(std::move(*camera));
    }
    written = io::write_gltf(options.output, m, gltf);
  }
  if (!written) return fail(context, who, written.error());
  context.out << fmt::format("{}: {} joints, {} frames at {:.6g} fps\n", options.output,
                             m.skeleton.joint_count(), m.frame_count, 1.0 / m.frame_time);
  return kExitOk;
}

}  // namespace

void add_bvh_commands(CLI::App& app, const CommandContext& context, std::function<int()>& action) {
  CLI::App* group = app.add_subcommand(
      "bvh", "BVH motion files: summary, forward kinematics and humanoid roles (docs/io.md)");
  group->require_subcommand(1);
  auto info = std::make_shared<InfoOptions>();
  CLI::App* i = group->add_subcommand("info",
                                      "Joints, channels per joint, frames, frame time, duration "
                                      "and the bounding box of all joints over all frames "
                                      "(file units). --json prints one JSON document.");
  i->add_option("file", info->file, "BVH file")->required();
  i->add_flag("--json", info->json, "Print JSON instead of text");
  i->add_option("--positions", info->positions, kPositionsHelp)->default_val("add");
  i->callback(
      [info, context, &action] { action = [info, context] { return run_info(*info, context); }; });

  auto fk = std::make_shared<FkOptions>();
  CLI::App* f = group->add_subcommand("fk",
                                      "World position (file units) and world rotation [w,x,y,z] of "
                                      "every joint at the given frames, as JSON: "
                                      "{\"frames\": [{\"frame\": 0, \"joints\": {\"Hips\": "
                                      "{\"position\": [x,y,z], \"rotation\": [w,x,y,z]}, ...}}]}. "
                                      "End Sites are included as <Parent>_End.");
  f->add_option("file", fk->file, "BVH file")->required();
  f->add_option("--frames", fk->frames, "Comma-separated 0-based frame indices, or all")
      ->required();
  f->add_option("--joints", fk->joints, "Comma-separated joint names (default: every joint)");
  f->add_option("--positions", fk->positions, kPositionsHelp)->default_val("add");
  f->callback([fk, context, &action] { action = [fk, context] { return run_fk(*fk, context); }; });
  add_bvh_roles_command(*group, context, action);

  auto convert = std::make_shared<ConvertOptions>();
  CLI::App* c = app.add_subcommand("convert",
                                   "Convert a BVH motion to BVH, glTF 2.0 (.gltf + .bin) or binary "
                                   "glTF (.glb): optional unit scaling, up-axis change "
                                   "(BVH is Y-up; --up z turns +Y into +Z) and resampling with "
                                   "slerp. glTF output is in metres when --scale makes "
                                   "file units metres (e.g. --scale 0.01 for centimetres). "
                                   "Marker files convert between C3D and TRC (.c3d or .trc in "
                                   "and out; TRC in the C3D's unit, invalid samples empty).");
  c->add_option("input", convert->input, "BVH, C3D or TRC file")->required();
  c->add_option("-o,--output", convert->output,
                "Output file: .bvh, .gltf or .glb (BVH input); .c3d or .trc (marker input)")
      ->required();
  c->add_flag("--integer", convert->integer, "C3D output: 16-bit integer storage (default: float)");
  c->add_option("--scale", convert->scale, "Multiply every length by S");
  c->add_option("--up", convert->up, "Up axis of the output: y (as BVH) or z")->default_val("y");
  c->add_option("--fps", convert->fps, "Resample to F frames per second (slerp between frames)");
  c->add_option("--decimals", convert->decimals, "BVH output: digits after the decimal point")
      ->default_val(6);
  c->add_flag("--lossless", convert->lossless,
              "BVH output: shortest exact numbers (a lossless round trip)");
  c->add_option("--positions", convert->positions, kPositionsHelp)->default_val("add");
  c->add_option(
      "--camera", convert->camera,
      "glTF output: add a camera flying this path file (docs/path-format.md; its frames: +z "
      "forward, +y up), "
      "sampled at the motion's frame rate over the path's duration, in the output's world");
  c->callback([convert, context, &action] {
    action = [convert, context] { return run_convert(*convert, context); };
  });
}

}  // namespace kinema::cli::detail
