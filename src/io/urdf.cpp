#include "kinema/io/urdf.hpp"

#include <fast_float/fast_float.h>
#include <fmt/format.h>
#include <tinyxml2.h>

#include <cmath>
#include <map>
#include <optional>
#include <set>

#include "kinema/core/file.hpp"
#include "kinema/math/euler.hpp"

namespace kinema::io {
namespace {

using core::ErrorCode;
using tinyxml2::XMLElement;

class Reader {
 public:
  explicit Reader(std::string_view name) : name_(name) {}

  core::Error error(const XMLElement* at, ErrorCode code, std::string message) const {
    return core::make_error(code, std::move(message),
                            {std::string(name_), at != nullptr ? at->GetLineNum() : 0, 0, -1});
  }

  // Whitespace-separated numbers of attribute `attribute` (absent → `fallback`).
  core::Result<std::vector<double>> numbers(const XMLElement* e, const char* attribute,
                                            std::size_t count, std::vector<double> fallback) const {
    const char* text = e->Attribute(attribute);
    if (text == nullptr) {
      if (fallback.empty()) {
        return error(e, ErrorCode::kParse,
                     fmt::format("<{}> needs the attribute {}", e->Name(), attribute));
      }
      return fallback;
    }
    std::vector<double> values;
    const char* p = text;
    const char* end = text + std::strlen(text);
    while (true) {
      while (p < end && std::isspace(static_cast<unsigned char>(*p))) ++p;
      if (p >= end) break;
      if (*p == '+') ++p;
      double v = 0;
      const auto r = fast_float::from_chars(p, end, v);
      if (r.ec != std::errc() || !std::isfinite(v) ||
          (r.ptr < end && !std::isspace(static_cast<unsigned char>(*r.ptr)))) {
        return error(e, ErrorCode::kParse,
                     fmt::format("<{} {}=\"{}\"> is not {} finite numbers", e->Name(), attribute,
                                 text, count));
      }
      values.push_back(v);
      p = r.ptr;
    }
    if (values.size() != count) {
      return error(e, ErrorCode::kParse,
                   fmt::format("<{} {}=\"{}\"> needs {} numbers, found {}", e->Name(), attribute,
                               text, count, values.size()));
    }
    return values;
  }

  // <origin xyz rpy> of `parent` (identity when absent).
  core::Result<math::RigidTransform> origin(const XMLElement* parent) const {
    const XMLElement* o = parent->FirstChildElement("origin");
    if (o == nullptr) return math::RigidTransform{};
    auto xyz = numbers(o, "xyz", 3, {0, 0, 0});
    if (!xyz) return xyz.error();
    auto rpy = numbers(o, "rpy", 3, {0, 0, 0});
    if (!rpy) return rpy.error();
    static const math::EulerConvention kRollPitchYaw =
        *math::parse_euler_convention("xyz");  // fixed axes
    return math::RigidTransform{
        math::quat_from_euler(math::Vec3((*rpy)[0], (*rpy)[1], (*rpy)[2]), kRollPitchYaw),
        math::Vec3((*xyz)[0], (*xyz)[1], (*xyz)[2])};
  }

 private:
  std::string_view name_;
};

// The declared links by name, with the joint that names each as its child, and their order.
struct Link {
  const XMLElement* element;
  std::string parent_joint;  // empty until a joint names it as child
};
struct Links {
  std::map<std::string, Link, std::less<>> by_name;
  std::vector<std::string> order;
};

core::Result<Links> read_links(const Reader& r, const XMLElement* robot) {
  Links links;
  for (const XMLElement* l = robot->FirstChildElement("link"); l != nullptr;
       l = l->NextSiblingElement("link")) {
    const char* n = l->Attribute("name");
    if (n == nullptr || *n == '\0') return r.error(l, ErrorCode::kParse, "<link> needs a name");
    if (!links.by_name.emplace(n, Link{l, {}}).second)
      return r.error(l, ErrorCode::kParse, fmt::format("two links are called '{}'", n));
    links.order.emplace_back(n);
  }
  if (links.by_name.empty()) return r.error(robot, ErrorCode::kParse, "the robot has no <link>");
  return links;
}

// The articulation of joint `jn` of URDF type `t` about `axis`, and its limits from <limit>.
core::Result<void> read_articulation(const Reader& r, const XMLElement* j, const char* jn,
                                     std::string_view t, const math::Vec3& axis,
                                     skeleton::JointDesc& desc) {
  const XMLElement* limit = j->FirstChildElement("limit");
  if (t == "revolute" || t == "prismatic") {
    if (t == "revolute")
      desc.articulation = skeleton::RevoluteJoint{axis};
    else
      desc.articulation = skeleton::PrismaticJoint{axis};
    if (limit == nullptr) {
      if (t == "revolute")
        return r.error(j, ErrorCode::kParse,
                       fmt::format("revolute joint '{}' needs a <limit>", jn));
    } else {
      auto lower = r.numbers(limit, "lower", 1, {0.0});
      if (!lower) return lower.error();
      auto upper = r.numbers(limit, "upper", 1, {0.0});
      if (!upper) return upper.error();
      if ((*lower)[0] > (*upper)[0]) {
        return r.error(limit, ErrorCode::kParse,
                       fmt::format("joint '{}' has lower limit {} above upper limit {}", jn,
                                   (*lower)[0], (*upper)[0]));
      }
      // URDF writes lower = upper = 0 for "no limit given"; keep such a joint unlimited.
      if ((*lower)[0] != 0.0 || (*upper)[0] != 0.0)
        desc.limits = {skeleton::DofLimit{(*lower)[0], (*upper)[0]}};
    }
  } else if (t == "continuous") {
    desc.articulation = skeleton::RevoluteJoint{axis};
  } else if (t == "fixed") {
    desc.articulation = skeleton::FixedJoint{};
  } else if (t == "floating") {
    desc.articulation = skeleton::FreeJoint{};
  } else if (t == "planar") {
    return r.error(j, ErrorCode::kUnsupported,
                   fmt::format("joint '{}' is planar, which kinema does not model", jn));
  } else {
    return r.error(j, ErrorCode::kParse,
                   fmt::format("joint '{}' has the unknown type '{}'", jn, t));
  }
  return core::ok();
}

// The unit axis of a movable joint of type `t` (absent: x, URDF's default). urdfdom reads an
// <axis> without xyz as zero, and no movable joint has a direction then. A fixed or floating
// joint's axis is never read, as urdfdom does not read it: files that write "0 0 0" there load.
core::Result<math::Vec3> read_axis(const Reader& r, const XMLElement* j, const char* jn,
                                   std::string_view t) {
  const XMLElement* a = j->FirstChildElement("axis");
  if (a == nullptr) return math::Vec3(math::Vec3::UnitX());
  if (a->Attribute("xyz") == nullptr) {
    return r.error(a, ErrorCode::kParse,
                   fmt::format("joint '{}' ({}) has an <axis> without xyz, which urdfdom reads "
                               "as a zero axis; a {} joint needs a direction",
                               jn, t, t));
  }
  auto v = r.numbers(a, "xyz", 3, {});
  if (!v) return v.error();
  math::Vec3 axis((*v)[0], (*v)[1], (*v)[2]);
  if (!(axis.norm() > 1e-12)) {
    return r.error(a, ErrorCode::kParse,
                   fmt::format("joint '{}' ({}) has a zero axis; a revolute, continuous or "
                               "prismatic joint needs a direction (only fixed and floating "
                               "joints may have none)",
                               jn, t));
  }
  return math::Vec3(axis.normalized());
}

// One <joint>: the skeleton joint of its child link (marked as having a parent in `links`).
core::Result<skeleton::JointDesc> read_joint(const Reader& r, const XMLElement* j, Links& links,
                                             std::set<std::string, std::less<>>& joint_names) {
  const char* jn = j->Attribute("name");
  const char* type = j->Attribute("type");
  if (jn == nullptr || *jn == '\0') return r.error(j, ErrorCode::kParse, "<joint> needs a name");
  if (!joint_names.insert(jn).second)
    return r.error(j, ErrorCode::kParse, fmt::format("two joints are called '{}'", jn));
  if (type == nullptr)
    return r.error(j, ErrorCode::kParse, fmt::format("joint '{}' needs a type", jn));
  const XMLElement* parent = j->FirstChildElement("parent");
  const XMLElement* child = j->FirstChildElement("child");
  const char* pl = parent != nullptr ? parent->Attribute("link") : nullptr;
  const char* cl = child != nullptr ? child->Attribute("link") : nullptr;
  if (pl == nullptr || cl == nullptr) {
    return r.error(j, ErrorCode::kParse,
                   fmt::format("joint '{}' needs <parent link=…> and <child link=…>", jn));
  }
  const auto pit = links.by_name.find(pl);
  const auto cit = links.by_name.find(cl);
  if (pit == links.by_name.end() || cit == links.by_name.end()) {
    return r.error(j, ErrorCode::kParse,
                   fmt::format("joint '{}' names the undeclared link '{}'", jn,
                               pit == links.by_name.end() ? pl : cl));
  }
  if (!cit->second.parent_joint.empty()) {
    return r.error(j, ErrorCode::kParse,
                   fmt::format("link '{}' is the child of both '{}' and '{}'", cl,
                               cit->second.parent_joint, jn));
  }
  cit->second.parent_joint = jn;
  skeleton::JointDesc desc;
  desc.name = cl;
  desc.parent = pl;
  desc.articulation_name = jn;
  auto offset = r.origin(j);
  if (!offset) return offset.error();
  desc.offset = *offset;
  const std::string_view t = type;
  math::Vec3 axis = math::Vec3::UnitX();
  if (t == "revolute" || t == "continuous" || t == "prismatic") {
    auto a = read_axis(r, j, jn, t);
    if (!a) return a.error();
    axis = *a;
  }
  KINEMA_TRY(read_articulation(r, j, jn, t, axis, desc));
  return desc;
}

// The <mimic> of joint element `j`, when it has one; urdfdom refuses one without `joint`.
core::Result<std::optional<UrdfMimic>> read_mimic(const Reader& r, const XMLElement* j) {
  const XMLElement* m = j->FirstChildElement("mimic");
  if (m == nullptr) return std::optional<UrdfMimic>{};
  const char* jn = j->Attribute("name");
  const char* mimicked = m->Attribute("joint");
  if (mimicked == nullptr || *mimicked == '\0') {
    return r.error(m, ErrorCode::kParse,
                   fmt::format("joint '{}' has a <mimic> that names no joint", jn));
  }
  auto multiplier = r.numbers(m, "multiplier", 1, {1.0});
  if (!multiplier) return multiplier.error();
  auto offset = r.numbers(m, "offset", 1, {0.0});
  if (!offset) return offset.error();
  return std::optional<UrdfMimic>{UrdfMimic{jn, mimicked, (*multiplier)[0], (*offset)[0]}};
}

// Links with a positive <inertial> mass.
core::Result<std::vector<skeleton::SegmentMass>> read_masses(const Reader& r, const Links& links,
                                                             const skeleton::Skeleton& skeleton) {
  std::vector<skeleton::SegmentMass> masses;
  for (const std::string& l : links.order) {
    const XMLElement* inertial =
        links.by_name.find(l)->second.element->FirstChildElement("inertial");
    if (inertial == nullptr) continue;
    const XMLElement* mass = inertial->FirstChildElement("mass");
    if (mass == nullptr) continue;
    auto m = r.numbers(mass, "value", 1, {});
    if (!m) return m.error();
    if ((*m)[0] < 0)
      return r.error(mass, ErrorCode::kParse, fmt::format("link '{}' has a negative mass", l));
    auto o = r.origin(inertial);
    if (!o) return o.error();
    if ((*m)[0] > 0) masses.push_back({skeleton.find(l), (*m)[0], o->translation});
  }
  return masses;
}

}  // namespace

core::Result<UrdfRobot> parse_urdf(std::string_view text, std::string_view name) {
  const Reader r(name);
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS) {
    return core::parse_error(
        fmt::format("malformed XML: {}", doc.ErrorStr() != nullptr ? doc.ErrorStr() : "?"),
        {std::string(name), doc.ErrorLineNum(), 0, -1});
  }
  const XMLElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr)
    return r.error(doc.RootElement(), ErrorCode::kParse, "a URDF file needs a <robot> element");
  UrdfRobot out;
  if (const char* n = robot->Attribute("name")) out.name = n;
  auto links = read_links(r, robot);
  if (!links) return links.error();
  std::map<std::string, skeleton::JointDesc, std::less<>> by_child;
  std::set<std::string, std::less<>> joint_names;
  for (const XMLElement* j = robot->FirstChildElement("joint"); j != nullptr;
       j = j->NextSiblingElement("joint")) {
    auto joint = read_joint(r, j, *links, joint_names);
    if (!joint) return joint.error();
    auto mimic = read_mimic(r, j);
    if (!mimic) return mimic.error();
    if (*mimic) out.mimics.push_back(std::move(**mimic));
    std::string child = joint->name;
    by_child.emplace(std::move(child), std::move(*joint));
  }
  // The skeleton: links in declaration order, each root link a joint without parent.
  skeleton::SkeletonDesc desc;
  int roots = 0;
  for (const std::string& l : links->order) {
    const auto it = by_child.find(l);
    if (it != by_child.end()) {
      desc.joints.push_back(it->second);
    } else {
      ++roots;
      desc.joints.push_back({.name = l});
    }
  }
  if (roots != 1) {
    return r.error(robot, ErrorCode::kParse,
                   fmt::format("a URDF tree has one root link; this one has {}", roots));
  }
  auto skeleton = skeleton::Skeleton::build(desc);
  if (!skeleton) return r.error(robot, ErrorCode::kParse, skeleton.error().message);
  out.skeleton = std::move(*skeleton);
  auto masses = read_masses(r, *links, out.skeleton);
  if (!masses) return masses.error();
  out.masses = std::move(*masses);
  return out;
}

core::Result<UrdfRobot> read_urdf(const std::filesystem::path& file) {
  auto text = core::read_file(file);
  if (!text) return text.error();
  return parse_urdf(*text, file.string());
}

}  // namespace kinema::io
