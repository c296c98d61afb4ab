#include "kinema/io/osim.hpp"

#include <fast_float/fast_float.h>
#include <fmt/format.h>
#include <tinyxml2.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <map>
#include <optional>
#include <span>

#include "osim_xml.hpp"

#include "kinema/core/file.hpp"
#include "kinema/math/euler.hpp"

namespace kinema::io {
namespace {

using core::ErrorCode;
using detail::describe;
using detail::resolve_path;
using detail::text_of;
using detail::trim;
using detail::words;
using skeleton::OsimBodyId;
using skeleton::OsimCoordinateId;
using skeleton::OsimFrameId;
using skeleton::OsimFunction;
using tinyxml2::XMLElement;

constexpr int kFirstVersion3 = 30000;
constexpr int kFirstVersion4 = 40000;

// A PhysicalOffsetFrame before resolution onto its body.
struct FrameDef {
  std::string name;
  std::string path;
  std::string parent_path;  // resolved
  math::RigidTransform parent_from_frame;
  const XMLElement* element;
};

class Reader : public detail::XmlReader {
 public:
  using XmlReader::XmlReader;

  // translation + orientation (body-fixed X-Y-Z) of an offset frame.
  core::Result<math::RigidTransform> offset(const XMLElement* e) const {
    auto t = child_numbers(e, "translation", 3, {0, 0, 0});
    if (!t) return t.error();
    auto o = child_numbers(e, "orientation", 3, {0, 0, 0});
    if (!o) return o.error();
    static const math::EulerConvention kBodyXyz = *math::parse_euler_convention("XYZ");
    return math::RigidTransform{
        math::quat_from_euler(math::Vec3((*o)[0], (*o)[1], (*o)[2]), kBodyXyz),
        math::Vec3((*t)[0], (*t)[1], (*t)[2])};
  }

  // A 3.x joint's frame: location `where` and body-fixed X-Y-Z `how` of the joint element.
  core::Result<math::RigidTransform> offset_3x(const XMLElement* e, const char* where,
                                               const char* how) const {
    auto t = child_numbers(e, where, 3, {0, 0, 0});
    if (!t) return t.error();
    auto o = child_numbers(e, how, 3, {0, 0, 0});
    if (!o) return o.error();
    static const math::EulerConvention kBodyXyz = *math::parse_euler_convention("XYZ");
    return math::RigidTransform{
        math::quat_from_euler(math::Vec3((*o)[0], (*o)[1], (*o)[2]), kBodyXyz),
        math::Vec3((*t)[0], (*t)[1], (*t)[2])};
  }

  core::Result<OsimFunction> function(const XMLElement* e, std::string_view context,
                                      int depth = 0) const;
};

// The function element among `parent`'s children: the first child that is not one of the
// `properties` (a TransformAxis' <coordinates> and <axis>), looking inside OpenSim 3.x's
// <function> wrapper. An unknown function type is found too, and refused by Reader::function.
const XMLElement* function_child(const XMLElement* parent,
                                 std::initializer_list<std::string_view> properties = {}) {
  for (const XMLElement* c = parent->FirstChildElement(); c != nullptr;
       c = c->NextSiblingElement()) {
    const std::string_view tag = c->Name();
    if (std::find(properties.begin(), properties.end(), tag) != properties.end()) continue;
    if (tag == "function") return function_child(c);
    return c;
  }
  return nullptr;
}

std::string text_of_child(const XMLElement* parent, const char* tag) {
  const XMLElement* e = parent->FirstChildElement(tag);
  return e != nullptr ? text_of(e) : std::string();
}

core::Result<OsimFunction> Reader::function(const XMLElement* e, std::string_view context,
                                            int depth) const {
  const std::string_view tag = e->Name();
  const std::string where = fmt::format("<{}> of {}", tag, context);
  if (depth > 16)
    return error(e, ErrorCode::kParse, fmt::format("{} nests functions too deeply", where));
  OsimFunction f;
  if (tag == "Constant") {
    auto v = child_number(e, "value", 0.0);
    if (!v) return v.error();
    f.shape = skeleton::OsimConstant{*v};
  } else if (tag == "LinearFunction") {
    auto c = child_numbers(e, "coefficients", 2, {1.0, 0.0});
    if (!c) return c.error();
    f.shape = skeleton::OsimLinear{(*c)[0], (*c)[1]};
  } else if (tag == "PolynomialFunction") {
    const XMLElement* c = e->FirstChildElement("coefficients");
    std::vector<double> coefficients{1.0};  // OpenSim's default: the constant 1
    if (c != nullptr) {
      auto v = numbers(c, where);
      if (!v) return v.error();
      if (v->empty())
        return error(c, ErrorCode::kParse, fmt::format("{} has no coefficients", where));
      coefficients = std::move(*v);
    }
    f.shape = skeleton::OsimPolynomial{std::move(coefficients)};
  } else if (tag == "SimmSpline" || tag == "NaturalCubicSpline" ||
             tag == "PiecewiseLinearFunction") {
    const XMLElement* xe = e->FirstChildElement("x");
    const XMLElement* ye = e->FirstChildElement("y");
    if (xe == nullptr || ye == nullptr)
      return error(e, ErrorCode::kParse, fmt::format("{} needs <x> and <y>", where));
    auto x = numbers(xe, where);
    if (!x) return x.error();
    auto y = numbers(ye, where);
    if (!y) return y.error();
    if (tag == "PiecewiseLinearFunction") {
      auto p = skeleton::make_osim_piecewise_linear(std::move(*x), std::move(*y));
      if (!p) return error(e, ErrorCode::kParse, fmt::format("{}: {}", where, p.error().message));
      f.shape = std::move(*p);
    } else {
      auto s = skeleton::make_osim_spline(std::move(*x), std::move(*y),
                                          tag == "SimmSpline"
                                              ? skeleton::OsimSplineKind::kSimmSpline
                                              : skeleton::OsimSplineKind::kNaturalCubicSpline);
      if (!s) return error(e, ErrorCode::kParse, fmt::format("{}: {}", where, s.error().message));
      f.shape = std::move(*s);
    }
  } else if (tag == "MultiplierFunction") {
    auto scale = child_number(e, "scale", 1.0);
    if (!scale) return scale.error();
    const XMLElement* holder = e->FirstChildElement("function");
    const XMLElement* inner = holder != nullptr ? function_child(holder) : nullptr;
    if (inner == nullptr) {
      return error(e, ErrorCode::kParse,
                   fmt::format("{} needs a <function> holding the function it scales", where));
    }
    auto g = function(inner, context, depth + 1);
    if (!g) return g.error();
    f = std::move(*g);
    f.scale *= *scale;
    f.multiplier = true;
  } else {
    return error(e, ErrorCode::kUnsupported,
                 fmt::format("{}: kinema reads Constant, LinearFunction, MultiplierFunction, "
                             "SimmSpline, NaturalCubicSpline, PiecewiseLinearFunction and "
                             "PolynomialFunction, not {}",
                             where, tag));
  }
  return f;
}

struct Parsed {
  skeleton::OsimModelDesc desc;
  std::map<std::string, OsimFrameId, std::less<>> frame_by_path;
  std::map<std::string, OsimCoordinateId, std::less<>> coordinate_by_name;
};

// Frames of offset-frame definitions resolved onto bodies (recursively, loops refused).
core::Result<void> resolve_frames(const Reader& r, std::vector<FrameDef>& defs, Parsed& p) {
  std::map<std::string, std::size_t, std::less<>> def_by_path;
  for (std::size_t i = 0; i < defs.size(); ++i) {
    if (!def_by_path.emplace(defs[i].path, i).second || p.frame_by_path.count(defs[i].path) > 0) {
      return r.error(defs[i].element, ErrorCode::kParse,
                     fmt::format("two frames have the path '{}'", defs[i].path));
    }
  }
  std::vector<int> state(defs.size(), 0);  // 0 new, 1 on the current chain, 2 added
  // Iterative (a file may chain many frames): follow each definition's parents up to a known
  // frame, then add the chain back down.
  std::vector<std::size_t> chain;
  for (std::size_t start = 0; start < defs.size(); ++start) {
    if (state[start] == 2) continue;
    chain.clear();
    std::size_t i = start;
    OsimFrameId base;
    while (true) {
      if (state[i] == 1) {
        return r.error(defs[i].element, ErrorCode::kParse,
                       fmt::format("frame '{}' is its own parent through a loop of offset frames",
                                   defs[i].path));
      }
      state[i] = 1;
      chain.push_back(i);
      if (auto it = p.frame_by_path.find(defs[i].parent_path); it != p.frame_by_path.end()) {
        base = it->second;
        break;
      }
      const auto d = def_by_path.find(defs[i].parent_path);
      if (d == def_by_path.end()) {
        return r.error(defs[i].element, ErrorCode::kParse,
                       fmt::format("{}: its socket_parent '{}' names no frame",
                                   describe(defs[i].element), defs[i].parent_path));
      }
      i = d->second;
    }
    for (auto k = chain.rbegin(); k != chain.rend(); ++k) {
      const FrameDef& def = defs[*k];
      const skeleton::OsimFrame& pf = p.desc.frames[base.index()];
      skeleton::OsimFrame frame{def.name, def.path, pf.body,
                                pf.body_from_frame * def.parent_from_frame};
      base = OsimFrameId{static_cast<std::int32_t>(p.desc.frames.size())};
      p.desc.frames.push_back(std::move(frame));
      p.frame_by_path.emplace(def.path, base);
      state[*k] = 2;
    }
  }
  return core::ok();
}

// Offset frames declared in <frames> of a joint (or <components> of a body).
core::Result<void> collect_frames(const Reader& r, const XMLElement* holder,
                                  const std::string& owner_path, std::vector<FrameDef>& defs) {
  if (holder == nullptr) return core::ok();
  for (const XMLElement* f = holder->FirstChildElement("PhysicalOffsetFrame"); f != nullptr;
       f = f->NextSiblingElement("PhysicalOffsetFrame")) {
    auto n = r.name_of(f);
    if (!n) return n.error();
    const std::string path = owner_path + "/" + *n;
    const XMLElement* sp = f->FirstChildElement("socket_parent");
    if (sp == nullptr || text_of(sp).empty()) {
      return r.error(
          f, ErrorCode::kParse,
          fmt::format("{} needs a <socket_parent> naming the frame it is fixed to", describe(f)));
    }
    auto o = r.offset(f);
    if (!o) return o.error();
    defs.push_back({*n, path, resolve_path(path, text_of(sp)), *o, f});
  }
  return core::ok();
}

core::Result<OsimFrameId> socket_frame(const Reader& r, const Parsed& p, const XMLElement* owner,
                                       const char* socket, const std::string& owner_path) {
  const XMLElement* s = owner->FirstChildElement(socket);
  if (s == nullptr || text_of(s).empty()) {
    return r.error(owner, ErrorCode::kParse,
                   fmt::format("{} needs a <{}>", describe(owner), socket));
  }
  const std::string path = resolve_path(owner_path, text_of(s));
  const auto it = p.frame_by_path.find(path);
  if (it == p.frame_by_path.end()) {
    return r.error(s, ErrorCode::kParse,
                   fmt::format("<{}> of {} is '{}', which names no frame of the model", socket,
                               describe(owner), text_of(s)));
  }
  return it->second;
}

core::Result<void> read_bodies(const Reader& r, const XMLElement* model, Parsed& p) {
  const XMLElement* ground = model->FirstChildElement("Ground");
  std::string ground_name = "ground";
  if (ground != nullptr) {
    if (const char* n = ground->Attribute("name"); n != nullptr && *n != '\0') ground_name = n;
  }
  p.desc.bodies.push_back({ground_name, 0.0, math::Vec3::Zero(), math::Mat3::Zero()});
  p.desc.frames.push_back({ground_name, "/" + ground_name, OsimBodyId{0}, {}});
  p.frame_by_path.emplace("/" + ground_name, OsimFrameId{0});
  const XMLElement* set = model->FirstChildElement("BodySet");
  const XMLElement* objects = set != nullptr ? set->FirstChildElement("objects") : nullptr;
  if (objects == nullptr) return core::ok();
  for (const XMLElement* b = objects->FirstChildElement(); b != nullptr;
       b = b->NextSiblingElement()) {
    if (std::strcmp(b->Name(), "Body") != 0) {
      return r.error(b, ErrorCode::kUnsupported,
                     fmt::format("{}: kinema reads <Body> elements in the BodySet", describe(b)));
    }
    auto n = r.name_of(b);
    if (!n) return n.error();
    if (*n == p.desc.bodies[0].name) continue;  // 3.x: the ground is a body of the set
    auto mass = r.child_number(b, "mass", 0.0);
    if (!mass) return mass.error();
    auto com = r.child_numbers(b, "mass_center", 3, {0, 0, 0});
    if (!com) return com.error();
    auto inertia = r.child_numbers(b, "inertia", 6, {0, 0, 0, 0, 0, 0});
    if (!inertia) return inertia.error();
    if (b->FirstChildElement("inertia") == nullptr) {  // 3.x: inertia_xx … inertia_yz
      static constexpr std::array<const char*, 6> kTags = {
          "inertia_xx", "inertia_yy", "inertia_zz", "inertia_xy", "inertia_xz", "inertia_yz"};
      for (std::size_t k = 0; k < 6; ++k) {
        auto v = r.child_number(b, kTags[k], 0.0);
        if (!v) return v.error();
        (*inertia)[k] = *v;
      }
    }
    const auto& i = *inertia;
    math::Mat3 tensor;
    tensor << i[0], i[3], i[4], i[3], i[1], i[5], i[4], i[5], i[2];
    const OsimBodyId id{static_cast<std::int32_t>(p.desc.bodies.size())};
    p.desc.bodies.push_back({*n, *mass, math::Vec3((*com)[0], (*com)[1], (*com)[2]), tensor});
    const std::string path = "/bodyset/" + *n;
    if (!p.frame_by_path.emplace(path, OsimFrameId{static_cast<std::int32_t>(p.desc.frames.size())})
             .second) {
      return r.error(b, ErrorCode::kParse, fmt::format("two bodies are called '{}'", *n));
    }
    p.desc.frames.push_back({*n, path, id, {}});
  }
  return core::ok();
}

core::Result<skeleton::OsimMotionType> read_motion_type(const Reader& r, const XMLElement* c) {
  const XMLElement* m = c->FirstChildElement("motion_type");
  if (m == nullptr) return skeleton::OsimMotionType::kCoupled;  // decided by the joint
  const std::string t = text_of(m);
  if (t == "rotational") return skeleton::OsimMotionType::kRotational;
  if (t == "translational") return skeleton::OsimMotionType::kTranslational;
  if (t == "coupled") return skeleton::OsimMotionType::kCoupled;
  return r.error(m, ErrorCode::kParse,
                 fmt::format("<motion_type> of {} is '{}'; it must be rotational, translational "
                             "or coupled",
                             describe(c), t));
}

// The joint's <coordinates> list: appended to the model, their ids returned in file order.
core::Result<std::vector<OsimCoordinateId>> read_coordinates(const Reader& r,
                                                             const XMLElement* joint, Parsed& p,
                                                             std::vector<bool>& motion_given) {
  std::vector<OsimCoordinateId> ids;
  const XMLElement* list = joint->FirstChildElement("coordinates");
  if (list == nullptr) {  // OpenSim 3.x: <CoordinateSet><objects>
    const XMLElement* set = joint->FirstChildElement("CoordinateSet");
    list = set != nullptr ? set->FirstChildElement("objects") : nullptr;
  }
  if (list == nullptr) return ids;
  for (const XMLElement* c = list->FirstChildElement("Coordinate"); c != nullptr;
       c = c->NextSiblingElement("Coordinate")) {
    auto n = r.name_of(c);
    if (!n) return n.error();
    skeleton::OsimCoordinate coordinate;
    coordinate.name = *n;
    auto dv = r.child_number(c, "default_value", 0.0);
    if (!dv) return dv.error();
    coordinate.default_value = *dv;
    auto range = r.child_numbers(c, "range", 2, {-math::kPi, math::kPi});
    if (!range) return range.error();
    if ((*range)[0] > (*range)[1]) {
      return r.error(c->FirstChildElement("range"), ErrorCode::kParse,
                     fmt::format("<range> of {} has its lower end {} above its upper end {}",
                                 describe(c), (*range)[0], (*range)[1]));
    }
    coordinate.range = {(*range)[0], (*range)[1]};
    auto clamped = r.child_bool(c, "clamped", false);
    if (!clamped) return clamped.error();
    auto locked = r.child_bool(c, "locked", false);
    if (!locked) return locked.error();
    auto prescribed = r.child_bool(c, "prescribed", false);
    if (!prescribed) return prescribed.error();
    coordinate.clamped = *clamped;
    coordinate.locked = *locked;
    coordinate.prescribed = *prescribed;
    auto mt = read_motion_type(r, c);
    if (!mt) return mt.error();
    coordinate.motion_type = *mt;
    motion_given.push_back(c->FirstChildElement("motion_type") != nullptr);
    const OsimCoordinateId id{static_cast<std::int32_t>(p.desc.coordinates.size())};
    if (!p.coordinate_by_name.emplace(*n, id).second)
      return r.error(c, ErrorCode::kParse, fmt::format("two coordinates are called '{}'", *n));
    p.desc.coordinates.push_back(std::move(coordinate));
    ids.push_back(id);
  }
  return ids;
}

// A CustomJoint's SpatialTransform.
core::Result<void> read_spatial_transform(const Reader& r, const XMLElement* joint,
                                          const std::string& joint_name, const Parsed& p,
                                          skeleton::OsimJoint& j) {
  static constexpr std::array<const char*, 6> kNames = {
      "rotation1", "rotation2", "rotation3", "translation1", "translation2", "translation3"};
  const XMLElement* st = joint->FirstChildElement("SpatialTransform");
  if (st == nullptr) {
    return r.error(joint, ErrorCode::kParse,
                   fmt::format("{} needs a <SpatialTransform>", describe(joint)));
  }
  std::array<bool, 6> seen{};
  for (const XMLElement* a = st->FirstChildElement("TransformAxis"); a != nullptr;
       a = a->NextSiblingElement("TransformAxis")) {
    auto n = r.name_of(a);
    if (!n) return n.error();
    std::size_t k = 0;
    while (k < 6 && *n != kNames[k]) ++k;
    if (k == 6) {
      return r.error(a, ErrorCode::kParse,
                     fmt::format("{} of joint '{}': a TransformAxis is named rotation1, "
                                 "rotation2, rotation3, translation1, translation2 or "
                                 "translation3",
                                 describe(a), joint_name));
    }
    if (seen[k]) {
      return r.error(a, ErrorCode::kParse,
                     fmt::format("joint '{}' has two TransformAxis called {}", joint_name, *n));
    }
    seen[k] = true;
    const std::string context = fmt::format("{} of joint '{}'", describe(a), joint_name);
    skeleton::OsimTransformAxis& axis = j.transform[k];
    auto v = r.child_numbers(a, "axis", 3, {axis.axis.x(), axis.axis.y(), axis.axis.z()});
    if (!v) return v.error();
    const math::Vec3 direction((*v)[0], (*v)[1], (*v)[2]);
    if (!(direction.norm() > 1e-12)) {
      return r.error(a, ErrorCode::kParse, fmt::format("{} has a zero <axis>", context));
    }
    axis.axis = direction.normalized();
    std::vector<std::string_view> names;
    std::string coordinates_text;
    if (const XMLElement* c = a->FirstChildElement("coordinates")) {
      coordinates_text = text_of(c);
      names = words(coordinates_text);
    }
    if (names.size() > 1) {
      return r.error(a, ErrorCode::kUnsupported,
                     fmt::format("{} is driven by {} coordinates; kinema reads axes driven by "
                                 "one coordinate",
                                 context, names.size()));
    }
    if (names.size() == 1) {
      const auto it = p.coordinate_by_name.find(names[0]);
      if (it == p.coordinate_by_name.end()) {
        return r.error(a, ErrorCode::kParse,
                       fmt::format("{} names the coordinate '{}', which the joint does not declare",
                                   context, names[0]));
      }
      axis.coordinate = it->second;
    }
    if (const XMLElement* fe = function_child(a, {"coordinates", "axis"})) {
      auto f = r.function(fe, context);
      if (!f) return f.error();
      axis.function = std::move(*f);
    } else {
      axis.function =
          OsimFunction{names.size() == 1 ? skeleton::OsimFunctionShape{skeleton::OsimLinear{}}
                                         : skeleton::OsimFunctionShape{skeleton::OsimConstant{}}};
    }
  }
  return core::ok();
}

// A CustomJoint coordinate's motion type, as OpenSim 4 decides it: an axis it drives through a
// LinearFunction of slope ±1 (not wrapped in a multiplier) makes it rotational (rotation1–3) or
// translational (translation1–3), the last such axis deciding; any other function makes it coupled
// unless a pure axis already decided.
skeleton::OsimMotionType custom_motion_type(const skeleton::OsimJoint& j, OsimCoordinateId c) {
  std::optional<skeleton::OsimMotionType> type;
  for (std::size_t a = 0; a < 6; ++a) {
    if (j.transform[a].coordinate != c) continue;
    const auto* line = std::get_if<skeleton::OsimLinear>(&j.transform[a].function.shape);
    if (line != nullptr && !j.transform[a].function.multiplier &&
        (line->slope == 1.0 || line->slope == -1.0)) {
      type =
          a < 3 ? skeleton::OsimMotionType::kRotational : skeleton::OsimMotionType::kTranslational;
    } else if (!type) {
      type = skeleton::OsimMotionType::kCoupled;
    }
  }
  return type.value_or(skeleton::OsimMotionType::kCoupled);
}

// The spatial transform of a joint type other than CustomJoint; `count` coordinates expected.
struct StandardJoint {
  skeleton::OsimJointType type;
  std::size_t count;
  // Axis slot of each coordinate in order, and each slot's direction.
  std::array<int, 6> slot;
  std::array<math::Vec3, 6> axes;
};

std::optional<StandardJoint> standard_joint(std::string_view tag) {
  using T = skeleton::OsimJointType;
  const math::Vec3 x = math::Vec3::UnitX();
  const math::Vec3 y = math::Vec3::UnitY();
  const math::Vec3 z = math::Vec3::UnitZ();
  const std::array<math::Vec3, 6> xyz = {x, y, z, x, y, z};
  if (tag == "PinJoint")
    return StandardJoint{T::kPin, 1, {0, -1, -1, -1, -1, -1}, {z, x, y, x, y, z}};
  if (tag == "SliderJoint") return StandardJoint{T::kSlider, 1, {3, -1, -1, -1, -1, -1}, xyz};
  if (tag == "UniversalJoint") return StandardJoint{T::kUniversal, 2, {0, 1, -1, -1, -1, -1}, xyz};
  if (tag == "PlanarJoint")
    return StandardJoint{T::kPlanar, 3, {0, 3, 4, -1, -1, -1}, {z, x, y, x, y, z}};
  if (tag == "BallJoint") return StandardJoint{T::kBall, 3, {0, 1, 2, -1, -1, -1}, xyz};
  if (tag == "GimbalJoint") return StandardJoint{T::kGimbal, 3, {0, 1, 2, -1, -1, -1}, xyz};
  if (tag == "FreeJoint") return StandardJoint{T::kFree, 6, {0, 1, 2, 3, 4, 5}, xyz};
  if (tag == "WeldJoint") return StandardJoint{T::kWeld, 0, {-1, -1, -1, -1, -1, -1}, xyz};
  return std::nullopt;
}

// One joint element (any type) between two frames already known.
core::Result<void> read_joint(const Reader& r, const XMLElement* je, OsimFrameId parent_frame,
                              OsimFrameId child_frame, Parsed& p) {
  const std::string_view tag = je->Name();
  const std::string name = *r.name_of(je);
  const bool custom = tag == "CustomJoint";
  const auto standard = standard_joint(tag);
  if (!custom && !standard) {
    return r.error(je, ErrorCode::kUnsupported,
                   fmt::format("{}: kinema reads CustomJoint, PinJoint, SliderJoint, "
                               "UniversalJoint, PlanarJoint, BallJoint, GimbalJoint, FreeJoint "
                               "and WeldJoint, not {}",
                               describe(je), tag));
  }
  auto reverse = r.child_bool(je, "reverse", false);
  if (!reverse) return reverse.error();
  if (*reverse) {
    return r.error(je, ErrorCode::kUnsupported,
                   fmt::format("{} is reversed (<reverse>true</reverse>), which kinema does not "
                               "model",
                               describe(je)));
  }
  skeleton::OsimJoint j;
  j.name = name;
  j.type = custom ? skeleton::OsimJointType::kCustom : standard->type;
  j.parent_frame = parent_frame;
  j.child_frame = child_frame;
  std::vector<bool> motion_given;
  auto coordinates = read_coordinates(r, je, p, motion_given);
  if (!coordinates) return coordinates.error();
  j.coordinates = *coordinates;
  if (custom) {
    KINEMA_TRY(read_spatial_transform(r, je, name, p, j));
    for (OsimCoordinateId c : j.coordinates) {
      const bool used =
          std::any_of(j.transform.begin(), j.transform.end(),
                      [c](const skeleton::OsimTransformAxis& a) { return a.coordinate == c; });
      if (!used) {
        return r.error(je, ErrorCode::kParse,
                       fmt::format("coordinate '{}' of joint '{}' drives none of its "
                                   "TransformAxis",
                                   p.desc.coordinates[c.index()].name, name));
      }
    }
    for (std::size_t i = 0; i < j.coordinates.size(); ++i) {
      if (!motion_given[i]) {
        p.desc.coordinates[j.coordinates[i].index()].motion_type =
            custom_motion_type(j, j.coordinates[i]);
      }
    }
  } else {
    if (j.coordinates.size() != standard->count) {
      return r.error(
          je, ErrorCode::kParse,
          fmt::format("{} needs {} coordinate{}, it declares {}", describe(je), standard->count,
                      standard->count == 1 ? "" : "s", j.coordinates.size()));
    }
    for (std::size_t a = 0; a < 6; ++a) j.transform[a].axis = standard->axes[a];
    for (std::size_t i = 0; i < standard->count; ++i) {
      const auto slot = static_cast<std::size_t>(standard->slot[i]);
      j.transform[slot].coordinate = j.coordinates[i];
      j.transform[slot].function = OsimFunction{skeleton::OsimLinear{}};
      p.desc.coordinates[j.coordinates[i].index()].motion_type =
          slot < 3 ? skeleton::OsimMotionType::kRotational
                   : skeleton::OsimMotionType::kTranslational;
    }
  }
  p.desc.joints.push_back(std::move(j));
  return core::ok();
}

core::Result<void> read_joints(const Reader& r, const XMLElement* model, Parsed& p) {
  const XMLElement* set = model->FirstChildElement("JointSet");
  const XMLElement* objects = set != nullptr ? set->FirstChildElement("objects") : nullptr;
  if (objects == nullptr) return core::ok();
  // Frames first (sockets may name frames of later joints).
  std::vector<FrameDef> defs;
  for (const XMLElement* je = objects->FirstChildElement(); je != nullptr;
       je = je->NextSiblingElement()) {
    auto n = r.name_of(je);
    if (!n) return n.error();
    KINEMA_TRY(collect_frames(r, je->FirstChildElement("frames"), "/jointset/" + *n, defs));
  }
  KINEMA_TRY(resolve_frames(r, defs, p));
  for (const XMLElement* je = objects->FirstChildElement(); je != nullptr;
       je = je->NextSiblingElement()) {
    const std::string path = "/jointset/" + *r.name_of(je);
    auto pf = socket_frame(r, p, je, "socket_parent_frame", path);
    if (!pf) return pf.error();
    auto cf = socket_frame(r, p, je, "socket_child_frame", path);
    if (!cf) return cf.error();
    KINEMA_TRY(read_joint(r, je, *pf, *cf, p));
  }
  return core::ok();
}

// OpenSim 3.x: each body holds the joint to its parent (<Joint><CustomJoint …>), with
// parent_body, location_in_parent and orientation_in_parent for the frame on the parent and
// location and orientation for the frame on the body.
core::Result<void> read_joints_in_bodies(const Reader& r, const XMLElement* model, Parsed& p) {
  const XMLElement* set = model->FirstChildElement("BodySet");
  const XMLElement* objects = set != nullptr ? set->FirstChildElement("objects") : nullptr;
  if (objects == nullptr) return core::ok();
  for (const XMLElement* b = objects->FirstChildElement("Body"); b != nullptr;
       b = b->NextSiblingElement("Body")) {
    const XMLElement* holder = b->FirstChildElement("Joint");
    const XMLElement* je = holder != nullptr ? holder->FirstChildElement() : nullptr;
    if (je == nullptr) continue;
    auto name = r.name_of(je);
    if (!name) return name.error();
    const std::string parent_body = text_of_child(je, "parent_body");
    const auto parent = p.frame_by_path.find(
        parent_body == p.desc.bodies[0].name ? "/" + parent_body : "/bodyset/" + parent_body);
    if (parent_body.empty() || parent == p.frame_by_path.end()) {
      return r.error(je, ErrorCode::kParse,
                     fmt::format("<parent_body> of {} is '{}', which is no body of the model",
                                 describe(je), parent_body));
    }
    const auto child = p.frame_by_path.find("/bodyset/" + *r.name_of(b));
    auto in_parent = r.offset_3x(je, "location_in_parent", "orientation_in_parent");
    if (!in_parent) return in_parent.error();
    auto in_child = r.offset_3x(je, "location", "orientation");
    if (!in_child) return in_child.error();
    const std::string path = "/jointset/" + *name;
    const auto add = [&](const char* suffix, OsimFrameId on, const math::RigidTransform& t) {
      const skeleton::OsimFrame& base = p.desc.frames[on.index()];
      const OsimFrameId id{static_cast<std::int32_t>(p.desc.frames.size())};
      p.desc.frames.push_back({*name + suffix, path + "/" + *name + suffix, base.body, t});
      p.frame_by_path.emplace(path + "/" + *name + suffix, id);
      return id;
    };
    const OsimFrameId pf = add("_parent", parent->second, *in_parent);
    const OsimFrameId cf = add("_child", child->second, *in_child);
    KINEMA_TRY(read_joint(r, je, pf, cf, p));
  }
  return core::ok();
}

core::Result<void> read_couplers(const Reader& r, const XMLElement* model, Parsed& p) {
  const XMLElement* set = model->FirstChildElement("ConstraintSet");
  const XMLElement* objects = set != nullptr ? set->FirstChildElement("objects") : nullptr;
  if (objects == nullptr) return core::ok();
  for (const XMLElement* c = objects->FirstChildElement("CoordinateCouplerConstraint");
       c != nullptr; c = c->NextSiblingElement("CoordinateCouplerConstraint")) {
    auto n = r.name_of(c);
    if (!n) return n.error();
    skeleton::OsimCoupler k;
    k.name = *n;
    auto enforced = r.child_bool(c, "isEnforced", true);
    if (!enforced) return enforced.error();
    auto disabled = r.child_bool(c, "isDisabled", false);  // 3.x
    if (!disabled) return disabled.error();
    k.enforced = *enforced && !*disabled;
    auto scale = r.child_number(c, "scale_factor", 1.0);
    if (!scale) return scale.error();
    k.scale_factor = *scale;
    const auto coordinate = [&](const char* tag) -> core::Result<OsimCoordinateId> {
      const XMLElement* e = c->FirstChildElement(tag);
      const std::string t = e != nullptr ? text_of(e) : std::string();
      const auto names = words(t);
      if (names.empty()) {
        return r.error(c, ErrorCode::kParse, fmt::format("{} needs a <{}>", describe(c), tag));
      }
      if (names.size() > 1) {
        return r.error(e, ErrorCode::kUnsupported,
                       fmt::format("{} couples {} independent coordinates; kinema reads one",
                                   describe(c), names.size()));
      }
      const auto it = p.coordinate_by_name.find(names[0]);
      if (it == p.coordinate_by_name.end()) {
        return r.error(e, ErrorCode::kParse,
                       fmt::format("<{}> of {} names '{}', which is no coordinate of the model",
                                   tag, describe(c), names[0]));
      }
      return it->second;
    };
    auto independent = coordinate("independent_coordinate_names");
    if (!independent) return independent.error();
    auto dependent = coordinate("dependent_coordinate_name");
    if (!dependent) return dependent.error();
    k.independent = *independent;
    k.dependent = *dependent;
    const XMLElement* holder = c->FirstChildElement("coupled_coordinates_function");
    const XMLElement* fe = holder != nullptr ? function_child(holder) : nullptr;
    if (fe == nullptr) {
      return r.error(
          c, ErrorCode::kParse,
          fmt::format("{} needs a <coupled_coordinates_function> holding a function", describe(c)));
    }
    auto f = r.function(fe, describe(c));
    if (!f) return f.error();
    k.function = std::move(*f);
    p.desc.couplers.push_back(std::move(k));
  }
  return core::ok();
}

core::Result<void> read_markers(const Reader& r, const XMLElement* model, Parsed& p) {
  const XMLElement* set = model->FirstChildElement("MarkerSet");
  const XMLElement* objects = set != nullptr ? set->FirstChildElement("objects") : nullptr;
  if (objects == nullptr) return core::ok();
  for (const XMLElement* m = objects->FirstChildElement("Marker"); m != nullptr;
       m = m->NextSiblingElement("Marker")) {
    auto n = r.name_of(m);
    if (!n) return n.error();
    core::Result<OsimFrameId> frame = OsimFrameId{};
    if (const XMLElement* body = m->FirstChildElement("body");
        body != nullptr && m->FirstChildElement("socket_parent_frame") == nullptr) {
      const std::string b = text_of(body);  // 3.x
      const auto it = p.frame_by_path.find(b == p.desc.bodies[0].name ? "/" + b : "/bodyset/" + b);
      if (it == p.frame_by_path.end()) {
        return r.error(
            body, ErrorCode::kParse,
            fmt::format("<body> of {} is '{}', which is no body of the model", describe(m), b));
      }
      frame = it->second;
    } else {
      frame = socket_frame(r, p, m, "socket_parent_frame", "/markerset/" + *n);
    }
    if (!frame) return frame.error();
    auto location = r.child_numbers(m, "location", 3, {0, 0, 0});
    if (!location) return location.error();
    auto fixed = r.child_bool(m, "fixed", false);
    if (!fixed) return fixed.error();
    p.desc.markers.push_back(
        {*n, *frame, math::Vec3((*location)[0], (*location)[1], (*location)[2]), *fixed});
  }
  return core::ok();
}

}  // namespace

core::Result<skeleton::OsimModel> parse_osim(std::string_view text, std::string_view name) {
  const Reader r(name);
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS) {
    return core::parse_error(
        fmt::format("malformed XML: {}", doc.ErrorStr() != nullptr ? doc.ErrorStr() : "?"),
        {std::string(name), doc.ErrorLineNum(), 0, -1});
  }
  const XMLElement* root = doc.RootElement();
  if (root == nullptr) return core::parse_error("the file has no XML element", {std::string(name)});
  const XMLElement* model = root;
  int version = kFirstVersion4;
  if (std::strcmp(root->Name(), "OpenSimDocument") == 0) {
    version = root->IntAttribute("Version", 0);
    if (version < kFirstVersion3) {
      return r.error(
          root, ErrorCode::kUnsupported,
          fmt::format("<OpenSimDocument Version=\"{}\"> is an OpenSim format before "
                      "3.0; kinema reads 3.x and 4.x models (Version 30000 and later): open "
                      "and save the model in OpenSim 4 to convert it",
                      root->Attribute("Version") != nullptr ? root->Attribute("Version") : ""));
    }
    model = root->FirstChildElement("Model");
  } else if (std::strcmp(root->Name(), "Model") != 0) {
    model = nullptr;
  }
  if (model == nullptr) {
    return r.error(root, ErrorCode::kParse,
                   "an .osim file needs a <Model> (inside <OpenSimDocument>)");
  }
  Parsed p;
  if (const char* n = model->Attribute("name")) p.desc.name = n;
  auto gravity = r.child_numbers(model, "gravity", 3, {0.0, -9.80665, 0.0});
  if (!gravity) return gravity.error();
  p.desc.gravity = math::Vec3((*gravity)[0], (*gravity)[1], (*gravity)[2]);
  KINEMA_TRY(read_bodies(r, model, p));
  if (version < kFirstVersion4) {
    KINEMA_TRY(read_joints_in_bodies(r, model, p));
  } else {
    KINEMA_TRY(read_joints(r, model, p));
  }
  KINEMA_TRY(read_couplers(r, model, p));
  KINEMA_TRY(read_markers(r, model, p));
  auto built = skeleton::OsimModel::build(std::move(p.desc));
  if (!built) return r.error(model, ErrorCode::kParse, built.error().message);
  return built;
}

core::Result<skeleton::OsimModel> read_osim(const std::filesystem::path& file) {
  auto text = core::read_file(file);
  if (!text) return text.error();
  return parse_osim(*text, file.string());
}

OsimMotion osim_motion_from_table(const skeleton::OsimModel& model, const StoTable& table) {
  OsimMotion out;
  const auto coordinates = model.coordinates();
  const std::size_t n = coordinates.size();
  const std::size_t rows = table.rows();
  const auto time = table.column("time");
  std::vector<std::optional<std::size_t>> column(n);
  for (std::size_t c = 0; c < n; ++c) {
    column[c] = table.column(coordinates[c].name);
    if (!column[c]) {
      const std::string path = fmt::format(
          "/jointset/{}/{}/value", model.joints()[coordinates[c].joint].name, coordinates[c].name);
      column[c] = table.column(path);
    }
    if (!column[c]) out.missing.push_back(coordinates[c].name);
  }
  const std::vector<double> defaults = model.default_coordinates();
  out.times.resize(rows);
  out.q.resize(rows * n);
  for (std::size_t row = 0; row < rows; ++row) {
    out.times[row] = time ? table.at(row, *time) : static_cast<double>(row);
    const std::span<double> q(out.q.data() + row * n, n);
    for (std::size_t c = 0; c < n; ++c) {
      if (!column[c]) {
        q[c] = defaults[c];
        continue;
      }
      double v = table.at(row, *column[c]);
      if (table.in_degrees && coordinates[c].motion_type == skeleton::OsimMotionType::kRotational)
        v = math::radians(v);
      q[c] = v;
    }
    skeleton::apply_osim_couplers(model, q);
  }
  return out;
}

}  // namespace kinema::io
