#pragma once
// triangulate without validating its options again, for this module's loops that validated them
// once (match_unlabelled triangulates thousands of pairs a frame); internal to mocap/triangulate.
#include <span>

#include "kinema/mocap/triangulate/triangulate.hpp"

namespace kinema::mocap::detail {

// triangulate(rig, observations, options) for options known to validate.
TriangulatedPoint triangulate_valid(std::span<const Camera> rig,
                                    std::span<const Observation> observations,
                                    const TriangulationOptions& options);

}  // namespace kinema::mocap::detail
