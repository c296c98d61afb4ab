// `kinema trc info` and `kinema trc convert`: TRC marker files, read strict or tolerant.
#include <fmt/format.h>

#include <cmath>
#include <memory>
#include <ostream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command_support.hpp"
#include "rot_commands.hpp"

#include "kinema/cli/app.hpp"
#include "kinema/io/trc.hpp"

namespace kinema::cli::detail {
namespace {

constexpr const char* kTolerantHelp =
    "Read files whose NumMarkers, marker names and data columns disagree (Motion Analysis "
    "exports): the named markers plus as many as the widest row carries, the unnamed ones called "
    "unnamed_<k>; a warning on stderr says what was overlooked (default: strict, such files are "
    "refused)";

// Reads `file` with --tolerant's choice; the warnings go to stderr, one line each.
core::Result<io::TrcData> read(const std::string& file, bool tolerant, std::string_view who,
                               const CommandContext& context) {
  auto data = io::read_trc(file, {.tolerant = tolerant});
  if (data) {
    for (const std::string& w : data->warnings) context.err << who << "warning: " << w << '\n';
  }
  return data;
}

struct InfoOptions {
  std::string file;
  bool json = false;
  bool tolerant = false;
};

int run_info(const InfoOptions& o, const CommandContext& context) {
  constexpr std::string_view kWho = "kinema trc info: ";
  const auto data = read(o.file, o.tolerant, kWho, context);
  if (!data) return fail(context, kWho, data.error());
  const auto& t = data->trajectories;
  const std::size_t frames = t.frame_count();
  std::vector<std::size_t> seen(t.markers.size(), 0);
  for (std::size_t f = 0; f < frames; ++f) {
    for (std::size_t k = 0; k < t.markers.size(); ++k) seen[k] += t.at(f, k).allFinite() ? 1 : 0;
  }
  auto fraction = [&](std::size_t k) {
    return frames == 0 ? 0.0 : static_cast<double>(seen[k]) / static_cast<double>(frames);
  };
  const double first_time = frames > 0 ? t.times.front() : 0.0;
  const double last_time = frames > 0 ? t.times.back() : 0.0;
  if (o.json) {
    nlohmann::ordered_json doc;
    doc["file"] = o.file;
    doc["markers"] = t.markers.size();
    doc["frames"] = frames;
    doc["frame_rate"] = t.frame_rate;
    doc["units"] = data->units;
    doc["first_frame"] = data->first_frame();
    doc["time_span"] = {first_time, last_time};
    nlohmann::ordered_json markers = nlohmann::ordered_json::array();
    for (std::size_t k = 0; k < t.markers.size(); ++k)
      markers.push_back({{"name", t.markers[k]}, {"seen", fraction(k)}});
    doc["marker_list"] = markers;
    doc["warnings"] = data->warnings;
    context.out << doc.dump(1) << '\n';
    return 0;
  }
  context.out << fmt::format("{}: {} markers, {} frames at {} Hz ({} s to {} s), unit {}\n", o.file,
                             t.markers.size(), frames, t.frame_rate, first_time, last_time,
                             data->units);
  for (std::size_t k = 0; k < t.markers.size(); ++k)
    context.out << fmt::format("{}: seen in {:.1f} % of frames\n", t.markers[k],
                               100.0 * fraction(k));
  return 0;
}

struct ConvertOptions {
  std::string input;
  std::string output;
  std::string units;
  int decimals = 5;
  bool tolerant = false;
};

int run_convert(const ConvertOptions& o, const CommandContext& context) {
  constexpr std::string_view kWho = "kinema trc convert: ";
  if (!o.units.empty() && io::trc_unit_scale(o.units) == 0.0)
    return fail(context, kWho,
                fmt::format("--units must be mm, cm, m, in or ft, not '{}'", o.units));
  auto data = read(o.input, o.tolerant, kWho, context);
  if (!data) return fail(context, kWho, data.error());
  if (!o.units.empty()) data->units = o.units;
  if (auto valid = data->trajectories.validate(); !valid) return fail(context, kWho, valid.error());
  if (auto written = io::write_trc(o.output, *data, {.decimals = o.decimals}); !written)
    return fail(context, kWho, written.error());
  const auto& t = data->trajectories;
  context.out << fmt::format("{}: {} markers, {} frames at {} Hz, unit {}\n", o.output,
                             t.markers.size(), t.frame_count(), t.frame_rate, data->units);
  return 0;
}

}  // namespace

void add_trc_commands(CLI::App& app, const CommandContext& context, std::function<int()>& action) {
  CLI::App* trc = app.add_subcommand("trc", "TRC marker trajectories (Motion Analysis, OpenSim)");
  trc->require_subcommand(1);

  auto info = std::make_shared<InfoOptions>();
  CLI::App* i = trc->add_subcommand(
      "info", "Markers, frames, rate and unit of a TRC file, and how often each marker is seen");
  i->add_option("file", info->file, "TRC file")->required();
  i->add_flag("--json", info->json,
              "One JSON document: file, markers, frames, frame_rate, units, first_frame, "
              "time_span, marker_list [{name, seen}], warnings");
  i->add_flag("--tolerant", info->tolerant, kTolerantHelp);
  i->callback(
      [info, context, &action] { action = [info, context] { return run_info(*info, context); }; });

  auto convert = std::make_shared<ConvertOptions>();
  CLI::App* c = trc->add_subcommand(
      "convert",
      "Rewrite a TRC file consistently (header counts from the data; with --tolerant, a file "
      "whose counts disagree becomes one that any reader takes), optionally in another unit");
  c->add_option("input", convert->input, "TRC file")->required();
  c->add_option("-o,--output", convert->output, "Output TRC file (written atomically)")->required();
  c->add_option("--units", convert->units,
                "Output length unit: mm, cm, m, in or ft (default: "
                "the input's)");
  c->add_option("--decimals", convert->decimals, "Digits after the decimal point (0-17)")
      ->default_val(5);
  c->add_flag("--tolerant", convert->tolerant, kTolerantHelp);
  c->callback([convert, context, &action] {
    action = [convert, context] { return run_convert(*convert, context); };
  });
}

}  // namespace kinema::cli::detail
