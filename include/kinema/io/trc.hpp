#pragma once
/// @file
/// TRC marker trajectories (Motion Analysis' "PathFileType 4 (X/Y/Z)" text format, OpenSim's marker
/// input): a header with the data rate, frame and marker counts and the length unit, a marker-name
/// row, an X1 Y1 Z1 … row, then one tab-separated row per frame (frame number, time, x y z per
/// marker). Empty fields (and "NaN") are occluded samples.
///
/// Units: positions are metres inside (mocap::MarkerTrajectories); the file's unit (mm, cm, m, in,
/// ft — case-insensitive) is converted at the boundary and remembered for writing back.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"
#include "kinema/mocap/camera/marker_trajectories.hpp"

namespace kinema::io {

/// The contents of a TRC file: the trajectories (metres; DataRate is their frame rate) and the
/// rest of its header, kept to write the file back as it was.
struct TrcData {
  mocap::MarkerTrajectories trajectories{};  ///< Names, DataRate, times and positions (metres).
  double camera_rate = 0.0;                  ///< As in the header (informational).
  std::string units = "m";  ///< The file's length unit, as written there ("mm", "m", …).
  double orig_data_rate = 0.0;
  int orig_data_start_frame = 1;
  int orig_num_frames = 0;
  std::string source_name{};         ///< The PathFileType line's last field (a file name or tool).
  std::vector<int> frame_numbers{};  ///< Per frame, from the Frame# column.
  /// What a tolerant read overlooked, one sentence each starting with file:line (empty after a
  /// strict read, and never written back).
  std::vector<std::string> warnings{};

  /// The first frame number (the Frame# of row 0; 1 when empty).
  [[nodiscard]] int first_frame() const noexcept {
    return frame_numbers.empty() ? 1 : frame_numbers.front();
  }
};

/// Metres per file unit for a TRC unit name (mm, cm, m, in, ft; case-insensitive), or 0 when
/// unknown.
[[nodiscard]] double trc_unit_scale(std::string_view units) noexcept;

/// How strictly parse_trc holds the header's marker count to the columns.
struct TrcReadOptions {
  /// false (the default): NumMarkers, the name row and every data row must agree. true: for
  /// exports whose counts disagree (Motion Analysis files announcing more markers than they name,
  /// rows carrying more markers' columns than either): the markers are the named ones plus as many
  /// as the widest data row carries, those without a name called `unnamed_<k>` (k their 1-based
  /// column group, as in Xk Yk Zk; `_2`, `_3` … appended should a name be taken); the header's
  /// count is then informational, and TrcData::warnings says what was overlooked.
  bool tolerant = false;
};

/// Parses TRC text. Always accepted: CRLF, trailing tabs, blank lines, a data row with trailing
/// empty fields, fewer rows than NumFrames (the rows present are kept; the count is the rows
/// read). Fails with kParse at `name`:line:column, one sentence: an empty or truncated header, a
/// header value that is not a number, an unknown unit, a field that is not a number, and (unless
/// `options.tolerant`) a marker count that disagrees with the name row or a data row with more
/// fields than the markers named. Cost: one pass over the text (two when tolerant).
[[nodiscard]] core::Result<TrcData> parse_trc(std::string_view text,
                                              std::string_view name = "<trc>",
                                              const TrcReadOptions& options = {});
/// Reads and parses a TRC file (see parse_trc).
[[nodiscard]] core::Result<TrcData> read_trc(const std::filesystem::path& file,
                                             const TrcReadOptions& options = {});

struct TrcWriteOptions {
  int decimals = 5;  ///< Digits after the decimal point (0–17), in the file's unit.
};

/// Formats TRC text (in `data.units`). Fails with kInvalidArgument for an unknown unit, a
/// non-positive rate, mismatched array sizes, a marker name with a tab or newline, or bad decimals.
[[nodiscard]] core::Result<std::string> format_trc(const TrcData& data,
                                                   const TrcWriteOptions& options = {});
/// Writes a TRC file atomically (temporary file, then rename).
[[nodiscard]] core::Result<void> write_trc(const std::filesystem::path& file, const TrcData& data,
                                           const TrcWriteOptions& options = {});

/// The TRC header kinema writes for trajectories: every rate their frame rate, frames numbered
/// from 1, metres, `source_name` on the PathFileType line.
[[nodiscard]] TrcData trc_of(mocap::MarkerTrajectories trajectories, std::string source_name);

/// Writes trajectories as a TRC file (trc_of with the file's name as source) atomically. Fails
/// with kInvalidArgument when MarkerTrajectories::validate or format_trc does.
[[nodiscard]] core::Result<void> write_trc(const std::filesystem::path& file,
                                           const mocap::MarkerTrajectories& trajectories,
                                           const TrcWriteOptions& options = {});

}  // namespace kinema::io
