#include "kinema/core/strong_id.hpp"

#include <gtest/gtest.h>

#include <type_traits>
#include <unordered_set>

namespace kinema::core {
namespace {

using JointId = StrongId<struct JointTag>;
using CameraId = StrongId<struct CameraTag, std::uint16_t>;

TEST(StrongId, DefaultIsInvalid) {
  EXPECT_FALSE(JointId{}.valid());
  EXPECT_EQ(JointId{}, JointId::invalid());
  EXPECT_FALSE(CameraId{}.valid());
  EXPECT_TRUE(JointId{0}.valid());
  EXPECT_EQ(JointId{7}.index(), 7U);
}

TEST(StrongId, OrderedHashableAndDistinctTypes) {
  EXPECT_LT(JointId{1}, JointId{2});
  std::unordered_set<JointId> set{JointId{1}, JointId{2}, JointId{1}};
  EXPECT_EQ(set.size(), 2U);
  static_assert(!std::is_convertible_v<int, JointId>, "no implicit conversion from int");
  static_assert(!std::is_same_v<JointId, CameraId>);
  static_assert(!std::is_convertible_v<JointId, CameraId>);
}

}  // namespace
}  // namespace kinema::core
