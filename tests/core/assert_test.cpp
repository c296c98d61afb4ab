#include "kinema/core/assert.hpp"

#include <gtest/gtest.h>

#include <string>

#include "kinema/core/result.hpp"

namespace kinema::core {
namespace {

std::string g_last_message;
int g_calls = 0;

void recording_handler(const AssertionSite& site, std::string_view message) {
  ++g_calls;
  g_last_message = std::string(site.condition) + " | " + std::string(message);
}

TEST(Assert, HandlerIsCalledAndRestorable) {
  const AssertionHandler previous = set_assertion_handler(&recording_handler);
  g_calls = 0;
  KINEMA_ASSERT(1 + 1 == 3, "arithmetic is broken");
  EXPECT_EQ(g_calls, 1);
  EXPECT_EQ(g_last_message, "1 + 1 == 3 | arithmetic is broken");
  KINEMA_ASSERT(true, "never");
  EXPECT_EQ(g_calls, 1);
  set_assertion_handler(previous);
}

struct ContractViolation {
  std::string message;
};

void throwing_handler(const AssertionSite&, std::string_view message) {
  throw ContractViolation{std::string(message)};
}

TEST(Assert, ValueOfAnErrorIsAContractViolation) {
  const AssertionHandler previous = set_assertion_handler(&throwing_handler);
  const Result<int> r = make_error(ErrorCode::kParse, "no number");
  std::string caught;
  try {
    (void)r.value();
  } catch (const ContractViolation& e) {
    caught = e.message;
  }
  set_assertion_handler(previous);
  EXPECT_NE(caught.find("no number"), std::string::npos);
}

TEST(AssertDeathTest, ValueOfAnErrorAbortsEvenIfTheHandlerReturns) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(
      {
        set_assertion_handler(&recording_handler);
        const Result<int> r = make_error(ErrorCode::kParse, "no number");
        (void)r.value();
      },
      "");
}

TEST(AssertDeathTest, DefaultHandlerAborts) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(KINEMA_ASSERT(false, "boom"), "contract violated.*boom");
}

}  // namespace
}  // namespace kinema::core
