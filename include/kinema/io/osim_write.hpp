#pragma once
/// @file
/// Writing an OpenSim model (.osim 4.x) back into the document it was read from: the original
/// XML with the values kinema models replaced by the model's, every other element kept as written
/// (muscles and their paths, geometry, wrap objects, controllers, comments, …). What a scaled model
/// changes is written:
/// - each Body's mass, mass_center and inertia (Ixx Iyy Izz Ixy Ixz Iyz);
/// - each PhysicalOffsetFrame's translation (the joints' <frames>, which io reads), in its
///   socket_parent frame; orientations are kept as written;
/// - each CustomJoint's translation1–3 functions: a multiplier the model has becomes a
///   MultiplierFunction around the written function (or its <scale> when the file has one);
/// - the MarkerSet: markers the document has are updated (socket_parent_frame, location, fixed),
///   markers the model lacks are removed, the model's other markers appended (in model order);
/// - the Model's name.
/// Not written (kept as the document has them): coordinates (defaults, ranges, flags), couplers,
/// rotation functions, function shapes and axes, gravity. Not scaled by kinema, hence kept:
/// muscle path points, wrap objects, geometry scale factors, muscle and ligament lengths
/// (OpenSim's Scale tool scales these; see docs/fit.md).
#include <filesystem>
#include <string>
#include <string_view>

#include "kinema/core/result.hpp"
#include "kinema/skeleton/osim_model.hpp"

namespace kinema::io {

/// The document `original` (.osim 4.x text) with `model`'s values written in (see the file
/// comment). The model must come from that document: its bodies, joints and offset frames are
/// looked up by name and path. Fails with kParse for malformed XML or no <Model> (at `name`:line),
/// kUnsupported for a 3.x document (Version < 40000: open and save it in OpenSim 4 first) and for
/// a function the writer cannot create, kInvalidArgument naming the element when a body, joint
/// or frame of the document is not in the model or the other way round.
[[nodiscard]] core::Result<std::string> format_osim(std::string_view original,
                                                    const skeleton::OsimModel& model,
                                                    std::string_view name = "<osim>");

/// format_osim of the file `original_file`, written atomically to `file` (a failure leaves no
/// file behind; `file` may be `original_file`).
[[nodiscard]] core::Result<void> write_osim(const std::filesystem::path& file,
                                            const std::filesystem::path& original_file,
                                            const skeleton::OsimModel& model);

}  // namespace kinema::io
