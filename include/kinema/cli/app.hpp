#pragma once
/// @file
/// The `kinema` command line as a library function, so that every command is testable in-process.
/// apps/kinema/main.cpp only forwards to run().

#include <iosfwd>
#include <span>
#include <string>

namespace kinema::cli {

/// Exit statuses of the command line.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  ///< The command ran but its job failed (e.g. a check).
inline constexpr int kExitUsage = 2;    ///< Bad arguments or bad input: one line on `err`.

/// Runs the command line `args` (without the program name) reading `in`, writing results to `out`
/// and diagnostics to `err`. Never throws; errors are one line on `err` and kExitUsage.
[[nodiscard]] int run(std::span<const std::string> args, std::istream& in, std::ostream& out,
                      std::ostream& err);

}  // namespace kinema::cli
