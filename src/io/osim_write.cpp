#include "kinema/io/osim_write.hpp"

#include <fmt/format.h>
#include <tinyxml2.h>

#include <array>
#include <cstdlib>
#include <cstring>
#include <set>
#include <variant>

#include "osim_xml.hpp"

#include "kinema/core/file.hpp"

namespace kinema::io {
namespace {

using core::ErrorCode;
using detail::describe;
using detail::resolve_path;
using detail::text_of;
using tinyxml2::XMLDocument;
using tinyxml2::XMLElement;

constexpr int kFirstVersion4 = 40000;

// Shortest text that reads back to the same double.
std::string number(double v) { return fmt::format("{}", v); }

std::string vec(const math::Vec3& v) {
  return fmt::format("{} {} {}", number(v.x()), number(v.y()), number(v.z()));
}

// Sets (or creates, at the end of `parent`) the child `tag`'s text.
void set_child(XMLDocument& doc, XMLElement* parent, const char* tag, const std::string& text) {
  XMLElement* e = parent->FirstChildElement(tag);
  if (e == nullptr) {
    e = doc.NewElement(tag);
    parent->InsertEndChild(e);
  }
  e->SetText(text.c_str());
}

class Writer {
 public:
  Writer(XMLDocument& doc, const skeleton::OsimModel& model, std::string_view name)
      : doc_(doc), model_(model), reader_(name) {}

  core::Error error(const XMLElement* at, ErrorCode code, std::string message) const {
    return reader_.error(at, code, std::move(message));
  }

  core::Result<void> bodies(XMLElement* model_element) {
    std::set<std::string> seen;
    XMLElement* set = model_element->FirstChildElement("BodySet");
    XMLElement* objects = set != nullptr ? set->FirstChildElement("objects") : nullptr;
    for (XMLElement* b = objects != nullptr ? objects->FirstChildElement("Body") : nullptr;
         b != nullptr; b = b->NextSiblingElement("Body")) {
      const char* n = b->Attribute("name");
      const skeleton::OsimBodyId id = model_.find_body(n != nullptr ? n : "");
      if (!id.valid() || id.index() == 0) {
        return error(b, ErrorCode::kInvalidArgument,
                     fmt::format("{} is not a body of the model being written", describe(b)));
      }
      const skeleton::OsimBody& body = model_.bodies()[id.index()];
      seen.insert(body.name);
      set_child(doc_, b, "mass", number(body.mass));
      set_child(doc_, b, "mass_center", vec(body.mass_center));
      const math::Mat3& i = body.inertia;
      set_child(doc_, b, "inertia",
                fmt::format("{} {} {} {} {} {}", number(i(0, 0)), number(i(1, 1)), number(i(2, 2)),
                            number(i(0, 1)), number(i(0, 2)), number(i(1, 2))));
    }
    for (std::size_t k = 1; k < model_.bodies().size(); ++k) {
      if (seen.count(model_.bodies()[k].name) == 0) {
        return error(
            model_element, ErrorCode::kInvalidArgument,
            fmt::format("the model's body '{}' is not in the document", model_.bodies()[k].name));
      }
    }
    return core::ok();
  }

  core::Result<void> joints(XMLElement* model_element) {
    XMLElement* set = model_element->FirstChildElement("JointSet");
    XMLElement* objects = set != nullptr ? set->FirstChildElement("objects") : nullptr;
    std::size_t count = 0;
    for (XMLElement* je = objects != nullptr ? objects->FirstChildElement() : nullptr;
         je != nullptr; je = je->NextSiblingElement()) {
      const char* n = je->Attribute("name");
      const std::string joint_name = n != nullptr ? n : "";
      const std::size_t j = model_.find_joint(joint_name);
      if (j >= model_.joints().size()) {
        return error(je, ErrorCode::kInvalidArgument,
                     fmt::format("{} is not a joint of the model being written", describe(je)));
      }
      ++count;
      KINEMA_TRY(frames(je, "/jointset/" + joint_name));
      if (std::strcmp(je->Name(), "CustomJoint") == 0) {
        KINEMA_TRY(translations(je, model_.joints()[j]));
      }
    }
    if (count != model_.joints().size()) {
      return error(
          model_element, ErrorCode::kInvalidArgument,
          fmt::format("the model has {} joints, the document {}", model_.joints().size(), count));
    }
    return core::ok();
  }

  core::Result<void> markers(XMLElement* model_element) {
    XMLElement* set = model_element->FirstChildElement("MarkerSet");
    if (set == nullptr) {
      if (model_.markers().empty()) return core::ok();
      set = doc_.NewElement("MarkerSet");
      set->SetAttribute("name", "markerset");
      model_element->InsertEndChild(set);
    }
    XMLElement* objects = set->FirstChildElement("objects");
    if (objects == nullptr) {
      objects = doc_.NewElement("objects");
      set->InsertFirstChild(objects);
    }
    std::set<std::string> written;
    for (XMLElement* m = objects->FirstChildElement("Marker"); m != nullptr;) {
      XMLElement* next = m->NextSiblingElement("Marker");
      const char* attribute = m->Attribute("name");
      const std::string n = attribute != nullptr ? attribute : "";
      const std::size_t k = model_.find_marker(n);
      if (k >= model_.markers().size() || written.count(n) > 0) {
        objects->DeleteChild(m);
      } else {
        marker(m, model_.markers()[k]);
        written.insert(n);
      }
      m = next;
    }
    for (const auto& mk : model_.markers()) {
      if (written.count(mk.name) > 0) continue;
      XMLElement* m = doc_.NewElement("Marker");
      m->SetAttribute("name", mk.name.c_str());
      objects->InsertEndChild(m);
      marker(m, mk);
    }
    return core::ok();
  }

 private:
  void marker(XMLElement* m, const skeleton::OsimMarker& mk) {
    // A 3.x-style <body> would win over the socket when both are read: drop it.
    if (XMLElement* body = m->FirstChildElement("body")) m->DeleteChild(body);
    set_child(doc_, m, "socket_parent_frame", model_.frames()[mk.frame.index()].path);
    set_child(doc_, m, "location", vec(mk.location));
    set_child(doc_, m, "fixed", mk.fixed ? "true" : "false");
  }

  const skeleton::OsimFrame* frame_by_path(std::string_view path) const {
    for (const auto& f : model_.frames()) {
      if (f.path == path) return &f;
    }
    return nullptr;
  }

  core::Result<void> frames(XMLElement* joint, const std::string& owner) {
    XMLElement* holder = joint->FirstChildElement("frames");
    if (holder == nullptr) return core::ok();
    for (XMLElement* f = holder->FirstChildElement("PhysicalOffsetFrame"); f != nullptr;
         f = f->NextSiblingElement("PhysicalOffsetFrame")) {
      const char* n = f->Attribute("name");
      const std::string path = owner + "/" + (n != nullptr ? n : "");
      const skeleton::OsimFrame* frame = frame_by_path(path);
      const XMLElement* sp = f->FirstChildElement("socket_parent");
      const skeleton::OsimFrame* parent =
          sp != nullptr ? frame_by_path(resolve_path(path, text_of(sp))) : nullptr;
      if (frame == nullptr || parent == nullptr) {
        return error(f, ErrorCode::kInvalidArgument,
                     fmt::format("{} (or its socket_parent) is not a frame of the model being "
                                 "written",
                                 describe(f)));
      }
      // The translation in the socket parent's frame (a body's own frame is the identity).
      const bool on_body =
          parent->path == model_.frames()[parent->body.index()].path &&
          parent->body_from_frame.translation.isZero(0.0) &&
          parent->body_from_frame.rotation.coeffs().isApprox(math::Quat::Identity().coeffs(), 0.0);
      const math::Vec3 t =
          on_body ? frame->body_from_frame.translation
                  : (parent->body_from_frame.inverse() * frame->body_from_frame).translation;
      set_child(doc_, f, "translation", vec(t));
    }
    return core::ok();
  }

  // The function element of a TransformAxis (the first child other than its properties).
  static XMLElement* function_of(XMLElement* axis) {
    for (XMLElement* c = axis->FirstChildElement(); c != nullptr; c = c->NextSiblingElement()) {
      const std::string_view tag = c->Name();
      if (tag != "coordinates" && tag != "axis") return c;
    }
    return nullptr;
  }

  // The product of the scales of MultiplierFunctions nested inside `mf` (not its own).
  static double inner_scale(const XMLElement* mf) {
    double product = 1.0;
    const XMLElement* holder = mf->FirstChildElement("function");
    const XMLElement* inner = holder != nullptr ? holder->FirstChildElement() : nullptr;
    while (inner != nullptr && std::strcmp(inner->Name(), "MultiplierFunction") == 0) {
      double s = 1.0;
      if (const XMLElement* se = inner->FirstChildElement("scale")) {
        s = std::strtod(text_of(se).c_str(), nullptr);
      }
      product *= s;
      holder = inner->FirstChildElement("function");
      inner = holder != nullptr ? holder->FirstChildElement() : nullptr;
    }
    return product;
  }

  core::Result<XMLElement*> shape_element(const XMLElement* at, const skeleton::OsimFunction& f) {
    if (const auto* c = std::get_if<skeleton::OsimConstant>(&f.shape)) {
      XMLElement* e = doc_.NewElement("Constant");
      e->SetAttribute("name", "function");
      set_child(doc_, e, "value", number(c->value));
      return e;
    }
    if (const auto* l = std::get_if<skeleton::OsimLinear>(&f.shape)) {
      XMLElement* e = doc_.NewElement("LinearFunction");
      e->SetAttribute("name", "function");
      set_child(doc_, e, "coefficients",
                fmt::format("{} {}", number(l->slope), number(l->intercept)));
      return e;
    }
    return error(at, ErrorCode::kUnsupported,
                 fmt::format("{}: the writer creates only Constant and LinearFunction elements",
                             describe(at)));
  }

  core::Result<void> translations(XMLElement* joint, const skeleton::OsimJoint& j) {
    static constexpr std::array<const char*, 3> kNames = {"translation1", "translation2",
                                                          "translation3"};
    XMLElement* st = joint->FirstChildElement("SpatialTransform");
    if (st == nullptr) {
      st = doc_.NewElement("SpatialTransform");
      joint->InsertEndChild(st);
    }
    // A translation axis the file leaves out that now has a multiplier: written in full.
    std::array<bool, 3> present{};
    for (XMLElement* a = st->FirstChildElement("TransformAxis"); a != nullptr;
         a = a->NextSiblingElement("TransformAxis")) {
      const char* n = a->Attribute("name");
      for (std::size_t k = 0; k < 3; ++k) {
        present[k] = present[k] || (n != nullptr && std::strcmp(n, kNames[k]) == 0);
      }
    }
    for (std::size_t k = 0; k < 3; ++k) {
      const skeleton::OsimTransformAxis& axis = j.transform[3 + k];
      if (present[k] || !axis.function.multiplier) continue;
      XMLElement* a = doc_.NewElement("TransformAxis");
      a->SetAttribute("name", kNames[k]);
      st->InsertEndChild(a);
      set_child(doc_, a, "coordinates",
                axis.coordinate.valid() ? model_.coordinates()[axis.coordinate.index()].name
                                        : std::string());
      set_child(doc_, a, "axis", vec(axis.axis));
    }
    for (XMLElement* a = st->FirstChildElement("TransformAxis"); a != nullptr;
         a = a->NextSiblingElement("TransformAxis")) {
      const char* n = a->Attribute("name");
      std::size_t k = 0;
      while (k < 3 && (n == nullptr || std::strcmp(n, kNames[k]) != 0)) ++k;
      if (k == 3) continue;
      const skeleton::OsimFunction& f = j.transform[3 + k].function;
      if (!f.multiplier) continue;
      XMLElement* fe = function_of(a);
      if (fe != nullptr && std::strcmp(fe->Name(), "MultiplierFunction") == 0) {
        set_child(doc_, fe, "scale", number(f.scale / inner_scale(fe)));
        continue;
      }
      XMLElement* inner = fe;
      if (inner == nullptr) {
        auto made = shape_element(a, f);
        if (!made) return made.error();
        inner = *made;
      }
      XMLElement* mf = doc_.NewElement("MultiplierFunction");
      mf->SetAttribute("name", "function");
      if (fe != nullptr) {
        a->InsertAfterChild(fe, mf);
      } else {
        a->InsertEndChild(mf);
      }
      XMLElement* holder = doc_.NewElement("function");
      mf->InsertEndChild(holder);
      holder->InsertEndChild(inner);  // moves an existing element
      set_child(doc_, mf, "scale", number(f.scale));
    }
    return core::ok();
  }

  XMLDocument& doc_;
  const skeleton::OsimModel& model_;
  detail::XmlReader reader_;
};

}  // namespace

core::Result<std::string> format_osim(std::string_view original, const skeleton::OsimModel& model,
                                      std::string_view name) {
  XMLDocument doc;
  if (doc.Parse(original.data(), original.size()) != tinyxml2::XML_SUCCESS) {
    return core::parse_error(
        fmt::format("malformed XML: {}", doc.ErrorStr() != nullptr ? doc.ErrorStr() : "?"),
        {std::string(name), doc.ErrorLineNum(), 0, -1});
  }
  Writer w(doc, model, name);
  XMLElement* root = doc.RootElement();
  if (root == nullptr) return core::parse_error("the file has no XML element", {std::string(name)});
  XMLElement* model_element = root;
  if (std::strcmp(root->Name(), "OpenSimDocument") == 0) {
    if (root->IntAttribute("Version", 0) < kFirstVersion4) {
      return w.error(root, ErrorCode::kUnsupported,
                     "kinema writes into OpenSim 4 documents (Version 40000 and later): open and "
                     "save the model in OpenSim 4 first");
    }
    model_element = root->FirstChildElement("Model");
  } else if (std::strcmp(root->Name(), "Model") != 0) {
    model_element = nullptr;
  }
  if (model_element == nullptr) {
    return w.error(root, ErrorCode::kParse,
                   "an .osim file needs a <Model> (inside <OpenSimDocument>)");
  }
  if (!model.name().empty()) model_element->SetAttribute("name", model.name().c_str());
  KINEMA_TRY(w.bodies(model_element));
  KINEMA_TRY(w.joints(model_element));
  KINEMA_TRY(w.markers(model_element));
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return std::string(printer.CStr(), static_cast<std::size_t>(printer.CStrSize() - 1));
}

core::Result<void> write_osim(const std::filesystem::path& file,
                              const std::filesystem::path& original_file,
                              const skeleton::OsimModel& model) {
  auto text = core::read_file(original_file);
  if (!text) return text.error();
  auto out = format_osim(*text, model, original_file.string());
  if (!out) return out.error();
  return core::write_file_atomic(file, *out);
}

}  // namespace kinema::io
