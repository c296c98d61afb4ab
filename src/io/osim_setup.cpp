#include "kinema/io/osim_setup.hpp"

#include <fmt/format.h>
#include <tinyxml2.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>

#include "osim_xml.hpp"

#include "kinema/core/file.hpp"

namespace kinema::io {
namespace {

using core::ErrorCode;
using detail::describe;
using detail::text_of;
using detail::words;
using tinyxml2::XMLElement;

class Reader : public detail::XmlReader {
 public:
  using XmlReader::XmlReader;

  // Text of child `tag` (empty when absent).
  static std::string child_text(const XMLElement* parent, const char* tag) {
    const XMLElement* e = parent->FirstChildElement(tag);
    return e != nullptr ? text_of(e) : std::string();
  }

  core::Result<std::optional<std::pair<double, double>>> time_range(
      const XMLElement* parent) const {
    const XMLElement* e = parent->FirstChildElement("time_range");
    if (e == nullptr) return std::optional<std::pair<double, double>>{};
    auto v = child_numbers(parent, "time_range", 2, {});
    if (!v) return v.error();
    if (!((*v)[0] <= (*v)[1])) {
      return error(e, ErrorCode::kParse,
                   fmt::format("<time_range> of {} runs backwards ({} to {})", describe(parent),
                               (*v)[0], (*v)[1]));
    }
    return std::optional<std::pair<double, double>>{std::pair{(*v)[0], (*v)[1]}};
  }

  // A number that may be written "Infinity" / "inf".
  core::Result<double> weight_or_infinity(const XMLElement* parent, const char* tag,
                                          double fallback) const {
    const XMLElement* e = parent->FirstChildElement(tag);
    if (e == nullptr) return fallback;
    std::string t = text_of(e);
    std::transform(t.begin(), t.end(), t.begin(), [](char c) {
      return static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    });
    if (t == "infinity" || t == "inf") return std::numeric_limits<double>::infinity();
    return child_number(parent, tag, fallback);
  }

  core::Result<OsimTaskSet> tasks(const XMLElement* set) const {
    OsimTaskSet out;
    if (set == nullptr) return out;
    if (const char* f = set->Attribute("file"); f != nullptr && *f != '\0') {
      out.task_set_file = f;
      return out;
    }
    const XMLElement* objects = set->FirstChildElement("objects");
    if (objects == nullptr) return out;
    for (const XMLElement* t = objects->FirstChildElement(); t != nullptr;
         t = t->NextSiblingElement()) {
      const std::string_view tag = t->Name();
      if (tag != "IKMarkerTask" && tag != "IKCoordinateTask") continue;
      auto n = name_of(t);
      if (!n) return n.error();
      auto apply = child_bool(t, "apply", true);
      if (!apply) return apply.error();
      if (tag == "IKMarkerTask") {
        auto w = child_number(t, "weight", 1.0);
        if (!w) return w.error();
        out.markers.push_back({*n, *apply, *w});
        continue;
      }
      auto w = child_number(t, "weight", 0.0);
      if (!w) return w.error();
      auto v = child_number(t, "value", 0.0);
      if (!v) return v.error();
      OsimCoordinateTarget target = OsimCoordinateTarget::kDefaultValue;
      if (const XMLElement* vt = t->FirstChildElement("value_type")) {
        const std::string s = text_of(vt);
        if (s == "default_value") {
          target = OsimCoordinateTarget::kDefaultValue;
        } else if (s == "manual_value") {
          target = OsimCoordinateTarget::kManualValue;
        } else if (s == "from_file") {
          target = OsimCoordinateTarget::kFromFile;
        } else {
          return error(vt, ErrorCode::kParse,
                       fmt::format("<value_type> of {} is '{}'; it must be default_value, "
                                   "manual_value or from_file",
                                   describe(t), s));
        }
      } else {
        // OpenSim 2.x: a from_file flag, else the given value.
        auto from_file = child_bool(t, "from_file", false);
        if (!from_file) return from_file.error();
        if (*from_file)
          target = OsimCoordinateTarget::kFromFile;
        else if (t->FirstChildElement("value") != nullptr)
          target = OsimCoordinateTarget::kManualValue;
      }
      out.coordinates.push_back({*n, *apply, *w, target, *v});
    }
    return out;
  }
};

int document_version(const XMLElement* root) {
  return std::strcmp(root->Name(), "OpenSimDocument") == 0 ? root->IntAttribute("Version", 0) : 0;
}

// The tool element: the root itself or a child of <OpenSimDocument>.
const XMLElement* tool_element(const XMLElement* root, std::initializer_list<const char*> names) {
  for (const char* n : names) {
    if (std::strcmp(root->Name(), n) == 0) return root;
    if (const XMLElement* e = root->FirstChildElement(n)) return e;
  }
  return nullptr;
}

core::Result<const XMLElement*> parse_document(tinyxml2::XMLDocument& doc, std::string_view text,
                                               std::string_view name) {
  if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS) {
    return core::parse_error(
        fmt::format("malformed XML: {}", doc.ErrorStr() != nullptr ? doc.ErrorStr() : "?"),
        {std::string(name), doc.ErrorLineNum(), 0, -1});
  }
  if (doc.RootElement() == nullptr)
    return core::parse_error("the file has no XML element", {std::string(name)});
  return doc.RootElement();
}

// Reads the task set named by `set.task_set_file`, relative to `setup`'s folder.
core::Result<void> load_task_file(const std::filesystem::path& setup, OsimTaskSet& set) {
  if (set.task_set_file.empty()) return core::ok();
  const std::filesystem::path file = osim_setup_path(setup, set.task_set_file);
  auto text = core::read_file(file);
  if (!text) return text.error();
  tinyxml2::XMLDocument doc;
  const std::string name = file.string();
  auto root = parse_document(doc, *text, name);
  if (!root) return root.error();
  const XMLElement* e = tool_element(*root, {"IKTaskSet"});
  const Reader r(name);
  if (e == nullptr)
    return r.error(*root, ErrorCode::kParse, "a task set file needs an <IKTaskSet>");
  auto loaded = r.tasks(e);
  if (!loaded) return loaded.error();
  if (!loaded->task_set_file.empty())
    return r.error(e, ErrorCode::kParse, "a task set file refers to yet another file");
  const std::string file_name = set.task_set_file;
  set = std::move(*loaded);
  set.task_set_file = file_name;
  return core::ok();
}

}  // namespace

std::filesystem::path osim_setup_path(const std::filesystem::path& setup_file,
                                      std::string_view file) {
  const std::string_view f = detail::trim(file);
  std::string lower(f);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](char c) {
    return static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  });
  if (f.empty() || lower == "unassigned") return {};
  const std::filesystem::path p(f);
  if (p.is_absolute()) return p;
  return setup_file.parent_path() / p;
}

core::Result<OsimIkSetup> parse_osim_ik_setup(std::string_view text, std::string_view name) {
  tinyxml2::XMLDocument doc;
  auto root = parse_document(doc, text, name);
  if (!root) return root.error();
  const Reader r(name);
  const XMLElement* tool = tool_element(*root, {"InverseKinematicsTool", "IKTool"});
  if (tool == nullptr) {
    return r.error(*root, ErrorCode::kParse,
                   "an IK setup needs an <InverseKinematicsTool> (OpenSim 3.x, 4.x) or an "
                   "<IKTool> (2.x)");
  }
  OsimIkSetup s;
  s.version = document_version(*root);
  if (const char* n = tool->Attribute("name")) s.name = n;
  s.model_file = Reader::child_text(tool, "model_file");
  auto accuracy = r.child_number(tool, "accuracy", 1e-5);
  if (!accuracy) return accuracy.error();
  s.accuracy = *accuracy;
  auto cw =
      r.weight_or_infinity(tool, "constraint_weight", std::numeric_limits<double>::infinity());
  if (!cw) return cw.error();
  s.constraint_weight = *cw;
  auto errors = r.child_bool(tool, "report_errors", true);
  if (!errors) return errors.error();
  s.report_errors = *errors;
  auto locations = r.child_bool(tool, "report_marker_locations", false);
  if (!locations) return locations.error();
  s.report_marker_locations = *locations;
  auto tasks = r.tasks(tool->FirstChildElement("IKTaskSet"));
  if (!tasks) return tasks.error();
  s.tasks = std::move(*tasks);
  // 3.x / 4.x put the trial at the tool; 2.x in the first IKTrial of its IKTrialSet.
  const XMLElement* trial = tool;
  if (const XMLElement* set = tool->FirstChildElement("IKTrialSet")) {
    const XMLElement* objects = set->FirstChildElement("objects");
    const XMLElement* first = objects != nullptr ? objects->FirstChildElement("IKTrial") : nullptr;
    if (first != nullptr) trial = first;
  }
  s.marker_file = Reader::child_text(trial, "marker_file");
  s.coordinate_file = Reader::child_text(trial, "coordinate_file");
  s.output_motion_file = Reader::child_text(trial, "output_motion_file");
  auto range = r.time_range(trial);
  if (!range) return range.error();
  s.time_range = *range;
  return s;
}

core::Result<OsimIkSetup> read_osim_ik_setup(const std::filesystem::path& file) {
  auto text = core::read_file(file);
  if (!text) return text.error();
  auto s = parse_osim_ik_setup(*text, file.string());
  if (!s) return s;
  KINEMA_TRY(load_task_file(file, s->tasks));
  return s;
}

core::Result<OsimScaleSetup> parse_osim_scale_setup(std::string_view text, std::string_view name) {
  tinyxml2::XMLDocument doc;
  auto root = parse_document(doc, text, name);
  if (!root) return root.error();
  const Reader r(name);
  const XMLElement* tool = tool_element(*root, {"ScaleTool"});
  if (tool == nullptr)
    return r.error(*root, ErrorCode::kParse, "a Scale setup needs a <ScaleTool>");
  OsimScaleSetup s;
  s.version = document_version(*root);
  if (const char* n = tool->Attribute("name")) s.name = n;
  for (auto [tag, field] :
       {std::pair{"mass", &s.mass}, std::pair{"height", &s.height}, std::pair{"age", &s.age}}) {
    auto v = r.child_number(tool, tag, -1.0);
    if (!v) return v.error();
    *field = *v;
  }
  if (const XMLElement* g = tool->FirstChildElement("GenericModelMaker")) {
    s.model_file = Reader::child_text(g, "model_file");
    s.marker_set_file = Reader::child_text(g, "marker_set_file");
  }
  if (const XMLElement* m = tool->FirstChildElement("ModelScaler")) {
    auto apply = r.child_bool(m, "apply", true);
    if (!apply) return apply.error();
    s.scaler_apply = *apply;
    const std::string order = Reader::child_text(m, "scaling_order");
    for (std::string_view w : words(order)) {
      if (w != "measurements" && w != "manualScale") {
        return r.error(m->FirstChildElement("scaling_order"), ErrorCode::kParse,
                       fmt::format("<scaling_order> of {} names '{}'; it lists measurements "
                                   "and manualScale",
                                   describe(m), w));
      }
      s.scaling_order.emplace_back(w);
    }
    const XMLElement* ms = m->FirstChildElement("MeasurementSet");
    const XMLElement* objects = ms != nullptr ? ms->FirstChildElement("objects") : nullptr;
    for (const XMLElement* e = objects != nullptr ? objects->FirstChildElement("Measurement")
                                                  : nullptr;
         e != nullptr; e = e->NextSiblingElement("Measurement")) {
      OsimMeasurement measurement;
      if (const char* n = e->Attribute("name")) measurement.name = n;
      auto a = r.child_bool(e, "apply", true);
      if (!a) return a.error();
      measurement.apply = *a;
      const XMLElement* pairs = e->FirstChildElement("MarkerPairSet");
      const XMLElement* po = pairs != nullptr ? pairs->FirstChildElement("objects") : nullptr;
      for (const XMLElement* p = po != nullptr ? po->FirstChildElement("MarkerPair") : nullptr;
           p != nullptr; p = p->NextSiblingElement("MarkerPair")) {
        const std::string t = Reader::child_text(p, "markers");
        const auto w = words(t);
        if (w.size() != 2) {
          return r.error(p, ErrorCode::kParse,
                         fmt::format("a <MarkerPair> of measurement '{}' names {} markers; it "
                                     "needs two",
                                     measurement.name, w.size()));
        }
        measurement.marker_pairs.emplace_back(std::string(w[0]), std::string(w[1]));
      }
      const XMLElement* bodies = e->FirstChildElement("BodyScaleSet");
      const XMLElement* bo = bodies != nullptr ? bodies->FirstChildElement("objects") : nullptr;
      for (const XMLElement* b = bo != nullptr ? bo->FirstChildElement("BodyScale") : nullptr;
           b != nullptr; b = b->NextSiblingElement("BodyScale")) {
        auto n = r.name_of(b);
        if (!n) return n.error();
        std::vector<std::string> axes;
        const std::string axes_text = Reader::child_text(b, "axes");
        for (std::string_view w : words(axes_text)) {
          if (w != "X" && w != "Y" && w != "Z") {
            return r.error(
                b, ErrorCode::kParse,
                fmt::format("<axes> of {} names '{}'; axes are X, Y and Z", describe(b), w));
          }
          axes.emplace_back(w);
        }
        measurement.bodies.emplace_back(*n, std::move(axes));
      }
      s.measurements.push_back(std::move(measurement));
    }
    const XMLElement* ss = m->FirstChildElement("ScaleSet");
    const XMLElement* so = ss != nullptr ? ss->FirstChildElement("objects") : nullptr;
    for (const XMLElement* e = so != nullptr ? so->FirstChildElement("Scale") : nullptr;
         e != nullptr; e = e->NextSiblingElement("Scale")) {
      auto v = r.child_numbers(e, "scales", 3, {1.0, 1.0, 1.0});
      if (!v) return v.error();
      auto a = r.child_bool(e, "apply", true);
      if (!a) return a.error();
      s.manual_scales.push_back(
          {Reader::child_text(e, "segment"), math::Vec3((*v)[0], (*v)[1], (*v)[2]), *a});
    }
    s.scaler_marker_file = Reader::child_text(m, "marker_file");
    auto range = r.time_range(m);
    if (!range) return range.error();
    s.scaler_time_range = *range;
    auto preserve = r.child_bool(m, "preserve_mass_distribution", false);
    if (!preserve) return preserve.error();
    s.preserve_mass_distribution = *preserve;
    s.scaled_model_file = Reader::child_text(m, "output_model_file");
    s.output_scale_file = Reader::child_text(m, "output_scale_file");
  }
  if (const XMLElement* p = tool->FirstChildElement("MarkerPlacer")) {
    auto apply = r.child_bool(p, "apply", true);
    if (!apply) return apply.error();
    s.placer_apply = *apply;
    auto tasks = r.tasks(p->FirstChildElement("IKTaskSet"));
    if (!tasks) return tasks.error();
    s.placer_tasks = std::move(*tasks);
    s.placer_marker_file = Reader::child_text(p, "marker_file");
    s.placer_coordinate_file = Reader::child_text(p, "coordinate_file");
    auto range = r.time_range(p);
    if (!range) return range.error();
    s.placer_time_range = *range;
    s.placer_output_motion_file = Reader::child_text(p, "output_motion_file");
    s.placed_model_file = Reader::child_text(p, "output_model_file");
    s.placer_output_marker_file = Reader::child_text(p, "output_marker_file");
    auto movement = r.child_number(p, "max_marker_movement", -1.0);
    if (!movement) return movement.error();
    s.max_marker_movement = *movement;
  }
  return s;
}

core::Result<OsimScaleSetup> read_osim_scale_setup(const std::filesystem::path& file) {
  auto text = core::read_file(file);
  if (!text) return text.error();
  auto s = parse_osim_scale_setup(*text, file.string());
  if (!s) return s;
  KINEMA_TRY(load_task_file(file, s->placer_tasks));
  return s;
}

core::Result<std::vector<skeleton::OsimMarker>> parse_osim_marker_set(
    std::string_view text, const skeleton::OsimModel& model, std::string_view name) {
  tinyxml2::XMLDocument doc;
  auto root = parse_document(doc, text, name);
  if (!root) return root.error();
  const Reader r(name);
  const XMLElement* set = tool_element(*root, {"MarkerSet"});
  if (set == nullptr)
    return r.error(*root, ErrorCode::kParse, "a marker set file needs a <MarkerSet>");
  if (const char* f = set->Attribute("file"); f != nullptr && *f != '\0') {
    return r.error(set, ErrorCode::kUnsupported,
                   fmt::format("this <MarkerSet> refers to the file '{}'; read that file", f));
  }
  std::vector<skeleton::OsimMarker> markers;
  const XMLElement* objects = set->FirstChildElement("objects");
  for (const XMLElement* m = objects != nullptr ? objects->FirstChildElement("Marker") : nullptr;
       m != nullptr; m = m->NextSiblingElement("Marker")) {
    auto n = r.name_of(m);
    if (!n) return n.error();
    std::string path;
    if (const XMLElement* s = m->FirstChildElement("socket_parent_frame")) {
      path = detail::resolve_path("/markerset/" + *n, text_of(s));
    } else if (const XMLElement* b = m->FirstChildElement("body")) {
      const std::string body = text_of(b);
      path = body == model.bodies()[0].name ? "/" + body : "/bodyset/" + body;
    } else {
      return r.error(m, ErrorCode::kParse,
                     fmt::format("{} needs a <socket_parent_frame> (4.x) or a <body> (2.x, 3.x)",
                                 describe(m)));
    }
    const auto frames = model.frames();
    const auto it = std::find_if(frames.begin(), frames.end(),
                                 [&](const skeleton::OsimFrame& f) { return f.path == path; });
    if (it == frames.end()) {
      return r.error(m, ErrorCode::kParse,
                     fmt::format("{} is on '{}', which names no frame of model '{}'", describe(m),
                                 path, model.name()));
    }
    auto location = r.child_numbers(m, "location", 3, {0, 0, 0});
    if (!location) return location.error();
    auto fixed = r.child_bool(m, "fixed", false);
    if (!fixed) return fixed.error();
    markers.push_back({*n, skeleton::OsimFrameId{static_cast<std::int32_t>(it - frames.begin())},
                       math::Vec3((*location)[0], (*location)[1], (*location)[2]), *fixed});
  }
  return markers;
}

core::Result<std::vector<skeleton::OsimMarker>> read_osim_marker_set(
    const std::filesystem::path& file, const skeleton::OsimModel& model) {
  auto text = core::read_file(file);
  if (!text) return text.error();
  return parse_osim_marker_set(*text, model, file.string());
}

}  // namespace kinema::io
