#include "kinema/mocap/track/track.hpp"

#include <gtest/gtest.h>

namespace kinema::mocap {
namespace {

TEST(Track, OptionsValidate) { EXPECT_TRUE(TrackOptions{}.validate()); }

}  // namespace
}  // namespace kinema::mocap
