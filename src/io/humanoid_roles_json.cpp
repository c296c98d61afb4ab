#include "kinema/io/humanoid_roles_json.hpp"

#include <array>
#include <optional>

#include "json_reader.hpp"

#include "kinema/core/file.hpp"

namespace kinema::io {
namespace {

using detail::json;
using skeleton::HumanoidRole;

class RoleReader : public detail::JsonReader {
 public:
  using JsonReader::JsonReader;

  core::Result<skeleton::RoleOverrides> document(const json& j) const {
    if (!j.is_object())
      return fail(
          "", fmt::format("a role file is an object (role → joint name), found {}", describe(j)));
    if (!j.contains("roles")) return roles(j, "");
    if (auto e = only(j, "", {"roles", "found_by"})) return *e;
    if (j.contains("found_by")) {
      const json& f = j["found_by"];
      if (!f.is_object())
        return fail("/found_by", fmt::format("expected an object, found {}", describe(f)));
      for (const auto& [role, source] : f.items()) {
        const std::string at = "/found_by/" + role;
        if (auto r = skeleton::parse_humanoid_role(role); !r) return fail(at, r.error().message);
        KINEMA_GET(s, enumeration<skeleton::RoleSource>(source, at, skeleton::parse_role_source));
      }
    }
    const json& r = j["roles"];
    if (!r.is_object())
      return fail("/roles", fmt::format("expected an object, found {}", describe(r)));
    return roles(r, "/roles");
  }

 private:
  core::Result<skeleton::RoleOverrides> roles(const json& j, const std::string& pointer) const {
    skeleton::RoleOverrides out;
    for (const auto& [key, value] : j.items()) {
      const std::string at = pointer + "/" + key;
      auto role = skeleton::parse_humanoid_role(key);
      if (!role) return fail(at, role.error().message);
      if (value.is_null()) {
        out.roles.emplace_back(*role, std::nullopt);
        continue;
      }
      KINEMA_GET(joint, string(value, at));
      if (joint->empty())
        return fail(at, "a joint name must not be empty (null marks a role absent)");
      out.roles.emplace_back(*role, std::move(*joint));
    }
    return out;
  }
};

}  // namespace

core::Result<skeleton::RoleOverrides> parse_role_overrides_json(std::string_view text,
                                                                std::string_view name) {
  KINEMA_GET(document, detail::parse_json_document(text, name));
  return RoleReader(text, name).document(*document);
}

core::Result<skeleton::RoleOverrides> read_role_overrides_json(const std::filesystem::path& file) {
  KINEMA_GET(text, core::read_file(file));
  return parse_role_overrides_json(*text, file.string());
}

std::string format_humanoid_map_json(const skeleton::HumanoidMap& map,
                                     const skeleton::Skeleton& skeleton) {
  nlohmann::ordered_json roles = nlohmann::ordered_json::object();
  nlohmann::ordered_json found_by = nlohmann::ordered_json::object();
  for (HumanoidRole r : skeleton::humanoid_roles()) {
    const std::string key(to_string(r));
    roles[key] = map[r].valid() ? nlohmann::ordered_json(skeleton.name(map[r]))
                                : nlohmann::ordered_json(nullptr);
    found_by[key] = std::string(to_string(map.source(r)));
  }
  nlohmann::ordered_json doc;
  doc["roles"] = roles;
  doc["found_by"] = found_by;
  return doc.dump(1, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

std::string format_role_overrides_json(const skeleton::RoleOverrides& overrides) {
  std::array<std::optional<std::optional<std::string>>, skeleton::kHumanoidRoleCount> last{};
  for (const auto& [role, joint] : overrides.roles)
    last[static_cast<std::size_t>(role)].emplace(joint);
  nlohmann::ordered_json doc = nlohmann::ordered_json::object();
  for (HumanoidRole r : skeleton::humanoid_roles()) {
    const auto& entry = last[static_cast<std::size_t>(r)];
    if (!entry) continue;
    doc[std::string(to_string(r))] =
        *entry ? nlohmann::ordered_json(**entry) : nlohmann::ordered_json(nullptr);
  }
  return doc.dump(1, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

}  // namespace kinema::io
