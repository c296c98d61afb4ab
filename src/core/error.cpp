#include "kinema/core/error.hpp"

#include <fmt/format.h>

#include "kinema/core/enum_names.hpp"

namespace kinema::core {

std::string_view to_string(ErrorCode code) noexcept {
  switch (code) {
    case ErrorCode::kInvalidArgument:
      return "invalid argument";
    case ErrorCode::kParse:
      return "parse error";
    case ErrorCode::kIo:
      return "i/o error";
    case ErrorCode::kOutOfRange:
      return "out of range";
    case ErrorCode::kUnsupported:
      return "unsupported";
    case ErrorCode::kNumerical:
      return "numerical failure";
  }
  return "unknown error";
}

std::string SourceLocation::to_string() const {
  std::string out = file;
  if (line > 0) {
    out += out.empty() ? fmt::format("line {}", line) : fmt::format(":{}", line);
    if (column > 0) out += fmt::format(":{}", column);
  }
  if (byte_offset >= 0) {
    out +=
        out.empty() ? fmt::format("byte {}", byte_offset) : fmt::format(": byte {}", byte_offset);
  }
  return out;
}

std::string Error::to_string() const {
  if (location.empty()) return message;
  return fmt::format("{}: {}", location.to_string(), message);
}

Error make_error(ErrorCode code, std::string message, SourceLocation location) {
  return Error{code, std::move(message), std::move(location)};
}

Error invalid_argument(std::string message, SourceLocation location) {
  return make_error(ErrorCode::kInvalidArgument, std::move(message), std::move(location));
}

Error numerical_error(std::string message, SourceLocation location) {
  return make_error(ErrorCode::kNumerical, std::move(message), std::move(location));
}

Error parse_error(std::string message, SourceLocation location) {
  return make_error(ErrorCode::kParse, std::move(message), std::move(location));
}

Error unknown_name_error(std::string_view what, std::string_view name,
                         std::span<const std::string_view> names) {
  std::string accepted;
  for (const std::string_view n : names) {
    if (!accepted.empty()) accepted += ", ";
    accepted += n;
  }
  return parse_error(fmt::format("unknown {} '{}'; use one of {}", what, name, accepted));
}

}  // namespace kinema::core
