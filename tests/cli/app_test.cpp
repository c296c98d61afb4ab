#include "kinema/cli/app.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "kinema_test/cli_runner.hpp"
#include "kinema_test/matchers.hpp"

#include "kinema/cli/rotation_text.hpp"
#include "kinema/math/interpolation.hpp"
#include "kinema/math/quaternion.hpp"

namespace kinema::cli {
namespace {

using Outcome = test::CliOutcome;
using test::run_cli;

int count_lines(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

TEST(App, HelpAndVersion) {
  const Outcome help = run_cli({"--help"});
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("rot"), std::string::npos);
  EXPECT_NE(help.out.find("demo"), std::string::npos);
  const Outcome version = run_cli({"--version"});
  EXPECT_EQ(version.code, 0);
  EXPECT_NE(version.out.find("0.1.0"), std::string::npos);
}

TEST(App, UsageErrorsAreOneLineAndExitTwo) {
  for (const auto& args : std::vector<std::vector<std::string>>{
           {},
           {"bogus"},
           {"rot"},
           {"rot", "convert"},
           {"rot", "convert", "--from", "quat"},
           {"rot", "convert", "--from", "quat", "--to", "euler:abc"},
           {"rot", "interpolate", "--from", "1 0 0 0", "--to", "0 1 0 0", "--steps", "0"},
           {"rot", "interpolate", "--from", "1 0 0", "--to", "0 1 0 0", "--steps", "3"},
           {"rot", "interpolate", "--from", "1 0 0 0", "--to", "0 1 0 0", "--steps", "x"},
           {"rot", "interpolate", "--from", "1 0 0 0", "--to", "0 1 0 0", "--steps", "3",
            "--method", "cubic"}}) {
    const Outcome o = run_cli(args);
    EXPECT_EQ(o.code, 2) << ::testing::PrintToString(args);
    EXPECT_EQ(count_lines(o.err), 1) << o.err;
    EXPECT_TRUE(o.out.empty());
  }
}

TEST(App, ConvertEulerToQuat) {
  const Outcome o = run_cli({"rot", "convert", "--from", "euler:ZYX", "--to", "quat", "--degrees"},
                            "90 0 0\n\n0 0 0\n");
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(o.out, "0.70710678118654757 0 0 0.70710678118654757\n1 0 0 0\n");
}

TEST(App, MalformedLineStopsTheRun) {
  const Outcome o =
      run_cli({"rot", "convert", "--from", "rotvec", "--to", "quat"}, "0 0 0\n0 0\n0 0 1\n");
  EXPECT_EQ(o.code, 2);
  EXPECT_EQ(o.out, "1 0 0 0\n");
  EXPECT_EQ(o.err, "line 2: expected 3 numbers, found 2\n");
}

TEST(App, InterpolatePrintsStepsPlusOne) {
  const Outcome o =
      run_cli({"rot", "interpolate", "--from", "1 0 0 0", "--to", "0 0 1 0", "--steps", "4"});
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(count_lines(o.out), 5);
  std::istringstream lines(o.out);
  std::string line;
  const RotationFormat quat{};
  for (int i = 0; std::getline(lines, line); ++i) {
    const math::Quat q = parse_rotation(line, quat, false).value();
    EXPECT_ROTATION_NEAR(q, math::slerp(math::Quat::Identity(), math::Quat(0, 0, 1, 0), i / 4.0),
                         3e-16);
  }
  for (const char* method : {"nlerp", "euler:xyz", "euler:ZXZ"}) {
    const Outcome m = run_cli({"rot", "interpolate", "--from", "1 0 0 0", "--to", "0.5 0.5 0.5 0.5",
                               "--steps", "3", "--method", method});
    EXPECT_EQ(m.code, 0) << m.err;
    EXPECT_EQ(count_lines(m.out), 4);
    // Endpoints are the keys.
    const std::string last = m.out.substr(m.out.rfind('\n', m.out.size() - 2) + 1);
    EXPECT_ROTATION_NEAR(parse_rotation(last, quat, false).value(), math::Quat(0.5, 0.5, 0.5, 0.5),
                         1e-14)
        << method;
  }
}

TEST(App, DemoRuns) {
  const Outcome o = run_cli({"demo"});
  EXPECT_EQ(o.code, 0);
  EXPECT_NE(o.out.find("Gimbal lock"), std::string::npos);
}

}  // namespace
}  // namespace kinema::cli
