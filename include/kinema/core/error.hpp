#pragma once
/// @file
/// The error type carried by `Result<T>`: what went wrong (a code and a human sentence) and where
/// (file, line, column or byte offset). Used for every failure caused by untrusted input.

#include <cstdint>
#include <string>
#include <string_view>

namespace kinema::core {

/// Broad class of a failure; the message says the rest.
enum class ErrorCode : std::uint8_t {
  kInvalidArgument,  ///< A value given by the caller is outside what the function accepts.
  kParse,            ///< Text or bytes that do not follow the expected format.
  kIo,               ///< The operating system refused a read or a write.
  kOutOfRange,       ///< A number is valid but outside the accepted range.
  kUnsupported,      ///< A valid input using a feature kinema does not implement.
  kNumerical,        ///< A computation could not produce a trustworthy result.
};

/// Short lower-case name of a code, e.g. "parse error".
[[nodiscard]] std::string_view to_string(ErrorCode code) noexcept;

/// Where in an input an error was found. Every field is optional: an empty file name, a line of 0
/// and a byte offset of -1 mean "not known".
struct SourceLocation {
  std::string file;               ///< File name or a label such as "<stdin>".
  std::int64_t line = 0;          ///< 1-based line number; 0 if not applicable.
  std::int64_t column = 0;        ///< 1-based column; 0 if not known.
  std::int64_t byte_offset = -1;  ///< 0-based byte offset in a binary input; -1 if not known.

  /// True when no field is set.
  [[nodiscard]] bool empty() const noexcept {
    return file.empty() && line == 0 && column == 0 && byte_offset < 0;
  }
  /// "file:line:column", "file:byte 1234", "line 3" … whichever fields are set.
  [[nodiscard]] std::string to_string() const;
};

/// A failure caused by input: a code, one human sentence and a location.
struct Error {
  ErrorCode code = ErrorCode::kInvalidArgument;
  std::string message;      ///< One sentence, no trailing newline, no location inside.
  SourceLocation location;  ///< Where; may be empty.

  /// One line: "<location>: <message>", or just the message when the location is empty.
  [[nodiscard]] std::string to_string() const;
};

/// Builds an Error; the usual way to fail inside a function returning `Result<T>`.
[[nodiscard]] Error make_error(ErrorCode code, std::string message, SourceLocation location = {});
/// make_error(kInvalidArgument, …): a value the caller gave that the function refuses.
[[nodiscard]] Error invalid_argument(std::string message, SourceLocation location = {});
/// make_error(kNumerical, …): a computation that could not produce a trustworthy result.
[[nodiscard]] Error numerical_error(std::string message, SourceLocation location = {});
/// make_error(kParse, …): text or bytes that do not follow their format.
[[nodiscard]] Error parse_error(std::string message, SourceLocation location = {});

}  // namespace kinema::core
