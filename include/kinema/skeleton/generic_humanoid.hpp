#pragma once
/// @file
/// A generic human body model: a skeleton of average adult proportions for a given standing
/// height, with its humanoid roles, for work that needs a body when the caller has none (fitting
/// a marker set to unlabelled points, a default figure to place markers on).
///
/// Proportions are the segment lengths and landmark heights as fractions of the standing height
/// H tabulated by Drillis & Contini (1966) as reproduced in Winter, "Biomechanics and Motor
/// Control of Human Movement" (4th ed., 2009, Fig. 4.1): hip (greater trochanter) height 0.530 H,
/// knee 0.285 H, ankle 0.039 H, shoulder 0.818 H, chin 0.870 H; upper arm 0.186 H, forearm
/// 0.146 H, hand 0.108 H, foot length 0.152 H, shoulder width 0.259 H. Joint centres lie inside
/// those landmarks (the shoulder joint 0.1 H from the midline, 1.8 % of H below the acromion; the
/// hip joints 0.051 H either side, as a pelvis of width 0.191 H holds them). The trunk joints
/// (spine 0.63 H, chest 0.76 H), which the table does not give, are placed so that the marker
/// sets' back and sternum markers sit where real captures have them.
#include "kinema/core/result.hpp"
#include "kinema/skeleton/humanoid.hpp"
#include "kinema/skeleton/skeleton.hpp"

namespace kinema::skeleton {

/// The generic body and its role map (every one of the 24 roles present).
struct GenericHumanoid {
  Skeleton skeleton;
  HumanoidMap roles{};
};

/// The generic humanoid of standing height `height_m` (metres). World frame Z up, the figure
/// facing +Y with its right hand toward +X, feet on z = 0; the rest pose is a T-pose (arms out
/// sideways, palms down), which is where the built-in marker sets are written. Joints are named
/// after their roles ("pelvis", "left_knee", …, sites "head_top", "left_finger", "left_toe"); the
/// root `pelvis` is a FreeJoint (at the hip joints' midpoint), every other joint but the sites a
/// BallJoint, so any posture is reachable and Jacobians have no gimbal lock. Fails with
/// kInvalidArgument when the height is not finite or outside 0.3 … 3 m.
[[nodiscard]] core::Result<GenericHumanoid> generic_humanoid(double height_m);

}  // namespace kinema::skeleton
