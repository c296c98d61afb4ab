// URDF forward kinematics against DART at full precision: tests/oracle/dart_fk.py (Debian's
// python3-dartpy) writes every link's transform for the shared reference's configurations with all
// 17 digits; kinema must agree to 1e-12 (the shared file itself prints 10 decimals).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "kinema_test/oracle.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/io/urdf.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/pose.hpp"

namespace kinema::io {
namespace {

TEST(DartOracle, LinkTransformsAgreeTo1e12) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto file = std::filesystem::path(test::oracle_dir()) / "dart_fk.json";
  if (test::oracle_dir().empty() || !std::filesystem::exists(file)) {
    GTEST_SKIP() << "no DART reference (python3-dartpy missing): skipping";
  }
  std::ifstream in(file);
  const auto ref = nlohmann::json::parse(in);
  double worst = 0.0;
  int transforms = 0;
  for (const auto& [urdf_file, robot] : ref.items()) {
    const auto urdf = read_urdf(data / "robots_urdf" / "example-robot-data" / urdf_file);
    ASSERT_TRUE(urdf.has_value()) << urdf.error().to_string();
    const auto& s = urdf->skeleton;
    const skeleton::JointId root = s.find(robot["root_link"].get<std::string>());
    ASSERT_TRUE(root.valid());
    std::vector<math::RigidTransform> world(s.joint_count());
    for (const auto& config : robot["configs"]) {
      std::vector<double> q = skeleton::rest_pose(s);
      for (int d = 0; d < static_cast<int>(s.dof_count()); ++d) {
        q[static_cast<std::size_t>(s.position_begin(s.joint_of_dof(d)))] =
            config["q"].at(s.dof_name(d)).get<double>();
      }
      skeleton::forward_kinematics(s, q, world);
      const math::RigidTransform root_from_world = world[root.index()].inverse();
      for (const auto& [link, matrix] : config["T_world_link"].items()) {
        const skeleton::JointId j = s.find(link);
        ASSERT_TRUE(j.valid()) << link;
        const math::Mat4 ours = (root_from_world * world[j.index()]).matrix();
        for (int r = 0; r < 4; ++r) {
          for (int c = 0; c < 4; ++c)
            worst = std::max(worst, std::abs(ours(r, c) - matrix[r][c].get<double>()));
        }
        ++transforms;
      }
    }
  }
  EXPECT_GT(transforms, 250);
  EXPECT_LT(worst, 1e-12);
  std::cout << transforms
            << " link transforms; worst entry difference from DART (full precision): " << worst
            << "\n";
}

}  // namespace
}  // namespace kinema::io
