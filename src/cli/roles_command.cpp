// `kinema bvh roles`: which joint of a BVH skeleton plays which humanoid role, and how it was found
// (skeleton/humanoid.hpp; docs/cli.md, docs/skeleton.md).
#include <fmt/format.h>

#include <array>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "command_support.hpp"
#include "rot_commands.hpp"

#include "kinema/cli/app.hpp"
#include "kinema/io/bvh.hpp"
#include "kinema/io/humanoid_roles_json.hpp"
#include "kinema/skeleton/humanoid.hpp"

namespace kinema::cli::detail {
namespace {

struct RolesOptions {
  std::string file;
  bool json = false;
  std::string roles;
  std::string positions = "add";
};

int run_roles(const RolesOptions& o, const CommandContext& context) {
  const char* who = "kinema bvh roles: ";
  auto mode = io::parse_bvh_position_channels(o.positions);
  if (!mode) return fail(context, who, "--positions: " + mode.error().message);
  auto motion = io::read_bvh(o.file, {.position_channels = *mode});
  if (!motion) return fail(context, who, motion.error());
  skeleton::RoleOverrides overrides;
  if (!o.roles.empty()) {
    auto read = io::read_role_overrides_json(o.roles);
    if (!read) return fail(context, who, read.error());
    overrides = std::move(*read);
  }
  auto map = skeleton::map_humanoid(*motion, overrides);
  if (!map) return fail(context, who, o.file + ": " + map.error().message);
  if (o.json) {
    context.out << io::format_humanoid_map_json(*map, motion->skeleton);
    return kExitOk;
  }
  std::array<int, 4> count{};
  for (skeleton::HumanoidRole r : skeleton::humanoid_roles())
    ++count[static_cast<std::size_t>(map->source(r))];
  context.out << fmt::format(
      "{}: {} roles, {} by name, {} by structure, {} by override, {} absent\n", o.file,
      skeleton::kHumanoidRoleCount, count[0], count[1], count[2], count[3]);
  for (skeleton::HumanoidRole r : skeleton::humanoid_roles()) {
    const skeleton::JointId j = (*map)[r];
    context.out << fmt::format("{:<16}{:<28}{}\n", to_string(r),
                               j.valid() ? motion->skeleton.name(j) : std::string("-"),
                               to_string(map->source(r)));
  }
  return kExitOk;
}

}  // namespace

void add_bvh_roles_command(CLI::App& bvh, const CommandContext& context,
                           std::function<int()>& action) {
  auto o = std::make_shared<RolesOptions>();
  CLI::App* r = bvh.add_subcommand(
      "roles",
      "Which joint plays each humanoid role (pelvis, spine, chest, neck, head, head_top, and per "
      "side clavicle, shoulder, elbow, wrist, finger, hip, knee, ankle, toe), found by name or by "
      "structure (docs/skeleton.md). --json prints {\"roles\": {\"left_hip\": \"LeftUpLeg\", ...}, "
      "\"found_by\": {\"left_hip\": \"name\", ...}}, which --roles reads back.");
  r->add_option("file", o->file, "BVH file")->required();
  r->add_flag("--json", o->json, "Print JSON instead of text");
  r->add_option("--roles", o->roles,
                "Role file: JSON role → joint name (null: absent), applied over what was found");
  r->add_option("--positions", o->positions,
                "Position channels on a joint: add (to the OFFSET) or replace (the OFFSET)")
      ->default_val("add");
  r->callback([o, context, &action] { action = [o, context] { return run_roles(*o, context); }; });
}

}  // namespace kinema::cli::detail
