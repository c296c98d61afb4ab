// main() of the oracle test programs: GoogleTest, plus the reference-data folder as argv[1].
#include <gtest/gtest.h>

#include "kinema_test/oracle.hpp"

namespace kinema::test {
namespace {
std::string g_oracle_dir;
}
const std::string& oracle_dir() { return g_oracle_dir; }
}  // namespace kinema::test

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (argc > 1) kinema::test::g_oracle_dir = argv[1];
  return RUN_ALL_TESTS();
}
