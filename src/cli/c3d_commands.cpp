// `kinema c3d info`, `kinema c3d analog` and the marker half of `kinema convert` (C3D ↔ TRC).
#include <fmt/format.h>

#include <cmath>
#include <memory>
#include <ostream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command_support.hpp"
#include "rot_commands.hpp"

#include "kinema/cli/app.hpp"
#include "kinema/core/file.hpp"
#include "kinema/io/c3d.hpp"
#include "kinema/io/trc.hpp"

namespace kinema::cli::detail {
namespace {

using nlohmann::json;

json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// `items` cut into lists of n (the innermost dimension first).
std::vector<json> grouped(const std::vector<json>& items, std::size_t n) {
  std::vector<json> out;
  for (std::size_t i = 0; n > 0 && i + n <= items.size(); i += n)
    out.emplace_back(std::vector<json>(items.begin() + static_cast<std::ptrdiff_t>(i),
                                       items.begin() + static_cast<std::ptrdiff_t>(i + n)));
  return out;
}

// A parameter's values nested by its dimensions (the first innermost, as it varies fastest);
// CHAR parameters as strings (their first dimension is the string length).
json values_of(const io::C3dParameter& p) {
  const bool chars = p.type == io::C3dType::kChar;
  std::vector<json> items;
  if (chars) {
    const auto strings = p.strings();
    if (p.dimensions.size() <= 1) return strings.empty() ? json("") : json(strings.front());
    items.assign(strings.begin(), strings.end());
  } else {
    if (p.dimensions.empty()) return p.numbers.empty() ? json(nullptr) : number(p.numbers[0]);
    for (double v : p.numbers) items.push_back(number(v));
  }
  // Numbers nest by every dimension but the last; strings by those after the string length.
  for (std::size_t d = chars ? 1 : 0; d + 1 < p.dimensions.size(); ++d)
    items = grouped(items, static_cast<std::size_t>(p.dimensions[d]));
  return items;
}

json info_json(const io::C3dFile& f) {
  json doc;
  doc["processor"] = std::string(to_string(f.processor));
  doc["storage"] = std::string(to_string(f.storage));
  doc["points"] = {{"count", f.point_count()},     {"frames", f.frame_count},
                   {"first_frame", f.first_frame}, {"rate", number(f.point_rate_hz)},
                   {"units", f.point_units},       {"labels", f.point_labels}};
  doc["analog"] = {{"count", f.analog_count()},
                   {"rate", number(f.analog_rate_hz)},
                   {"samples_per_frame", f.analog_samples_per_frame},
                   {"labels", f.analog_labels},
                   {"units", f.analog_units}};
  doc["events"] = json::array();
  for (const auto& e : f.events)
    doc["events"].push_back(
        {{"label", e.label}, {"time", number(e.time_s)}, {"context", e.context}});
  doc["force_platforms"] = json::array();
  for (const auto& fp : f.force_platforms) {
    json corners = json::array();
    for (const auto& c : fp.corners)
      corners.push_back({number(c.x()), number(c.y()), number(c.z())});
    doc["force_platforms"].push_back(
        {{"type", fp.type},
         {"corners", corners},
         {"origin", {number(fp.origin.x()), number(fp.origin.y()), number(fp.origin.z())}},
         {"channels", fp.channels}});
  }
  doc["rotations"] = {{"count", f.rotations.count()},
                      {"rate", number(f.rotations.rate_hz)},
                      {"labels", f.rotations.labels}};
  json parameters = json::object();
  for (const auto& p : f.parameters) parameters[p.group + ":" + p.name] = values_of(p);
  doc["parameters"] = std::move(parameters);
  doc["warnings"] = f.warnings;
  return doc;
}

struct InfoOptions {
  std::string file;
  bool json = false;
};

int run_info(const InfoOptions& o, const CommandContext& context) {
  const char* const who = "kinema c3d info: ";
  auto f = io::read_c3d(o.file);
  if (!f) return fail(context, who, f.error());
  for (const auto& w : f->warnings) context.err << who << o.file << ": " << w << '\n';
  if (o.json) {
    context.out << info_json(*f).dump() << '\n';
    return kExitOk;
  }
  context.out << fmt::format(
      "{}: {} processor, {} storage\npoints: {} × {} frames from frame {} at {:.6g} Hz, in {}\n"
      "analog: {} channels at {:.6g} Hz ({} samples per frame)\nevents: {}\nforce platforms: {}\n"
      "rotations: {} rigid bodies at {:.6g} Hz\nparameters: {} in {} groups\n",
      o.file, to_string(f->processor), to_string(f->storage), f->point_count(), f->frame_count,
      f->first_frame, f->point_rate_hz, f->point_units, f->analog_count(), f->analog_rate_hz,
      f->analog_samples_per_frame, f->events.size(), f->force_platforms.size(),
      f->rotations.count(), f->rotations.rate_hz, f->parameters.size(), f->groups.size());
  return kExitOk;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string quoted = "\"";
  for (char c : s) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

struct AnalogOptions {
  std::string input;
  std::string output;
};

int run_analog(const AnalogOptions& o, const CommandContext& context) {
  const char* const who = "kinema c3d analog: ";
  auto f = io::read_c3d(o.input);
  if (!f) return fail(context, who, f.error());
  if (f->analog_count() == 0) return fail(context, who, o.input + " holds no analog channels");
  std::string csv;
  for (std::size_t c = 0; c < f->analog_count(); ++c)
    csv += (c == 0 ? "" : ",") + csv_field(f->analog_labels[c].empty()
                                               ? fmt::format("channel{}", c + 1)
                                               : f->analog_labels[c]);
  csv += '\n';
  const std::size_t samples = f->analog.size() / f->analog_count();
  for (std::size_t s = 0; s < samples; ++s) {
    for (std::size_t c = 0; c < f->analog_count(); ++c)
      csv += fmt::format("{}{:.9g}", c == 0 ? "" : ",", f->analog[s * f->analog_count() + c]);
    csv += '\n';
  }
  if (auto w = core::write_file_atomic(o.output, csv); !w) return fail(context, who, w.error());
  context.out << fmt::format("{}: {} channels × {} samples at {:.6g} Hz\n", o.output,
                             f->analog_count(), samples, f->analog_rate_hz);
  return kExitOk;
}

}  // namespace

bool is_marker_file(std::string_view path) {
  const std::string ext = lower_extension(path);
  return ext == ".c3d" || ext == ".trc";
}

int run_marker_convert(const std::string& input, const std::string& output, bool integer,
                       const CommandContext& context) {
  const char* const who = "kinema convert: ";
  const auto is_c3d = [](std::string_view p) { return lower_extension(p) == ".c3d"; };
  if (!is_marker_file(output))
    return fail(context, who,
                fmt::format("marker input converts to .c3d or .trc, not '{}'", output));
  io::C3dFile c3d;
  if (is_c3d(input)) {
    auto f = io::read_c3d(input);
    if (!f) return fail(context, who, f.error());
    for (const auto& w : f->warnings) context.err << who << input << ": " << w << '\n';
    c3d = std::move(*f);
  } else {
    auto trc = io::read_trc(input);
    if (!trc) return fail(context, who, trc.error());
    c3d = io::c3d_of(trc->trajectories, trc->units);
  }
  core::Result<void> written = core::ok();
  if (is_c3d(output)) {
    written = io::write_c3d(
        output, c3d, {.storage = integer ? io::C3dStorage::kInteger : io::C3dStorage::kFloat});
  } else {
    if (integer) return fail(context, who, "--integer applies to C3D output");
    auto t = io::trajectories_of(c3d);
    if (!t) return fail(context, who, t.error());
    io::TrcData trc = io::trc_of(std::move(*t), input);
    // In the file's unit, as C3D files keep theirs (mm, usually).
    if (io::trc_unit_scale(c3d.point_units) > 0.0) trc.units = c3d.point_units;
    written = io::write_trc(output, trc);
  }
  if (!written) return fail(context, who, written.error());
  context.out << fmt::format("{}: {} markers, {} frames at {:.6g} Hz\n", output, c3d.point_count(),
                             c3d.frame_count, c3d.point_rate_hz);
  return kExitOk;
}

void add_c3d_commands(CLI::App& app, const CommandContext& context, std::function<int()>& action) {
  CLI::App* group = app.add_subcommand(
      "c3d", "C3D motion-capture files: summary and analog channels (docs/io.md)");
  group->require_subcommand(1);
  auto info = std::make_shared<InfoOptions>();
  CLI::App* i = group->add_subcommand(
      "info",
      "Processor, storage, points (count, frames, first frame, rate, unit, labels), analog "
      "channels, events (seconds), force platforms, ROTATION rigid bodies (count, rate, labels) "
      "and every parameter. --json prints one JSON document; what the reader tolerated is "
      "printed on stderr.");
  i->add_option("file", info->file, "C3D file")->required();
  i->add_flag("--json", info->json, "Print JSON instead of text");
  i->callback(
      [info, context, &action] { action = [info, context] { return run_info(*info, context); }; });
  auto analog = std::make_shared<AnalogOptions>();
  CLI::App* a = group->add_subcommand(
      "analog",
      "Write the analog channels as CSV: a header row of the channel labels, then one row per "
      "analog sample of scaled values ((raw - OFFSET) * SCALE * GEN_SCALE, in ANALOG:UNITS)");
  a->add_option("input", analog->input, "C3D file")->required();
  a->add_option("-o,--output", analog->output, "CSV file to write")->required();
  a->callback([analog, context, &action] {
    action = [analog, context] { return run_analog(*analog, context); };
  });
}

}  // namespace kinema::cli::detail
