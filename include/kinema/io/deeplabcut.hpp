#pragma once
/// @file
/// DeepLabCut's CSV output (also what anipose and DLC-trained SLEAP exports write as plain text):
/// one file per camera and video, three header rows — scorer, bodyparts, coords — then one row
/// per frame with x, y and likelihood per bodypart:
///
///   scorer,DLC_resnet50_mouseJan1shuffle1_5000,DLC_resnet50_…,DLC_resnet50_…,…
///   bodyparts,snout,snout,snout,leftear,…
///   coords,x,y,likelihood,x,y,…
///   0,412.3,230.1,0.998,398.4,…
///
/// Multi-animal files add an "individuals" row after the scorer (one individual is read); labelled
/// data ("CollectedData") have x and y without likelihood, and index columns before them (empty in
/// the header rows). Pixels as in mocap/camera/camera.hpp (DeepLabCut's are OpenCV's: the origin at
/// the centre of the top-left pixel).
#include <filesystem>
#include <string>
#include <string_view>

#include "kinema/core/result.hpp"
#include "kinema/mocap/camera/observation.hpp"

namespace kinema::io {

struct DeepLabCutReadOptions {
  /// Which individual of a multi-animal file (0: the first its "individuals" row names, in order);
  /// ignored for single-animal files.
  int individual = 0;

  /// kInvalidArgument when `individual` is negative.
  [[nodiscard]] core::Result<void> validate() const;
};

/// Parses one DeepLabCut CSV file as the labelled observations of one camera named `camera`:
/// markers are the bodyparts in column order, frames the data rows in order (the index columns are
/// not read), the likelihood each point's weight (1 without a likelihood column). An empty or NaN
/// x or y is a point not seen. LF or CRLF lines; cells may be double-quoted. Fails with kParse at
/// `name`:line:column for header rows that are not scorer[, individuals], bodyparts, coords;
/// coords other than x, y[, likelihood] per bodypart; a bodypart listed twice; a row whose cell
/// count differs from the header's; a cell that is not a number, an infinite number or a negative
/// likelihood; and with kInvalidArgument for an individual the file lacks.
[[nodiscard]] core::Result<mocap::TakeObservations> parse_deeplabcut_csv(
    std::string_view text, std::string_view camera, std::string_view name = "<deeplabcut>",
    const DeepLabCutReadOptions& options = {});

/// Reads every .csv file of `directory` (sorted by name), one per camera, the camera named by the
/// file's stem (as in the rig: "cam1.csv" is camera "cam1"). Every file must list the same
/// bodyparts (in any order: they are matched by name to the first file's) and the same number of
/// frames. Fails with kIo for an unreadable directory or one without .csv files, like
/// parse_deeplabcut_csv for a file, and with kInvalidArgument located at the file whose bodyparts
/// or frame count differ from the first file's.
[[nodiscard]] core::Result<mocap::TakeObservations> read_deeplabcut_directory(
    const std::filesystem::path& directory, const DeepLabCutReadOptions& options = {});

/// True when `directory` holds at least one .csv file (a DeepLabCut directory rather than
/// OpenPose's camera sub-directories); false for anything unreadable.
[[nodiscard]] bool is_deeplabcut_directory(const std::filesystem::path& directory);

}  // namespace kinema::io
