// Unlabelled markers: 40 markers seen by 6–7 of 8 cameras, blobs shuffled, matched and
// triangulated; a marker seen twice is a ghost unless two rays are allowed.
#include "kinema/mocap/triangulate/correspondence.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "kinema_test/draw.hpp"
#include "kinema_test/synthetic_studio.hpp"

namespace kinema::mocap {
namespace {

using math::Vec2;
using math::Vec3;

using test::studio;

Observation blob_at(int camera, const Vec2& p) { return {camera, p, 1.0}; }

TEST(Correspondence, ReconstructsUnlabelledMarkersAndRejectsGhosts) {
  const auto rig = studio(8);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.2);
  std::vector<Vec3> truth;
  std::vector<Observation> blobs;
  std::vector<int> owner;
  for (int m = 0; m < 40; ++m) {
    const Vec3 r = kinema::test::draw_vec3(u, rng);
    const Vec3 x(0.8 * r.x(), 0.8 * r.y(), 1.0 + 0.7 * r.z());
    truth.push_back(x);
    for (std::size_t c = 0; c < rig.size(); ++c) {
      if ((m + static_cast<int>(c)) % 5 == 0) continue;  // occluded
      const Projection p = project(rig[c], x);
      blobs.push_back(blob_at(static_cast<int>(c), p.pixel + kinema::test::draw_vec2(noise, rng)));
      owner.push_back(m);
    }
  }
  std::vector<int> order(blobs.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<Observation> shuffled;
  std::vector<int> shuffled_owner;
  for (int i : order) {
    shuffled.push_back(blobs[static_cast<std::size_t>(i)]);
    shuffled_owner.push_back(owner[static_cast<std::size_t>(i)]);
  }
  const CorrespondenceResult r = match_unlabelled(rig, shuffled);
  ASSERT_EQ(r.points.size(), 40U);
  EXPECT_TRUE(r.unmatched.empty());
  for (const MatchedPoint& p : r.points) {
    // Every blob of a point belongs to the same marker, and the point is where the marker is.
    const int m = shuffled_owner[static_cast<std::size_t>(p.blobs[0])];
    for (int b : p.blobs) {
      EXPECT_EQ(shuffled_owner[static_cast<std::size_t>(b)], m)
          << "camera " << shuffled[static_cast<std::size_t>(b)].camera;
      if (shuffled_owner[static_cast<std::size_t>(b)] != m) {
        const int o = shuffled_owner[static_cast<std::size_t>(b)];
        for (std::size_t c = 0; c < rig.size(); ++c)
          std::cout << "camera " << c << ": markers " << m << " and " << o << " are "
                    << (project(rig[c], truth[static_cast<std::size_t>(m)]).pixel -
                        project(rig[c], truth[static_cast<std::size_t>(o)]).pixel)
                           .norm()
                    << " px apart\n";
      }
    }
    EXPECT_LT((p.point.point_in_world - truth[static_cast<std::size_t>(m)]).norm(), 2e-3);
    EXPECT_GE(p.point.cameras_used(), 3);
  }
  // A marker seen by only two cameras has no third ray to confirm it: with min_rays 3 it is
  // refused like a ghost; with min_rays 2 it is found.
  const Vec3 lone(0.0, 0.0, 1.2);
  std::vector<Observation> two = {blob_at(0, project(rig[0], lone).pixel),
                                  blob_at(3, project(rig[3], lone).pixel)};
  EXPECT_TRUE(match_unlabelled(rig, two).points.empty());
  EXPECT_EQ(match_unlabelled(rig, two, {.min_rays = 2}).points.size(), 1U);
}

TEST(Correspondence, RecoversATwoCameraMarkerWhoseBlobAnotherPointTookAsSupport) {
  // Marker Y is seen by cameras 1–5 except camera 1, where the body hides it; marker X lies on
  // camera 1's line of sight to Y (10 cm nearer) and is seen only by cameras 0 and 1. Y's point
  // finds X's blob in camera 1 exactly where Y would project and takes it as a spare ray; X must
  // get it back.
  const auto rig = studio(8);
  const Vec3 y(0.2, -0.1, 1.1);
  const Vec3 eye = center_in_world(rig[1]);
  const Vec3 x = y + 0.1 * (eye - y).normalized() + Vec3(0.0, 0.0, 0.006);
  std::vector<Observation> blobs;
  for (int c : {2, 3, 4, 5})
    blobs.push_back(blob_at(c, project(rig[static_cast<std::size_t>(c)], y).pixel));
  for (int c : {0, 1})
    blobs.push_back(blob_at(c, project(rig[static_cast<std::size_t>(c)], x).pixel));
  const double apart = (project(rig[1], x).pixel - project(rig[1], y).pixel).norm();
  ASSERT_GT(apart, 1.0);
  ASSERT_LT(apart, 1.45);
  const CorrespondenceResult r = match_unlabelled(rig, blobs, {.min_rays = 2});
  ASSERT_EQ(r.points.size(), 2U);
  std::vector<Vec3> found = {r.points[0].point.point_in_world, r.points[1].point.point_in_world};
  std::sort(found.begin(), found.end(),
            [&](const Vec3& a, const Vec3& b) { return (a - y).norm() < (b - y).norm(); });
  EXPECT_LT((found[0] - y).norm(), 1e-6);
  EXPECT_LT((found[1] - x).norm(), 1e-6);
  EXPECT_TRUE(r.unmatched.empty());
}

TEST(Correspondence, OptionsValidate) {
  EXPECT_TRUE(CorrespondenceOptions{}.validate());
  EXPECT_FALSE(CorrespondenceOptions{.max_epipolar_px = 0.0}.validate());
  EXPECT_FALSE(CorrespondenceOptions{.max_reprojection_px = -1.0}.validate());
  EXPECT_FALSE(CorrespondenceOptions{.min_rays = 1}.validate());
  EXPECT_FALSE((CorrespondenceOptions{.min_depth_m = 2.0, .max_depth_m = 1.0}.validate()));
  const auto inner = CorrespondenceOptions{.triangulation = {.min_cameras = 0}}.validate();
  ASSERT_FALSE(inner);
  EXPECT_NE(inner.error().message.find("min_cameras"), std::string::npos);
}

}  // namespace
}  // namespace kinema::mocap
