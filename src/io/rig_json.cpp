// kinema's rig JSON (io/rig.hpp): every field of mocap::Camera, quaternions [w, x, y, z].
#include <fmt/format.h>

#include <cmath>

#include "json_reader.hpp"
#include "rig_text.hpp"

#include "kinema/io/rig.hpp"

namespace kinema::io {
namespace {

using core::ErrorCode;
using detail::json;
using mocap::BrownConrady;
using mocap::Camera;
using mocap::Fisheye;
using mocap::Rig;

class RigJsonReader : public detail::JsonReader {
 public:
  using JsonReader::JsonReader;

  core::Result<double> number_field(const json& object, const std::string& p, const char* key,
                                    bool required, double fallback = 0.0) const {
    if (!object.contains(key)) {
      if (required) return fail(p, fmt::format("missing field \"{}\"", key));
      return fallback;
    }
    return number(object[key], p + "/" + key);
  }

  core::Result<Camera> camera(const json& j, const std::string& p) const {
    if (!j.is_object()) return fail(p, fmt::format("a camera is an object, found {}", describe(j)));
    if (auto e =
            only(j, p, {"name", "width", "height", "intrinsics", "distortion", "cam_from_world"}))
      return *e;
    Camera c;
    for (const char* key : {"name", "width", "height", "intrinsics", "cam_from_world"})
      if (!j.contains(key)) return fail(p, fmt::format("missing field \"{}\"", key));
    KINEMA_GET(name, string(j["name"], p + "/name"));
    if (name->empty()) return fail(p + "/name", "a camera name must not be empty");
    c.name = *name;
    KINEMA_GET(width, pixel_count(j["width"], p + "/width"));
    KINEMA_GET(height, pixel_count(j["height"], p + "/height"));
    c.width = *width;
    c.height = *height;

    const json& in = j["intrinsics"];
    const std::string ip = p + "/intrinsics";
    if (!in.is_object())
      return fail(ip, fmt::format("intrinsics are an object, found {}", describe(in)));
    if (auto e = only(in, ip, {"fx", "fy", "cx", "cy", "skew"})) return *e;
    KINEMA_GET(fx, number_field(in, ip, "fx", true));
    KINEMA_GET(fy, number_field(in, ip, "fy", true));
    KINEMA_GET(cx, number_field(in, ip, "cx", true));
    KINEMA_GET(cy, number_field(in, ip, "cy", true));
    KINEMA_GET(skew, number_field(in, ip, "skew", false));
    c.intrinsics = {.fx = *fx, .fy = *fy, .cx = *cx, .cy = *cy, .skew = *skew};

    if (j.contains("distortion")) {
      const json& d = j["distortion"];
      const std::string dp = p + "/distortion";
      if (!d.is_object())
        return fail(dp, fmt::format("a distortion is an object, found {}", describe(d)));
      if (!d.contains("model")) return fail(dp, "missing field \"model\"");
      KINEMA_GET(model, string(d["model"], dp + "/model"));
      if (*model == "brown_conrady") {
        if (auto e = only(d, dp, {"model", "k1", "k2", "p1", "p2", "k3"})) return *e;
        BrownConrady b;
        KINEMA_GET(k1, number_field(d, dp, "k1", false));
        KINEMA_GET(k2, number_field(d, dp, "k2", false));
        KINEMA_GET(p1, number_field(d, dp, "p1", false));
        KINEMA_GET(p2, number_field(d, dp, "p2", false));
        KINEMA_GET(k3, number_field(d, dp, "k3", false));
        b = {.k1 = *k1, .k2 = *k2, .p1 = *p1, .p2 = *p2, .k3 = *k3};
        c.distortion = b;
      } else if (*model == "fisheye") {
        if (auto e = only(d, dp, {"model", "k1", "k2", "k3", "k4"})) return *e;
        KINEMA_GET(k1, number_field(d, dp, "k1", false));
        KINEMA_GET(k2, number_field(d, dp, "k2", false));
        KINEMA_GET(k3, number_field(d, dp, "k3", false));
        KINEMA_GET(k4, number_field(d, dp, "k4", false));
        c.distortion = Fisheye{.k1 = *k1, .k2 = *k2, .k3 = *k3, .k4 = *k4};
      } else {
        return fail(
            dp + "/model",
            fmt::format("unknown distortion model '{}'; use brown_conrady or fisheye", *model));
      }
    }

    const json& pose = j["cam_from_world"];
    const std::string pp = p + "/cam_from_world";
    if (!pose.is_object())
      return fail(pp, fmt::format("cam_from_world is an object, found {}", describe(pose)));
    if (auto e = only(pose, pp, {"rotation", "translation"})) return *e;
    if (!pose.contains("rotation")) return fail(pp, "missing field \"rotation\"");
    if (!pose.contains("translation")) return fail(pp, "missing field \"translation\"");
    const json& r = pose["rotation"];
    if (!r.is_array() || r.size() != 4)
      return fail(pp + "/rotation",
                  fmt::format("expected a quaternion [w, x, y, z], found {}", describe(r)));
    double q[4];
    for (std::size_t k = 0; k < 4; ++k) {
      KINEMA_GET(v, number(r[k], fmt::format("{}/rotation/{}", pp, k)));
      q[k] = *v;
    }
    math::Quat rotation(q[0], q[1], q[2], q[3]);
    const double norm = rotation.norm();
    if (!(std::abs(norm - 1.0) <= 1e-6))
      return fail(pp + "/rotation", fmt::format("the quaternion is not unit (norm {:.9g})", norm));
    rotation.normalize();
    KINEMA_GET(t, vec3(pose["translation"], pp + "/translation"));
    c.cam_from_world = {rotation, *t};
    return c;
  }

  core::Result<Rig> rig(const json& j) const {
    if (!j.is_object())
      return fail("", fmt::format("a rig is an object with \"cameras\", found {}", describe(j)));
    if (auto e = only(j, "", {"cameras", "format", "version"})) return *e;
    if (!j.contains("cameras")) return fail("", "missing field \"cameras\"");
    const json& cams = j["cameras"];
    if (!cams.is_array() || cams.empty())
      return fail("/cameras",
                  fmt::format("expected a non-empty array of cameras, found {}", describe(cams)));
    Rig out;
    for (std::size_t i = 0; i < cams.size(); ++i) {
      KINEMA_GET(c, camera(cams[i], fmt::format("/cameras/{}", i)));
      out.cameras.push_back(std::move(*c));
    }
    KINEMA_GET(checked, detail::check_cameras(out, [&](std::size_t i) {
                 return locate_json_pointer(text_, fmt::format("/cameras/{}", i), file_);
               }));
    return out;
  }
};

}  // namespace

core::Result<Rig> parse_rig_json(std::string_view text, std::string_view name) {
  auto document = detail::parse_json_document(text, name);
  if (!document) return document.error();
  return RigJsonReader(text, name).rig(*document);
}

core::Result<std::string> format_rig_json(const Rig& rig) {
  KINEMA_TRY(rig.validate());
  json cams = json::array();
  for (const Camera& c : rig.cameras) {
    json cam;
    cam["name"] = c.name;
    cam["width"] = c.width;
    cam["height"] = c.height;
    const mocap::Intrinsics& k = c.intrinsics;
    cam["intrinsics"] = {{"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}, {"skew", k.skew}};
    if (const auto* b = std::get_if<BrownConrady>(&c.distortion)) {
      cam["distortion"] = {{"model", "brown_conrady"},
                           {"k1", b->k1},
                           {"k2", b->k2},
                           {"p1", b->p1},
                           {"p2", b->p2},
                           {"k3", b->k3}};
    } else {
      const auto& f = std::get<Fisheye>(c.distortion);
      cam["distortion"] = {
          {"model", "fisheye"}, {"k1", f.k1}, {"k2", f.k2}, {"k3", f.k3}, {"k4", f.k4}};
    }
    const math::Quat& q = c.cam_from_world.rotation;
    const math::Vec3& t = c.cam_from_world.translation;
    cam["cam_from_world"] = {{"rotation", {q.w(), q.x(), q.y(), q.z()}},
                             {"translation", {t.x(), t.y(), t.z()}}};
    cams.push_back(std::move(cam));
  }
  json doc;
  doc["format"] = "kinema-rig";
  doc["version"] = 1;
  doc["cameras"] = std::move(cams);
  return doc.dump(2) + "\n";
}

}  // namespace kinema::io
