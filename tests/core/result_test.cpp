#include "kinema/core/result.hpp"

#include <gtest/gtest.h>

#include <string>

namespace kinema::core {
namespace {

Result<int> parse_positive(int v) {
  if (v <= 0) return make_error(ErrorCode::kOutOfRange, "value must be positive", {"in.txt", 3, 7});
  return v;
}

Result<int> doubled(int v) {
  KINEMA_TRY(parse_positive(v));
  return 2 * v;
}

TEST(Result, HoldsValueOrError) {
  const Result<int> good = parse_positive(4);
  ASSERT_TRUE(good.has_value());
  EXPECT_EQ(*good, 4);
  EXPECT_EQ(good.value_or(-1), 4);
  const Result<int> bad = parse_positive(-1);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::kOutOfRange);
  EXPECT_EQ(bad.value_or(-1), -1);
}

TEST(Result, TryPropagatesTheError) {
  EXPECT_EQ(doubled(5).value(), 10);
  const auto r = doubled(0);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().to_string(), "in.txt:3:7: value must be positive");
}

TEST(Result, VoidResult) {
  const Result<void> fine = ok();
  EXPECT_TRUE(fine);
  const Result<void> failed = make_error(ErrorCode::kIo, "disk full");
  ASSERT_FALSE(failed);
  EXPECT_EQ(failed.error().message, "disk full");
}

TEST(Error, LocationForms) {
  EXPECT_EQ((SourceLocation{"a.bvh", 12, 0, -1}.to_string()), "a.bvh:12");
  EXPECT_EQ((SourceLocation{"a.c3d", 0, 0, 512}.to_string()), "a.c3d: byte 512");
  EXPECT_EQ((SourceLocation{"", 4, 0, -1}.to_string()), "line 4");
  EXPECT_EQ((SourceLocation{"", 0, 0, 9}.to_string()), "byte 9");
  EXPECT_TRUE(SourceLocation{}.empty());
  EXPECT_EQ(make_error(ErrorCode::kParse, "bad").to_string(), "bad");
  EXPECT_EQ(to_string(ErrorCode::kParse), "parse error");
  EXPECT_EQ(to_string(ErrorCode::kNumerical), "numerical failure");
}

TEST(Result, MoveOnlyValue) {
  Result<std::unique_ptr<int>> r = std::make_unique<int>(3);
  ASSERT_TRUE(r);
  std::unique_ptr<int> p = std::move(r).value();
  EXPECT_EQ(*p, 3);
}

}  // namespace
}  // namespace kinema::core
