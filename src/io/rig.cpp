// Rig files by extension (io/rig.hpp); the formats are rig_json.cpp, rig_toml.cpp, rig_yaml.cpp.
#include "kinema/io/rig.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>

#include "json_reader.hpp"

#include "kinema/core/file.hpp"

namespace kinema::io {

using core::ErrorCode;
using mocap::Rig;

core::Result<void> RigReadOptions::validate() const {
  if (!(length_unit_m > 0.0) || !std::isfinite(length_unit_m))
    return core::invalid_argument("the rig length unit must be a positive number of metres");
  return core::ok();
}

core::Result<RigFormat> rig_format_of(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  if (ext == ".json") return RigFormat::kJson;
  if (ext == ".toml") return RigFormat::kToml;
  if (ext == ".yml" || ext == ".yaml") return RigFormat::kOpenCvYaml;
  return core::make_error(
      ErrorCode::kInvalidArgument,
      fmt::format("'{}': a rig file ends in .json, .toml or .yml/.yaml", file.string()));
}

core::Result<Rig> read_rig(const std::filesystem::path& file, const RigReadOptions& options) {
  KINEMA_GET(format, rig_format_of(file));
  KINEMA_GET(text, core::read_file(file));
  switch (*format) {
    case RigFormat::kJson:
      return parse_rig_json(*text, file.string());
    case RigFormat::kToml:
      return parse_rig_toml(*text, file.string(), options);
    case RigFormat::kOpenCvYaml:
      return parse_rig_opencv_yaml(*text, file.string(), options);
  }
  return core::make_error(ErrorCode::kInvalidArgument, "unknown rig format");
}

core::Result<void> write_rig(const std::filesystem::path& file, const Rig& rig) {
  KINEMA_GET(format, rig_format_of(file));
  core::Result<std::string> text = core::make_error(ErrorCode::kUnsupported, "");
  switch (*format) {
    case RigFormat::kJson:
      text = format_rig_json(rig);
      break;
    case RigFormat::kToml:
      text = format_rig_toml(rig);
      break;
    case RigFormat::kOpenCvYaml:
      return core::make_error(
          ErrorCode::kUnsupported,
          fmt::format("'{}': kinema reads OpenCV YAML but writes rigs as .json or .toml",
                      file.string()));
  }
  if (!text) return text.error();
  return core::write_file_atomic(file, *text);
}

}  // namespace kinema::io
