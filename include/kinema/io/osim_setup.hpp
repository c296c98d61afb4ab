#pragma once
/// @file
/// OpenSim tool setup files, as plain data for the fitting that reads them: the Inverse Kinematics
/// setup (Setup_IK.xml), the Scale setup (Setup_Scale.xml) and marker set files (a MarkerSet to put
/// on a model). Each comes in the layouts of OpenSim 2.x (Version 2xxxx), 3.x and 4.x:
/// - IK: `<InverseKinematicsTool>` (3.x, 4.x: model_file, marker_file, coordinate_file, time_range,
///   output_motion_file, accuracy, constraint_weight, report_errors, report_marker_locations,
///   IKTaskSet) or `<IKTool>` (2.x: the same at the tool, the trial's files and time range in the
///   first IKTrial of its IKTrialSet).
/// - Scale: `<ScaleTool>` with mass, height, age, GenericModelMaker (model_file, marker_set_file),
///   ModelScaler (apply, scaling_order, MeasurementSet of marker pairs and body axes, ScaleSet of
///   manual scale factors, marker_file, time_range, preserve_mass_distribution, output files) and
///   MarkerPlacer (apply, IKTaskSet, marker_file, coordinate_file, time_range, output files,
///   max_marker_movement).
/// - Tasks: IKMarkerTask (apply, weight), IKCoordinateTask (apply, weight, value_type
///   default_value / manual_value / from_file — 2.x's `from_file` flag read as the last —, value).
/// An IKTaskSet or MarkerSet written as `<IKTaskSet file="tasks.xml"/>` (OpenSim's reference to
/// another file) is read from that file, relative to the setup's folder, by the read_* functions
/// (parse_* report it in `task_set_file` / refuse it for marker sets). File names are kept as
/// written (relative to the setup's folder, "Unassigned" or empty meaning none; see
/// `osim_setup_path`). Lengths in metres (height in millimetres, as OpenSim writes it).
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"
#include "kinema/skeleton/osim_model.hpp"

namespace kinema::io {

/// A marker's weight in an IK (or marker placement) solve.
struct OsimMarkerTask {
  std::string name{};
  bool apply = true;
  double weight = 1.0;
};
/// Where a coordinate task's target comes from.
enum class OsimCoordinateTarget : std::uint8_t { kDefaultValue, kManualValue, kFromFile };
/// A coordinate's weight and target in an IK solve.
struct OsimCoordinateTask {
  std::string name{};
  bool apply = true;
  double weight = 0.0;
  OsimCoordinateTarget target = OsimCoordinateTarget::kDefaultValue;
  double value = 0.0;  ///< The manual target (radians or metres).
};
/// An IKTaskSet, tasks in file order.
struct OsimTaskSet {
  std::vector<OsimMarkerTask> markers{};
  std::vector<OsimCoordinateTask> coordinates{};
  /// The `file` attribute when the set is in another file (parse_* leave the tasks empty).
  std::string task_set_file{};
};

/// An Inverse Kinematics setup.
struct OsimIkSetup {
  int version = 0;  ///< The OpenSimDocument's Version (20302, 30000, 40000, …).
  std::string name{};
  std::string model_file{};
  std::string marker_file{};
  std::string coordinate_file{};
  std::string output_motion_file{};
  std::optional<std::pair<double, double>> time_range{};  ///< Seconds.
  double accuracy = 1e-5;
  /// Weight of the constraints; infinite (the default, and "Infinity") means strictly enforced.
  double constraint_weight = std::numeric_limits<double>::infinity();
  bool report_errors = true;
  bool report_marker_locations = false;
  OsimTaskSet tasks{};
};

/// One measurement of a Scale setup: the mean distance of its marker pairs, measured against the
/// model's, scales the listed axes of the listed bodies.
struct OsimMeasurement {
  std::string name{};
  bool apply = true;
  std::vector<std::pair<std::string, std::string>> marker_pairs{};
  /// Body name and the axes it scales ("X", "Y", "Z" in the order written).
  std::vector<std::pair<std::string, std::vector<std::string>>> bodies{};
};
/// A manual scale of one body (x, y, z factors).
struct OsimManualScale {
  std::string segment{};
  math::Vec3 scales = math::Vec3::Ones();
  bool apply = true;
};
/// A Scale setup.
struct OsimScaleSetup {
  int version = 0;
  std::string name{};
  double mass = -1.0;    ///< Kilograms; negative when not given.
  double height = -1.0;  ///< Millimetres (OpenSim's unit here); negative when not given.
  double age = -1.0;
  // GenericModelMaker
  std::string model_file{};
  std::string marker_set_file{};
  // ModelScaler
  bool scaler_apply = true;
  std::vector<std::string> scaling_order{};  ///< "measurements", "manualScale", in order.
  std::vector<OsimMeasurement> measurements{};
  std::vector<OsimManualScale> manual_scales{};
  std::string scaler_marker_file{};
  std::optional<std::pair<double, double>> scaler_time_range{};
  bool preserve_mass_distribution = false;
  std::string scaled_model_file{};  ///< ModelScaler's output_model_file.
  std::string output_scale_file{};
  // MarkerPlacer
  bool placer_apply = true;
  OsimTaskSet placer_tasks{};
  std::string placer_marker_file{};
  std::string placer_coordinate_file{};
  std::optional<std::pair<double, double>> placer_time_range{};
  std::string placer_output_motion_file{};
  std::string placed_model_file{};  ///< MarkerPlacer's output_model_file.
  std::string placer_output_marker_file{};
  double max_marker_movement = -1.0;  ///< Metres; negative: no limit.
};

/// Parses an IK setup. Fails with kParse at `name`:line naming the element for malformed XML, no
/// InverseKinematicsTool / IKTool, a number or boolean that does not read, a time_range that is
/// not two increasing numbers, an unknown value_type, a task without a name.
[[nodiscard]] core::Result<OsimIkSetup> parse_osim_ik_setup(std::string_view text,
                                                            std::string_view name = "<setup>");
/// Reads an IK setup file; an IKTaskSet in another file is read from it.
[[nodiscard]] core::Result<OsimIkSetup> read_osim_ik_setup(const std::filesystem::path& file);

/// Parses a Scale setup (failures as parse_osim_ik_setup, and a MarkerPair that does not name two
/// markers, a scaling_order word other than measurements / manualScale, scales that are not three
/// numbers).
[[nodiscard]] core::Result<OsimScaleSetup> parse_osim_scale_setup(
    std::string_view text, std::string_view name = "<setup>");
/// Reads a Scale setup file; task sets in other files are read from them.
[[nodiscard]] core::Result<OsimScaleSetup> read_osim_scale_setup(const std::filesystem::path& file);

/// The markers of a marker set file (`<MarkerSet>`, alone or in an OpenSimDocument) placed on
/// `model`: each marker's frame from its 4.x `socket_parent_frame` (a component path) or its
/// 2.x/3.x `<body>` (a body name), its location and `fixed`. Fails with kParse at the line for a
/// marker on a frame or body the model lacks, and as parse_osim for malformed elements.
[[nodiscard]] core::Result<std::vector<skeleton::OsimMarker>> parse_osim_marker_set(
    std::string_view text, const skeleton::OsimModel& model, std::string_view name = "<markers>");
/// Reads a marker set file (see parse_osim_marker_set).
[[nodiscard]] core::Result<std::vector<skeleton::OsimMarker>> read_osim_marker_set(
    const std::filesystem::path& file, const skeleton::OsimModel& model);

/// A setup's file name resolved against the setup file's folder: empty for "", "Unassigned" (any
/// case) or whitespace; `file` itself when absolute.
[[nodiscard]] std::filesystem::path osim_setup_path(const std::filesystem::path& setup_file,
                                                    std::string_view file);

}  // namespace kinema::io
