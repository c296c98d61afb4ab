// core::parallel_for: every index exactly once, whatever the thread count; and the error helpers.
#include "kinema/core/parallel.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <numeric>
#include <vector>

#include "kinema/core/error.hpp"

namespace kinema::core {
namespace {

TEST(ParallelFor, VisitsEveryIndexOnce) {
  for (int threads : {1, 2, 3, 8, 0}) {
    for (std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{7}, std::size_t{1000}}) {
      std::vector<std::atomic<int>> seen(n);
      parallel_for(n, threads, [&](std::size_t i) { ++seen[i]; });
      for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(seen[i].load(), 1) << i << " of " << n;
    }
  }
}

TEST(ParallelFor, UsesSeveralThreadsWhenAsked) {
  // Two indices, each waiting for the other to start: finishes only when both run at once.
  std::atomic<int> started{0};
  parallel_for(2, 2, [&](std::size_t) {
    ++started;
    while (started.load() < 2) std::this_thread::yield();
  });
  EXPECT_EQ(started.load(), 2);
}

TEST(ThreadCount, ZeroMeansTheHardware) {
  EXPECT_EQ(thread_count(3), 3);
  EXPECT_GE(thread_count(0), 1);
  EXPECT_GE(thread_count(-1), 1);
}

TEST(ErrorHelpers, SetTheirCodes) {
  EXPECT_EQ(invalid_argument("x").code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(numerical_error("x").code, ErrorCode::kNumerical);
  const Error e = parse_error("bad", {.file = "f", .line = 2});
  EXPECT_EQ(e.code, ErrorCode::kParse);
  EXPECT_EQ(e.to_string(), "f:2: bad");
}

}  // namespace
}  // namespace kinema::core
