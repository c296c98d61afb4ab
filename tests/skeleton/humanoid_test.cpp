// The humanoid role map: the naming schemes users have (each found by name), the same figures
// renamed to nonsense, listed in another order, namespaced, mirrored, in other units and turned
// (found by structure alone, to the same joints), every humanoid BVH of ../shared/data with the
// joints its scheme names, overrides, and what is refused.
#include "kinema/skeleton/humanoid.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "humanoid_fixture.hpp"
#include "kinema_test/paths.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/io/bvh.hpp"
#include "kinema/math/quaternion.hpp"
#include "kinema/skeleton/pose.hpp"

namespace kinema::skeleton {
namespace {

using math::Vec3;
using R = HumanoidRole;
using Names = std::map<HumanoidRole, std::string>;

const std::string kWalk = kinema::test::source_dir().string() + "/examples/motions/cmu_walk.bvh";

// The left-side name's right-side twin in the schemes here: Left → Right, _L_ → _R_, _L → _R,
// _l → _r, L_ → R_ at the start.
std::string right_of(std::string n) {
  if (auto at = n.find("Left"); at != std::string::npos) return n.replace(at, 4, "Right");
  if (auto at = n.find("_L_"); at != std::string::npos) return n.replace(at, 3, "_R_");
  if (auto at = n.find(" L "); at != std::string::npos) return n.replace(at, 3, " R ");
  if (n.ends_with("_L")) return n.substr(0, n.size() - 2) + "_R";
  if (n.ends_with("_l")) return n.substr(0, n.size() - 2) + "_r";
  if (n.ends_with(".L")) return n.substr(0, n.size() - 2) + ".R";
  if (n.starts_with("L_")) return "R_" + n.substr(2);
  if (n.starts_with("l")) return "r" + n.substr(1);
  return n;
}

// A scheme from its trunk and left-side names (right sides by right_of).
Names scheme(std::vector<std::pair<HumanoidRole, std::string>> trunk_and_left) {
  Names out;
  for (auto& [role, name] : trunk_and_left) {
    out[role] = name;
    const auto i = static_cast<std::size_t>(role);
    if (i >= static_cast<std::size_t>(R::kLeftClavicle) &&
        i < static_cast<std::size_t>(R::kRightClavicle))
      out[static_cast<HumanoidRole>(i + 9)] = right_of(name);
  }
  return out;
}

// Expects `map` to give each role of `expected` that joint ("" : absent).
void expect_roles(const HumanoidMap& map, const Skeleton& sk, const Names& expected,
                  const std::string& what) {
  for (const auto& [role, name] : expected) {
    const JointId j = map[role];
    EXPECT_EQ(j.valid() ? sk.name(j) : std::string(), name) << what << ": " << to_string(role);
  }
}

core::Result<HumanoidMap> map_figure(const test::Figure& f, const RoleOverrides& o = {}) {
  const Skeleton sk = f.build();
  return map_humanoid(sk, f.positions(sk), o);
}

const Names kCmuWalk = scheme({{R::kPelvis, "Hips"},
                               {R::kSpine, "Spine"},
                               {R::kChest, "Spine1"},
                               {R::kNeck, "Neck"},
                               {R::kHead, "Head"},
                               {R::kHeadTop, "Head_End"},
                               {R::kLeftClavicle, "LeftShoulder"},
                               {R::kLeftShoulder, "LeftArm"},
                               {R::kLeftElbow, "LeftForeArm"},
                               {R::kLeftWrist, "LeftHand"},
                               {R::kLeftFinger, "LeftHandIndex1"},
                               {R::kLeftHip, "LeftUpLeg"},
                               {R::kLeftKnee, "LeftLeg"},
                               {R::kLeftAnkle, "LeftFoot"},
                               {R::kLeftToe, "LeftToeBase"}});

TEST(Humanoid, RoleAndSourceNamesRoundTrip) {
  int required = 0;
  for (HumanoidRole r : humanoid_roles()) {
    auto back = parse_humanoid_role(to_string(r));
    ASSERT_TRUE(back);
    EXPECT_EQ(*back, r);
    required += is_required(r);
  }
  EXPECT_EQ(humanoid_roles().size(), kHumanoidRoleCount);
  EXPECT_EQ(required, 14);  // pelvis, head, and six per side
  auto bad = parse_humanoid_role("left_kneecap");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, core::ErrorCode::kParse);
  EXPECT_NE(bad.error().message.find("left_knee"), std::string::npos);
  for (RoleSource s :
       {RoleSource::kName, RoleSource::kStructure, RoleSource::kOverride, RoleSource::kAbsent})
    EXPECT_EQ(*parse_role_source(to_string(s)), s);
  EXPECT_FALSE(parse_role_source("guess"));
}

TEST(Humanoid, TheBundledCmuWalkMapsAsItsNamesSay) {
  auto motion = io::read_bvh(kWalk);
  ASSERT_TRUE(motion) << motion.error().to_string();
  auto map = map_humanoid(*motion);
  ASSERT_TRUE(map) << map.error().to_string();
  expect_roles(*map, motion->skeleton, kCmuWalk, "cmu_walk");
  EXPECT_EQ(map->source(R::kLeftHip), RoleSource::kName);       // not the LHipJoint offset bone
  EXPECT_EQ(map->source(R::kLeftClavicle), RoleSource::kName);  // "Shoulder" there: the girdle
  EXPECT_EQ(map->source(R::kChest), RoleSource::kStructure);    // Spine1: the arms' parent
  // The rest pose (a T-pose) stands, so placing things uses it; the map is the same there.
  EXPECT_EQ(standing_pose(*motion, *map), rest_pose(motion->skeleton));
  auto at_rest = map_humanoid(motion->skeleton,
                              joint_positions(motion->skeleton, rest_pose(motion->skeleton)));
  ASSERT_TRUE(at_rest);
  EXPECT_EQ(at_rest->joints, map->joints);
}

// Naming schemes not in ../shared/data, on a hand-made standing figure.
TEST(Humanoid, NamingSchemesMapByName) {
  const std::vector<std::pair<std::string, Names>> schemes = {
      {"Mixamo", scheme({{R::kPelvis, "mixamorig:Hips"},
                         {R::kSpine, "mixamorig:Spine"},
                         {R::kChest, "mixamorig:Spine2"},
                         {R::kNeck, "mixamorig:Neck"},
                         {R::kHead, "mixamorig:Head"},
                         {R::kHeadTop, "mixamorig:HeadTop_End"},
                         {R::kLeftClavicle, "mixamorig:LeftShoulder"},
                         {R::kLeftShoulder, "mixamorig:LeftArm"},
                         {R::kLeftElbow, "mixamorig:LeftForeArm"},
                         {R::kLeftWrist, "mixamorig:LeftHand"},
                         {R::kLeftFinger, "mixamorig:LeftHandMiddle1"},
                         {R::kLeftHip, "mixamorig:LeftUpLeg"},
                         {R::kLeftKnee, "mixamorig:LeftLeg"},
                         {R::kLeftAnkle, "mixamorig:LeftFoot"},
                         {R::kLeftToe, "mixamorig:LeftToeBase"}})},
      {"SMPL", scheme({{R::kPelvis, "Pelvis"},
                       {R::kSpine, "Spine1"},
                       {R::kChest, "Spine3"},
                       {R::kNeck, "Neck"},
                       {R::kHead, "Head"},
                       {R::kHeadTop, ""},
                       {R::kLeftClavicle, "L_Collar"},
                       {R::kLeftShoulder, "L_Shoulder"},
                       {R::kLeftElbow, "L_Elbow"},
                       {R::kLeftWrist, "L_Wrist"},
                       {R::kLeftFinger, "L_Hand"},
                       {R::kLeftHip, "L_Hip"},
                       {R::kLeftKnee, "L_Knee"},
                       {R::kLeftAnkle, "L_Ankle"},
                       {R::kLeftToe, "L_Foot"}})},
      {"Daz", scheme({{R::kPelvis, "hip"},
                      {R::kSpine, "abdomen"},
                      {R::kChest, "chest"},
                      {R::kNeck, "neck"},
                      {R::kHead, "head"},
                      {R::kHeadTop, ""},
                      {R::kLeftClavicle, "lCollar"},
                      {R::kLeftShoulder, "lShldr"},
                      {R::kLeftElbow, "lForeArm"},
                      {R::kLeftWrist, "lHand"},
                      {R::kLeftFinger, "lMid1"},
                      {R::kLeftHip, "lThigh"},
                      {R::kLeftKnee, "lShin"},
                      {R::kLeftAnkle, "lFoot"},
                      {R::kLeftToe, "lToe"}})},
      {"3ds Max Biped", scheme({{R::kPelvis, "Bip01 Pelvis"},
                                {R::kSpine, "Bip01 Spine"},
                                {R::kChest, "Bip01 Spine2"},
                                {R::kNeck, "Bip01 Neck"},
                                {R::kHead, "Bip01 Head"},
                                {R::kHeadTop, "Bip01 HeadNub"},
                                {R::kLeftClavicle, "Bip01 L Clavicle"},
                                {R::kLeftShoulder, "Bip01 L UpperArm"},
                                {R::kLeftElbow, "Bip01 L Forearm"},
                                {R::kLeftWrist, "Bip01 L Hand"},
                                {R::kLeftFinger, "Bip01 L Finger2"},
                                {R::kLeftHip, "Bip01 L Thigh"},
                                {R::kLeftKnee, "Bip01 L Calf"},
                                {R::kLeftAnkle, "Bip01 L Foot"},
                                {R::kLeftToe, "Bip01 L Toe0"}})},
      {"Blender", scheme({{R::kPelvis, "hips"},
                          {R::kSpine, "spine"},
                          {R::kChest, "chest"},
                          {R::kNeck, "neck"},
                          {R::kHead, "head"},
                          {R::kHeadTop, ""},
                          {R::kLeftClavicle, "shoulder.L"},
                          {R::kLeftShoulder, "upper_arm.L"},
                          {R::kLeftElbow, "forearm.L"},
                          {R::kLeftWrist, "hand.L"},
                          {R::kLeftFinger, "f_middle.01.L"},
                          {R::kLeftHip, "thigh.L"},
                          {R::kLeftKnee, "shin.L"},
                          {R::kLeftAnkle, "foot.L"},
                          {R::kLeftToe, "toe.L"}})},
      {"Character Creator", scheme({{R::kPelvis, "CC_Base_Pelvis"},
                                    {R::kSpine, "CC_Base_Waist"},
                                    {R::kChest, "CC_Base_Spine02"},
                                    {R::kNeck, "CC_Base_NeckTwist01"},
                                    {R::kHead, "CC_Base_Head"},
                                    {R::kHeadTop, ""},
                                    {R::kLeftClavicle, "CC_Base_L_Clavicle"},
                                    {R::kLeftShoulder, "CC_Base_L_Upperarm"},
                                    {R::kLeftElbow, "CC_Base_L_Forearm"},
                                    {R::kLeftWrist, "CC_Base_L_Hand"},
                                    {R::kLeftFinger, "CC_Base_L_Mid1"},
                                    {R::kLeftHip, "CC_Base_L_Thigh"},
                                    {R::kLeftKnee, "CC_Base_L_Calf"},
                                    {R::kLeftAnkle, "CC_Base_L_Foot"},
                                    {R::kLeftToe, "CC_Base_L_ToeBase"}})},
  };
  for (const auto& entry : schemes) {
    // Named, not structured bindings: clang 14 lets no lambda capture those.
    const std::string& what = entry.first;
    const Names& names = entry.second;
    const auto name = [&](HumanoidRole r) { return names.at(r); };
    // Twist bones beside the thigh and the forearm: named, so passed over.
    const bool cc = what == "Character Creator";
    const test::Figure f = test::standing_figure(
        name, cc ? std::vector<test::Placed>{{"CC_Base_L_ThighTwist01", "CC_Base_L_Thigh",
                                              Vec3(0.095, 0.8, 0)},
                                             {"CC_Base_L_ForearmTwist01", "CC_Base_L_Forearm",
                                              Vec3(0.55, 1.45, 0)}}
                 : std::vector<test::Placed>{});
    auto map = map_figure(f);
    ASSERT_TRUE(map) << what << ": " << map.error().to_string();
    const Skeleton sk = f.build();
    expect_roles(*map, sk, names, what);
    for (HumanoidRole r : humanoid_roles()) {
      if (is_required(r)) {
        EXPECT_EQ(map->source(r), RoleSource::kName) << what << ": " << to_string(r);
      }
    }
  }
}

TEST(Humanoid, OpenSimBodiesMapByName) {
  // gait2354's bodies: pelvis, femur, tibia, talus, calcn (the heel, behind the ankle), toes,
  // torso; the arm bodies of the full-body models (humerus, ulna, hand). Structure alone would
  // take the heel for the toe; the names correct it.
  using test::Placed;
  std::vector<Placed> joints = {{"pelvis", "", Vec3(0, 1.0, 0)},
                                {"torso", "pelvis", Vec3(0, 1.3, 0)},
                                {"head", "torso", Vec3(0, 1.6, 0)},
                                {"head_End", "head", Vec3(0, 1.8, 0), true}};
  for (const char* s : {"l", "r"}) {
    const double x = s[0] == 'l' ? 1.0 : -1.0;
    const std::string t(s);
    joints.push_back({"clavicle_" + t, "torso", Vec3(x * 0.03, 1.45, 0.02)});
    joints.push_back({"humerus_" + t, "clavicle_" + t, Vec3(x * 0.19, 1.45, 0)});
    joints.push_back({"ulna_" + t, "humerus_" + t, Vec3(x * 0.47, 1.45, 0)});
    joints.push_back({"hand_" + t, "ulna_" + t, Vec3(x * 0.72, 1.45, 0)});
    joints.push_back({"hand_" + t + "_End", "hand_" + t, Vec3(x * 0.82, 1.45, 0), true});
    joints.push_back({"femur_" + t, "pelvis", Vec3(x * 0.09, 0.93, 0)});
    joints.push_back({"tibia_" + t, "femur_" + t, Vec3(x * 0.1, 0.5, 0)});
    joints.push_back({"talus_" + t, "tibia_" + t, Vec3(x * 0.1, 0.08, 0)});
    joints.push_back({"calcn_" + t, "talus_" + t, Vec3(x * 0.1, 0.04, -0.05)});
    joints.push_back({"toes_" + t, "calcn_" + t, Vec3(x * 0.11, 0.02, 0.14)});
  }
  const test::Figure f = test::figure_from(joints);
  auto map = map_figure(f);
  ASSERT_TRUE(map) << map.error().to_string();
  expect_roles(*map, f.build(),
               {{R::kPelvis, "pelvis"},
                {R::kChest, "torso"},
                {R::kHead, "head"},
                {R::kLeftHip, "femur_l"},
                {R::kRightKnee, "tibia_r"},
                {R::kLeftAnkle, "talus_l"},
                {R::kRightToe, "toes_r"},
                {R::kLeftShoulder, "humerus_l"},
                {R::kRightElbow, "ulna_r"},
                {R::kLeftWrist, "hand_l"},
                {R::kLeftClavicle, "clavicle_l"}},
               "OpenSim");
}

// Variants of a figure whose map is known: nonsense names (structure alone), another order of
// children, namespaces, a mirror image, other units, a turn. Each maps to the same joints (or a
// joint at the same place: two coincident joints rotate the same segment).
void expect_variants_map_alike(const test::Figure& original, const std::string& what) {
  auto reference = map_figure(original);
  ASSERT_TRUE(reference) << what << ": " << reference.error().to_string();
  const Skeleton sk0 = original.build();
  std::map<std::string, std::string> nonsense, back;
  for (std::size_t j = 0; j < sk0.joint_count(); ++j) {
    const std::string n = fmt::format("n{:04}", (j * 7919) % 10007);
    nonsense[sk0.name(JointId(static_cast<int>(j)))] = n;
    back[n] = sk0.name(JointId(static_cast<int>(j)));
  }
  double size = 0.0;
  for (const auto& [n, p] : original.at)
    for (const auto& [m, q] : original.at) size = std::max(size, (p - q).norm());
  struct Variant {
    std::string name;
    test::Figure figure;
    bool mirrored = false;
    bool by_structure = false;
    std::function<std::string(const std::string&)> original_name;
  };
  const auto same = [](const std::string& n) { return n; };
  const auto unnamed = [&](const std::string& n) { return nonsense.at(n); };
  const auto mirror = [](const Vec3& p) { return Vec3(-p.x(), p.y(), p.z()); };
  const math::Quat turn = math::Quat(Eigen::AngleAxisd(2.1, Vec3(0.3, -0.8, 0.5).normalized()));
  std::vector<Variant> variants = {
      {"nonsense names", test::renamed(original, unnamed), false, true,
       [&](const std::string& n) { return back.at(n); }},
      {"shuffled children", test::shuffled(original, 7), false, false, same},
      {"nonsense, shuffled", test::shuffled(test::renamed(original, unnamed), 11), false, true,
       [&](const std::string& n) { return back.at(n); }},
      {"namespaced", test::renamed(original, [](const std::string& n) { return "rig:" + n; }),
       false, false, [](const std::string& n) { return n.substr(4); }},
      {"mirrored, nonsense", test::moved(test::renamed(original, unnamed), mirror), true, true,
       [&](const std::string& n) { return back.at(n); }},
      {"in centimetres", test::moved(original, [](const Vec3& p) { return Vec3(100.0 * p); }),
       false, false, same},
      {"in millimetres", test::moved(original, [](const Vec3& p) { return Vec3(1000.0 * p); }),
       false, false, same},
      {"in inches", test::moved(original, [](const Vec3& p) { return Vec3(p / 0.0254); }), false,
       false, same},
      {"turned, nonsense",
       test::moved(test::renamed(original, unnamed), [&](const Vec3& p) { return Vec3(turn * p); }),
       false, true, [&](const std::string& n) { return back.at(n); }},
  };
  const auto p0 = original.positions(sk0);
  for (const Variant& v : variants) {
    auto map = map_figure(v.figure);
    ASSERT_TRUE(map) << what << ", " << v.name << ": " << map.error().to_string();
    const Skeleton sk = v.figure.build();
    for (HumanoidRole r : humanoid_roles()) {
      // A mirror image's left is the original's right.
      const auto i = static_cast<std::size_t>(r);
      HumanoidRole expected_role = r;
      if (v.mirrored && i >= static_cast<std::size_t>(R::kLeftClavicle))
        expected_role = static_cast<HumanoidRole>(
            i < static_cast<std::size_t>(R::kRightClavicle) ? i + 9 : i - 9);
      const JointId want = (*reference)[expected_role];
      const JointId got = (*map)[r];
      if (!want.valid() && !is_required(r)) continue;  // optional and absent: may be found now
      ASSERT_EQ(got.valid(), want.valid()) << what << ", " << v.name << ": " << to_string(r);
      if (!want.valid()) continue;
      const std::string got_name = v.original_name(sk.name(got));
      const std::string want_name = sk0.name(want);
      const bool coincident =
          (p0[sk0.find(got_name).index()] - p0[want.index()]).norm() < 1e-6 * size;
      EXPECT_TRUE(got_name == want_name || coincident)
          << what << ", " << v.name << ": " << to_string(r) << " is " << got_name << ", not "
          << want_name;
      if (v.by_structure && is_required(r)) {
        EXPECT_EQ(map->source(r), RoleSource::kStructure) << what << ", " << v.name;
      }
    }
  }
}

TEST(Humanoid, VariantsOfTheCmuWalkMapAlike) {
  auto motion = io::read_bvh(kWalk);
  ASSERT_TRUE(motion);
  expect_variants_map_alike(test::figure_of(*motion), "cmu_walk at frame 0");
  const auto rest = rest_pose(motion->skeleton);
  test::Figure t_pose{.desc = motion->skeleton.description(), .at = {}};
  const auto p = joint_positions(motion->skeleton, rest);
  for (std::size_t j = 0; j < p.size(); ++j)
    t_pose.at[motion->skeleton.name(JointId(static_cast<int>(j)))] = p[j];
  expect_variants_map_alike(t_pose, "cmu_walk's T-pose");
  expect_variants_map_alike(test::standing_figure([](HumanoidRole r) { return kCmuWalk.at(r); }),
                            "a standing figure");
}

struct SharedFile {
  std::string path;
  bool replace_positions = false;
  Names expected;
};

std::vector<SharedFile> shared_files() {
  const Names bvh11 = scheme({{R::kPelvis, "Hips"},
                              {R::kSpine, "Chest"},
                              {R::kChest, "Chest2"},
                              {R::kNeck, "lowerneck"},
                              {R::kHead, "Head"},
                              {R::kHeadTop, "Head_End"},
                              {R::kLeftClavicle, "LeftCollar"},
                              {R::kLeftShoulder, "LeftShoulder"},
                              {R::kLeftElbow, "LeftElbow"},
                              {R::kLeftWrist, "LeftWrist"},
                              {R::kLeftFinger, "LFingers"},
                              {R::kLeftHip, "LeftHip"},
                              {R::kLeftKnee, "LeftKnee"},
                              {R::kLeftAnkle, "LeftAnkle"},
                              {R::kLeftToe, "LeftToe"}});
  Names bvh11_fixed = bvh11;
  bvh11_fixed[R::kRightFinger] = "RFingers";
  const Names bandai = scheme({{R::kPelvis, "Hips"},
                               {R::kSpine, "Spine"},
                               {R::kChest, "Chest"},
                               {R::kNeck, "Neck"},
                               {R::kHead, "Head"},
                               {R::kHeadTop, "Head_End"},
                               {R::kLeftClavicle, "Shoulder_L"},
                               {R::kLeftShoulder, "UpperArm_L"},
                               {R::kLeftElbow, "LowerArm_L"},
                               {R::kLeftWrist, "Hand_L"},
                               {R::kLeftFinger, "Hand_L_End"},
                               {R::kLeftHip, "UpperLeg_L"},
                               {R::kLeftKnee, "LowerLeg_L"},
                               {R::kLeftAnkle, "Foot_L"},
                               {R::kLeftToe, "Toes_L"}});
  const Names iclone = scheme({{R::kPelvis, "CC_Base_Pelvis"},
                               {R::kSpine, "CC_Base_Waist"},
                               {R::kChest, "CC_Base_Spine02"},
                               {R::kNeck, "CC_Base_NeckTwist01"},
                               {R::kHead, "CC_Base_Head"},
                               {R::kLeftClavicle, "CC_Base_L_Clavicle"},
                               {R::kLeftShoulder, "CC_Base_L_Upperarm"},
                               {R::kLeftElbow, "CC_Base_L_Forearm"},
                               {R::kLeftWrist, "CC_Base_L_Hand"},
                               {R::kLeftHip, "CC_Base_L_Thigh"},
                               {R::kLeftKnee, "CC_Base_L_Calf"},
                               {R::kLeftAnkle, "CC_Base_L_Foot"},
                               {R::kLeftToe, "CC_Base_L_ToeBase"}});
  const Names mocapbank = scheme({{R::kPelvis, "Hips"},
                                  {R::kSpine, "Chest"},
                                  {R::kChest, "Chest2"},
                                  {R::kNeck, "Neck"},
                                  {R::kHead, "Head"},
                                  {R::kHeadTop, "Head_End"},
                                  {R::kLeftClavicle, "LeftCollar"},
                                  {R::kLeftShoulder, "LeftShoulder"},
                                  {R::kLeftElbow, "LeftElbow"},
                                  {R::kLeftWrist, "LeftWrist"},
                                  {R::kLeftFinger, "LeftWrist_End"},
                                  {R::kLeftHip, "LeftHip"},
                                  {R::kLeftKnee, "LeftKnee"},
                                  {R::kLeftAnkle, "LeftAnkle"},
                                  {R::kLeftToe, "LeftAnkle_End"}});
  std::vector<SharedFile> files;
  for (const char* f :
       {"dataset-1_bow_normal_001", "dataset-1_kick_normal_001", "dataset-1_run_normal_001",
        "dataset-1_walk_giant_001", "dataset-1_walk_normal_002", "dataset-2_run_normal_001",
        "dataset-2_walk_normal_001", "dataset-2_wave-both-hands_normal_001"})
    files.push_back({std::string("bandai_namco/") + f + ".bvh", true, bandai});
  for (const char* f : {"131_01", "131_03", "scaled_131_01"})
    files.push_back({std::string("cmu_bvh11/") + f + ".bvh", false, bvh11_fixed});
  files.push_back({"cmu_cgspeed_dme/example_cmu.bvh", false, kCmuWalk});
  for (const char* f : {"002_03", "006_09", "007_12"})
    files.push_back({std::string("cmu_iclone/") + f + ".bvh", false, iclone});
  files.push_back({"misc_origins/mocapbank_test_mocapbank.bvh", false, mocapbank});
  for (const char* f : {"angry_13_000", "neutral_01_000", "old_13_000", "sexy_01_000"})
    files.push_back({std::string("xia_style_cmu_skeleton/") + f + ".bvh", false, kCmuWalk});
  return files;
}

TEST(Humanoid, EveryBvhOfTheSharedDataMapsWithItsSchemesJoints) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  std::size_t count = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(data / "bvh"))
    count += entry.path().extension() == ".bvh";
  const auto files = shared_files();
  EXPECT_EQ(count, files.size()) << "a BVH file was added to ../shared/data: give it a scheme";
  for (const SharedFile& f : files) {
    const io::BvhReadOptions read{.position_channels = f.replace_positions
                                                           ? io::BvhPositionChannels::kReplaceOffset
                                                           : io::BvhPositionChannels::kAddToOffset};
    auto motion = io::read_bvh(data / "bvh" / f.path, read);
    ASSERT_TRUE(motion) << motion.error().to_string();
    auto map = map_humanoid(*motion);
    ASSERT_TRUE(map) << f.path << ": " << map.error().to_string();
    expect_roles(*map, motion->skeleton, f.expected, f.path);
    for (HumanoidRole r : humanoid_roles())
      EXPECT_TRUE((*map)[r].valid()) << f.path << ": " << to_string(r) << " absent";
    // One file per scheme also maps alike renamed, shuffled, mirrored, scaled and turned.
    if (f.path.find("walk_normal_002") != std::string::npos || f.path.ends_with("131_01.bvh") ||
        f.path.ends_with("002_03.bvh") || f.path.find("mocapbank") != std::string::npos ||
        f.path.find("example_cmu") != std::string::npos)
      expect_variants_map_alike(test::figure_of(*motion), f.path);
  }
}

TEST(Humanoid, RestPosesThatDoNotStandGiveWayToTheFirstFrame) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  // Bandai Namco with its positions replacing the offsets: every joint at the origin at rest.
  auto bandai = io::read_bvh(data / "bvh/bandai_namco/dataset-1_walk_normal_002.bvh",
                             {.position_channels = io::BvhPositionChannels::kReplaceOffset});
  ASSERT_TRUE(bandai);
  auto map = map_humanoid(*bandai);
  ASSERT_TRUE(map);
  EXPECT_FALSE(is_standing(*map, joint_positions(bandai->skeleton, rest_pose(bandai->skeleton))));
  const auto first = bandai->frame(0);
  EXPECT_EQ(standing_pose(*bandai, *map), std::vector<double>(first.begin(), first.end()));
  // Character Creator: the rest pose's legs point up; frame 0 is a T-pose.
  auto iclone = io::read_bvh(data / "bvh/cmu_iclone/002_03.bvh");
  ASSERT_TRUE(iclone);
  auto cc = map_humanoid(*iclone);
  ASSERT_TRUE(cc);
  EXPECT_FALSE(is_standing(*cc, joint_positions(iclone->skeleton, rest_pose(iclone->skeleton))));
  EXPECT_TRUE(is_standing(*cc, joint_positions(iclone->skeleton, iclone->frame(0))));
}

TEST(Humanoid, OverridesComeLastAndAreChecked) {
  auto motion = io::read_bvh(kWalk);
  ASSERT_TRUE(motion);
  RoleOverrides o{.roles = {{R::kLeftFinger, std::nullopt},
                            {R::kSpine, std::string("LowerBack")},
                            {R::kChest, std::string("Spine")},
                            {R::kChest, std::string("Spine1")}}};
  auto map = map_humanoid(*motion, o);
  ASSERT_TRUE(map) << map.error().to_string();
  EXPECT_FALSE((*map)[R::kLeftFinger].valid());
  EXPECT_EQ(map->source(R::kLeftFinger), RoleSource::kOverride);
  EXPECT_EQ(motion->skeleton.name((*map)[R::kSpine]), "LowerBack");
  EXPECT_EQ(motion->skeleton.name((*map)[R::kChest]), "Spine1");  // the later entry wins
  EXPECT_EQ(map->source(R::kChest), RoleSource::kOverride);
  auto unknown = map_humanoid(*motion, {.roles = {{R::kHead, std::string("Skull")}}});
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message.find("'Skull'"), std::string::npos);
  auto headless = map_humanoid(*motion, {.roles = {{R::kHead, std::nullopt}}});
  ASSERT_FALSE(headless);
  EXPECT_NE(headless.error().message.find("head"), std::string::npos);
}

TEST(Humanoid, RefusesWhatIsNoHumanoidWithAReason) {
  // A snake: one chain, no limbs, no names.
  std::vector<test::Placed> snake{{"s0", "", Vec3::Zero()}};
  for (int i = 1; i < 12; ++i)
    snake.push_back({fmt::format("s{}", i), fmt::format("s{}", i - 1), Vec3(0.1 * i, 0, 0)});
  auto refused = map_figure(test::figure_from(snake));
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, core::ErrorCode::kInvalidArgument);
  for (const char* words : {"pelvis", "left_knee", "pairs of limbs", "role file"})
    EXPECT_NE(refused.error().message.find(words), std::string::npos) << refused.error().message;
  // Limbs but no feet and no sides in the names: left cannot be told from right.
  const test::Figure f = test::standing_figure([](HumanoidRole r) {
    return r == R::kLeftToe || r == R::kRightToe ? std::string()
                                                 : fmt::format("x{}", static_cast<int>(r));
  });
  test::Figure footless;
  for (const auto& j : f.desc.joints) {
    if (j.parent == "x13" || j.parent == "x22") continue;  // the ends beyond the ankles
    footless.desc.joints.push_back(j);
    footless.at[j.name] = f.at.at(j.name);
  }
  auto sideless = map_figure(footless);
  ASSERT_FALSE(sideless);
  EXPECT_NE(sideless.error().message.find("which is left"), std::string::npos)
      << sideless.error().message;
  auto motion = io::read_bvh(kWalk);
  ASSERT_TRUE(motion);
  const Skeleton& sk = motion->skeleton;
  EXPECT_FALSE(map_humanoid(sk, std::vector<Vec3>(3, Vec3::Zero())));
  auto flat = map_humanoid(sk, std::vector<Vec3>(sk.joint_count(), Vec3::Zero()));
  ASSERT_FALSE(flat);
  EXPECT_NE(flat.error().message.find("same place"), std::string::npos);
  std::vector<Vec3> nan = joint_positions(sk, rest_pose(sk));
  nan[4].x() = std::nan("");
  EXPECT_FALSE(map_humanoid(sk, nan));
}

}  // namespace
}  // namespace kinema::skeleton
