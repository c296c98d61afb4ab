#pragma once
/// @file
/// C3D (c3d.org), the binary format in which motion-capture labs exchange marker trajectories,
/// analog channels (force plates, EMG), events and a self-describing parameter section.
///
/// A file is a sequence of 512-byte blocks: a header block (counts, rates, the scale factor whose
/// sign says integer or float storage, up to 18 events), the parameter section (groups such as
/// POINT, ANALOG, FORCE_PLATFORM, EVENT, each holding typed, multi-dimensional parameters), then
/// the data: per frame, every point's X, Y, Z and a residual/camera word, followed by the analog
/// samples of that frame. Three processor conventions exist: Intel (little-endian IEEE floats),
/// DEC (little-endian integers, VAX F floats) and MIPS/SGI (big-endian); all are read.
///
/// Units: C3dFile keeps the file's own values (points in POINT:UNITS, usually mm; analog values
/// scaled to their ANALOG:UNITS; times in seconds), so that a file reads and writes back as it
/// was. `trajectories_of` converts the points to metres (mocap::MarkerTrajectories) at the
/// boundary. docs/io.md describes the reader's choices where files and peer readers disagree.
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"
#include "kinema/mocap/camera/marker_trajectories.hpp"

namespace kinema::io {

/// The byte order and float format of a file (its parameter section's fourth byte: 84, 85, 86).
enum class C3dProcessor : std::uint8_t {
  kIntel,  ///< Little-endian integers, IEEE 754 floats ("intel").
  kDec,    ///< Little-endian integers, DEC VAX F floats ("dec").
  kMips,   ///< Big-endian integers and IEEE floats, SGI/MIPS ("mips").
};
/// "intel", "dec" or "mips".
[[nodiscard]] std::string_view to_string(C3dProcessor processor) noexcept;
/// The processor named "intel", "dec" or "mips"; kParse otherwise.
[[nodiscard]] core::Result<C3dProcessor> parse_c3d_processor(std::string_view name);

/// How points and analog samples are stored: 16-bit integers times POINT:SCALE, or floats.
enum class C3dStorage : std::uint8_t {
  kInteger,  ///< "integer": a positive header scale factor.
  kFloat,    ///< "float": a negative header scale factor.
};
/// "integer" or "float".
[[nodiscard]] std::string_view to_string(C3dStorage storage) noexcept;
/// The storage named "integer" or "float"; kParse otherwise.
[[nodiscard]] core::Result<C3dStorage> parse_c3d_storage(std::string_view name);

/// The type of a parameter's values; the enumerators' values are the file's type codes.
enum class C3dType : std::int8_t {
  kChar = -1,  ///< Bytes of text.
  kByte = 1,   ///< Signed 8-bit integers.
  kInt16 = 2,  ///< Signed 16-bit integers (counts above 32,767 are read unsigned by the accessors).
  kFloat = 4,  ///< 32-bit floats.
};

/// A parameter group (POINT, ANALOG, …).
struct C3dGroup {
  int id = 0;                 ///< The file's group number (1–127).
  std::string name{};         ///< Upper-case as in the file.
  std::string description{};  ///< May be empty.
  bool locked = false;        ///< The file's "locked" flag (a negative name length).
};

/// One parameter: every type, any number of dimensions (the first varies fastest, as in the file).
struct C3dParameter {
  std::string group{};        ///< Its group's name.
  std::string name{};         ///< Upper-case as in the file.
  std::string description{};  ///< May be empty.
  C3dType type = C3dType::kInt16;
  std::vector<int> dimensions{};  ///< Empty for a scalar; each 0–255.
  bool locked = false;            ///< The file's "locked" flag.
  std::vector<double> numbers{};  ///< kByte, kInt16, kFloat: count() values, exactly as stored.
  std::string chars{};            ///< kChar: count() bytes.

  /// The number of values: the product of the dimensions (1 for a scalar).
  [[nodiscard]] std::size_t count() const noexcept;
  /// kChar as strings: one per combination of the dimensions after the first, each
  /// dimensions[0] bytes long with trailing blanks and NULs removed (a 0- or 1-dimensional
  /// parameter is one string). Empty for other types.
  [[nodiscard]] std::vector<std::string> strings() const;
  /// Value i as an unsigned count (an int16 stored negative, as some writers do above 32,767, is
  /// read modulo 65,536); 0 when out of range or not a number.
  [[nodiscard]] std::int64_t count_value(std::size_t i = 0) const noexcept;
};

/// An event: from the header's event table or the EVENT group (which wins where both exist).
struct C3dEvent {
  std::string label{};        ///< E.g. "Foot Strike" (trailing blanks removed).
  std::string context{};      ///< E.g. "Left"; empty from the header.
  std::string description{};  ///< May be empty.
  double time_s = 0.0;  ///< Seconds from the start of the trial (EVENT:TIMES minutes · 60 + s).
  std::uint8_t display_flag = 0;  ///< The header's display-flag byte as stored; 0 from EVENT.
};

/// A force platform of FORCE_PLATFORM (types 1–4; other types keep their channels only).
struct C3dForcePlatform {
  int type = 0;                            ///< 1, 2, 3 or 4 (FORCE_PLATFORM:TYPE).
  std::array<math::Vec3, 4> corners{};     ///< Lab frame, the file's point unit (CORNERS).
  math::Vec3 origin = math::Vec3::Zero();  ///< Sensor origin in the plate's frame (ORIGIN).
  std::vector<int> channels{};  ///< 1-based analog channel numbers (CHANNEL: 6 or 8 of them).
  /// This platform's CAL_MATRIX values in file order (CAL_MATRIX is dimensioned (a, b, platforms),
  /// a varying fastest: element (i, j) at [i + calibration_stride · j]); empty when absent.
  std::vector<double> calibration{};
  int calibration_stride = 0;  ///< CAL_MATRIX's first dimension.
};

/// The ROTATION group's data: rigid bodies' 4×4 homogeneous transforms, as markerless systems
/// (Theia3D) and ezc3d store them beside the points. Per rotation sample and body, the file holds
/// 16 floats in column-major order and a reliability, in its processor's float format (also in
/// integer-storage files), from block ROTATION:DATA_START on.
struct C3dRotations {
  std::vector<std::string> labels{};        ///< count() names (ROTATION:LABELS, LABELS2 …).
  std::vector<std::string> descriptions{};  ///< Same length; "" where absent.
  /// Rotation samples per point frame (ROTATION:RATIO, else ROTATION:RATE / the point rate).
  int ratio = 1;
  double rate_hz = 0.0;  ///< Samples per second (ROTATION:RATE, else ratio · the point rate).
  /// Sample-major transforms exactly as stored, translation in POINT:UNITS (lab from body, column
  /// vectors): sample s (counted from the first frame, frame_count · ratio in all), body b at
  /// [s · count() + b]. An invalid sample keeps what the file holds (NaN, as Theia3D writes).
  std::vector<math::Mat4> transforms{};
  /// Same layout: the reliability as stored; a sample is valid when it is ≥ 0 (−1: the body was
  /// not tracked; NaN is read as invalid).
  std::vector<float> reliabilities{};

  /// The number of rigid bodies (ROTATION:USED).
  [[nodiscard]] std::size_t count() const noexcept { return labels.size(); }
  /// Whether sample s of body b is valid. Precondition: in range.
  [[nodiscard]] bool valid(std::size_t sample, std::size_t body) const {
    return reliabilities[sample * count() + body] >= 0.0f;
  }
};

/// The contents of a C3D file.
struct C3dFile {
  C3dProcessor processor = C3dProcessor::kIntel;  ///< The file's byte order (written: Intel).
  C3dStorage storage = C3dStorage::kFloat;        ///< The file's storage.
  double point_scale = -1.0;      ///< The header's scale factor (negative for float storage).
  int first_frame = 1;            ///< 1-based number of the first frame (header, or TRIAL).
  int max_interpolation_gap = 0;  ///< Header word 6 (frames).
  double point_rate_hz = 0.0;     ///< Frames per second (the header's rate).

  std::vector<C3dGroup> groups{};          ///< In file order.
  std::vector<C3dParameter> parameters{};  ///< In file order.

  std::vector<std::string> point_labels{};        ///< point_count() names (LABELS, LABELS2 …).
  std::vector<std::string> point_descriptions{};  ///< Same length; empty strings where absent.
  std::string point_units{};                      ///< POINT:UNITS ("mm" where absent).
  std::size_t frame_count = 0;                    ///< Frames of point and analog data.
  /// Frame-major positions in point_units: frame f, point p at [f · point_count() + p]; NaN for a
  /// sample the file marks invalid (a negative residual word).
  std::vector<math::Vec3> points{};
  /// Same layout: the residual in point_units (the residual byte times |scale|), −1 if invalid.
  std::vector<float> residuals{};
  /// Same layout: the camera contribution mask (bit i: camera i + 1 saw the point), 0 if invalid.
  std::vector<std::uint8_t> camera_masks{};

  double analog_rate_hz = 0.0;               ///< Samples per second per channel.
  int analog_samples_per_frame = 0;          ///< Analog samples per point frame (header word 10).
  std::vector<std::string> analog_labels{};  ///< analog_count() names.
  std::vector<std::string> analog_descriptions{};  ///< Same length.
  std::vector<std::string> analog_units{};         ///< Same length ("" where absent).
  /// Sample-major values after (raw − OFFSET) · SCALE · GEN_SCALE: analog sample s (counted from
  /// the first frame, frame_count · analog_samples_per_frame in all), channel c at
  /// [s · analog_count() + c].
  std::vector<double> analog{};

  std::vector<C3dEvent> events{};
  std::vector<C3dForcePlatform> force_platforms{};
  /// The ROTATION group's transforms; count() is 0 for a file without one.
  C3dRotations rotations{};
  /// What the reader tolerated, one sentence each with its byte offset (e.g. a parameter whose
  /// values run past its entry's offset, read from the bytes that follow as BTK reads them).
  std::vector<std::string> warnings{};

  /// The number of points per frame (header word 2).
  [[nodiscard]] std::size_t point_count() const noexcept { return point_labels.size(); }
  /// The number of analog channels.
  [[nodiscard]] std::size_t analog_count() const noexcept { return analog_labels.size(); }
  /// Position of point p at frame f (file unit; NaN when invalid). Precondition: in range.
  [[nodiscard]] const math::Vec3& point(std::size_t frame, std::size_t p) const {
    return points[frame * point_count() + p];
  }
  /// The parameter GROUP:NAME (case as in the file, compared case-insensitively), or nullptr.
  [[nodiscard]] const C3dParameter* find(std::string_view group, std::string_view name) const;
};

/// Limits that keep a damaged or hostile file from allocating without bound.
struct C3dReadOptions {
  /// The most point, analog and rotation values a file may hold (frames × (4 · points + analog
  /// values) + rotation samples × 17 · rotations).
  std::size_t max_values = std::size_t{1} << 31;
};

/// Parses the bytes of a C3D file. Fails with kParse naming `name` and the byte offset, in one
/// sentence, for: a file shorter than its header, a header or parameter section that points
/// outside the file, an unknown processor code, a parameter whose values run past its entry or
/// the file, a parameter with an unknown type, counts that disagree (an analog value count that
/// is not a multiple of the samples per frame), a data section (or a ROTATION data section)
/// shorter than its frames, a ROTATION group whose USED is positive without a DATA_START or a
/// ratio, or more values than `options.max_values`. Tolerated, with a line in C3dFile::warnings: a
/// parameter whose values run past its entry's offset but not past the file (read from the bytes
/// that follow, as BTK does), a parameter of a group the file does not declare (kept under
/// "GROUP<id>"). A description that runs past its entry is read as empty.
[[nodiscard]] core::Result<C3dFile> parse_c3d(std::span<const std::uint8_t> bytes,
                                              std::string_view name = "<c3d>",
                                              const C3dReadOptions& options = {});
/// Reads and parses a C3D file (kIo naming the file when it cannot be read). A regular file is
/// memory-mapped (map_c3d) rather than copied; the result equals parse_c3d of its bytes.
[[nodiscard]] core::Result<C3dFile> read_c3d(const std::filesystem::path& file,
                                             const C3dReadOptions& options = {});

/// Metres per unit of a C3D POINT:UNITS string ("mm", "cm", "m", "in", "ft", case-insensitive;
/// an empty string is the format's default, mm), or 0 when unknown.
[[nodiscard]] double c3d_unit_scale(std::string_view units) noexcept;

/// How `trajectories_of` reads the points.
struct C3dTrajectoryOptions {
  /// A point at exactly (0, 0, 0) with a valid residual is a gap: several systems (Vicon Nexus
  /// among them, e.g. BTK's FunctionalStatic.c3d) write a marker they lost that way instead of
  /// a negative residual. No measured marker lands on the origin to the last bit. false keeps it.
  bool origin_is_gap = true;
};

/// The points as marker trajectories in metres (NaN where invalid, and at the origin unless
/// `options.origin_is_gap` is false), times from the first frame (frame i at i / point_rate_hz).
/// An empty label becomes "point<N>" (N 1-based) and a repeated one gets a suffix "_2", "_3" …,
/// so every file converts. C3dFile itself keeps such points as stored (valid-sample counts as
/// ezc3d reports them). Fails with kInvalidArgument for an unknown POINT:UNITS or a rate that is
/// not positive and finite.
[[nodiscard]] core::Result<mocap::MarkerTrajectories> trajectories_of(
    const C3dFile& file, const C3dTrajectoryOptions& options = {});

struct C3dWriteOptions {
  /// Float (the default) or 16-bit integers. Integer points use the file's scale when it is
  /// positive, else max |coordinate| / 32,000; integer analog samples use SCALE and OFFSET.
  C3dStorage storage = C3dStorage::kFloat;
};

/// The bytes of an Intel C3D file holding `file`. Every parameter of `file.parameters` is kept;
/// those that describe the data (POINT:USED, SCALE, RATE, DATA_START, FRAMES, LABELS, UNITS …,
/// ANALOG:USED, RATE, LABELS, SCALE, OFFSET, GEN_SCALE …) are set from the fields where they
/// disagree with them (and added where absent), so reading the result gives back `file`'s data,
/// and a file read and written keeps its parameters. More than 65,535 frames are announced in
/// TRIAL:ACTUAL_START_FIELD / ACTUAL_END_FIELD; events that the header's table cannot hold (more
/// than 18, labels over 4 characters, contexts or descriptions) in an EVENT group. Fails with
/// kInvalidArgument, naming what, for arrays whose sizes disagree with the counts, a point
/// outside the 16-bit range of integer storage, an analog channel whose SCALE · GEN_SCALE is 0,
/// or a parameter or parameter section too large for the format (an entry over 32,767 bytes,
/// more than 255 blocks), or rotation transforms and reliabilities whose sizes disagree with
/// frame_count · ratio · count(). Rotations go in a section of their own after the data
/// (ROTATION:USED, RATIO, RATE, LABELS, DESCRIPTIONS and DATA_START set from `file.rotations`),
/// always as Intel floats.
[[nodiscard]] core::Result<std::string> format_c3d(const C3dFile& file,
                                                   const C3dWriteOptions& options = {});
/// Writes format_c3d's bytes atomically (a temporary file, then a rename).
[[nodiscard]] core::Result<void> write_c3d(const std::filesystem::path& path, const C3dFile& file,
                                           const C3dWriteOptions& options = {});

/// A C3D file holding marker trajectories (metres) in `units` (mm by default, as C3D files
/// usually are): labels from the marker names, NaN samples invalid, no analog channels.
/// Precondition: c3d_unit_scale(units) > 0.
[[nodiscard]] C3dFile c3d_of(const mocap::MarkerTrajectories& trajectories,
                             std::string_view units = "mm");

}  // namespace kinema::io
