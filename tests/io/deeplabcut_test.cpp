// DeepLabCut's CSV files: single-animal output, labelled data (index columns, no likelihood),
// multi-animal files, CRLF and quoted cells; a directory of cameras matched by bodypart name;
// every malformed file refused at its line and column with a sentence.
#include "kinema/io/deeplabcut.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

namespace kinema::io {
namespace {

namespace fs = std::filesystem;

constexpr const char* kSingle =
    "scorer,DLC_resnet50_mouse,DLC_resnet50_mouse,DLC_resnet50_mouse,DLC_resnet50_mouse,"
    "DLC_resnet50_mouse,DLC_resnet50_mouse\n"
    "bodyparts,snout,snout,snout,tail,tail,tail\n"
    "coords,x,y,likelihood,x,y,likelihood\n"
    "0,412.25,230.5,0.998,300,200.125,0.01\n"
    "1,413.5,231,0.5,,,\n"
    "2,NaN,NaN,0.0,301.5,201,0.75\n";

TEST(DeepLabCut, ReadsBodypartsInColumnOrderWithTheLikelihoodAsWeight) {
  const auto obs = parse_deeplabcut_csv(kSingle, "top", "top.csv");
  ASSERT_TRUE(obs) << obs.error().to_string();
  ASSERT_TRUE(obs->validate());
  EXPECT_EQ(obs->cameras, (std::vector<std::string>{"top"}));
  EXPECT_EQ(obs->markers, (std::vector<std::string>{"snout", "tail"}));
  ASSERT_EQ(obs->frame_count(), 3u);
  ASSERT_EQ(obs->frames[0].size(), 2u);
  EXPECT_EQ(obs->frames[0][0].pixel, math::Vec2(412.25, 230.5));
  EXPECT_EQ(obs->frames[0][0].weight, 0.998);
  EXPECT_EQ(obs->frames[0][1].marker, 1);
  EXPECT_EQ(obs->frames[0][1].pixel, math::Vec2(300, 200.125));
  EXPECT_EQ(obs->frames[0][1].weight, 0.01);  // low likelihoods are points: --min-confidence
  ASSERT_EQ(obs->frames[1].size(), 1u);       // empty cells: not seen
  EXPECT_EQ(obs->frames[1][0].marker, 0);
  ASSERT_EQ(obs->frames[2].size(), 1u);  // NaN: not seen
  EXPECT_EQ(obs->frames[2][0].marker, 1);
  // CRLF line ends, quoted cells and a trailing blank line read the same.
  std::string crlf;
  for (const char c : std::string(kSingle))
    crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  crlf.replace(crlf.find("bodyparts,snout"), 15, "bodyparts,\"snout\"");
  crlf += "\r\n";
  const auto same = parse_deeplabcut_csv(crlf, "top");
  ASSERT_TRUE(same) << same.error().to_string();
  EXPECT_EQ(same->markers, obs->markers);
  ASSERT_EQ(same->frame_count(), 3u);
  EXPECT_EQ(same->frames[0][1].pixel, obs->frames[0][1].pixel);
}

TEST(DeepLabCut, ReadsLabelledDataAndOneIndividualOfAMultiAnimalFile) {
  // CollectedData: three index columns, x and y only (weight 1).
  const auto labelled = parse_deeplabcut_csv(
      "scorer,,,Alice,Alice,Alice,Alice\n"
      "bodyparts,,,nose,nose,paw,paw\n"
      "coords,,,x,y,x,y\n"
      "labeled-data,vid1,img001.png,10,20,,\n"
      "labeled-data,vid1,img002.png,11,21,30,40\n",
      "cam");
  ASSERT_TRUE(labelled) << labelled.error().to_string();
  EXPECT_EQ(labelled->markers, (std::vector<std::string>{"nose", "paw"}));
  ASSERT_EQ(labelled->frames[1].size(), 2u);
  EXPECT_EQ(labelled->frames[1][1].pixel, math::Vec2(30, 40));
  EXPECT_EQ(labelled->frames[1][1].weight, 1.0);
  const std::string multi =
      "scorer,S,S,S,S,S,S\n"
      "individuals,mus1,mus1,mus1,mus2,mus2,mus2\n"
      "bodyparts,nose,nose,nose,nose,nose,nose\n"
      "coords,x,y,likelihood,x,y,likelihood\n"
      "0,1,2,0.9,5,6,0.8\n";
  const auto first = parse_deeplabcut_csv(multi, "cam");
  ASSERT_TRUE(first) << first.error().to_string();
  EXPECT_EQ(first->markers, (std::vector<std::string>{"nose"}));
  EXPECT_EQ(first->frames[0][0].pixel, math::Vec2(1, 2));
  const auto second = parse_deeplabcut_csv(multi, "cam", "m.csv", {.individual = 1});
  ASSERT_TRUE(second) << second.error().to_string();
  EXPECT_EQ(second->frames[0][0].pixel, math::Vec2(5, 6));
  EXPECT_EQ(second->frames[0][0].weight, 0.8);
  const auto third = parse_deeplabcut_csv(multi, "cam", "m.csv", {.individual = 2});
  ASSERT_FALSE(third);
  EXPECT_EQ(third.error().code, core::ErrorCode::kInvalidArgument);
  EXPECT_EQ(third.error().location.line, 2);
  EXPECT_FALSE(parse_deeplabcut_csv(multi, "cam", "m.csv", {.individual = -1}));
}

TEST(DeepLabCut, RefusesBrokenFilesAtTheirLineAndColumn) {
  struct Case {
    std::string text;
    int line;
    int column;
    std::string words;
  };
  const std::string header = "scorer,s,s,s\nbodyparts,a,a,a\ncoords,x,y,likelihood\n";
  const std::vector<Case> cases = {
      {"", 1, 1, "header rows scorer, bodyparts and coords"},
      {"scorer,s\nparts,a\n", 2, 1, "header rows"},
      {"scorer,s,s\nbodyparts,a,a\n", 2, 1, "header rows"},
      {"scorer,s,s,s\nbodyparts,a,a,a\ncoords,x,likelihood,y\n", 3, 8, "other than x, y"},
      {"scorer,s,s,s,s\nbodyparts,a,a,b,b\ncoords,x,y,x,y\n0,1,2,3,4\n", 0, 0, ""},  // fine
      {"scorer,s,s,s,s\nbodyparts,a,a,a,a\ncoords,x,y,x,y\n", 2, 15, "listed twice"},
      {"scorer,s,s,s\nbodyparts,a,a,a\ncoords,x,y\n", 1, 1, "differ in length"},
      {"scorer,s,s\nbodyparts,a,a\ncoords,u,v\n", 3, 1, "no x column"},
      {header + "0,1,2\n", 4, 1, "3 cells; the header has 4"},
      {header + "0,1,2,0.5\n1,1,zz,0.5\n", 5, 5, "'zz' is not a number"},
      {header + "0,1,inf,0.5\n", 4, 5, "not finite"},
      {header + "0,1,2,-0.5\n", 4, 7, "must not be negative"},
      {header + "0,\"1,2,0.5\n", 4, 0, "not closed"},
      {header + "0,1,2,0.5\n\n1,1,2,0.5\n", 5, 1, "1 cells"},
  };
  for (const Case& c : cases) {
    const auto r = parse_deeplabcut_csv(c.text, "cam", "f.csv");
    if (c.words.empty()) {
      EXPECT_TRUE(r) << r.error().to_string();
      continue;
    }
    ASSERT_FALSE(r) << c.text;
    EXPECT_EQ(r.error().code, core::ErrorCode::kParse) << r.error().to_string();
    EXPECT_EQ(r.error().location.file, "f.csv");
    EXPECT_EQ(r.error().location.line, c.line) << r.error().to_string();
    EXPECT_EQ(r.error().location.column, c.column) << r.error().to_string();
    EXPECT_NE(r.error().message.find(c.words), std::string::npos) << r.error().to_string();
  }
}

TEST(DeepLabCut, DirectoriesMatchBodypartsByNameAndNeedEqualFrames) {
  const fs::path dir = fs::temp_directory_path() / "kinema_dlc_dir";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "cam_a.csv") << kSingle;
  // cam_b lists the tail first.
  std::ofstream(dir / "cam_b.csv")
      << "scorer,s,s,s,s,s,s\nbodyparts,tail,tail,tail,snout,snout,snout\n"
         "coords,x,y,likelihood,x,y,likelihood\n"
         "0,1,2,0.5,3,4,0.6\n1,1,2,0.5,3,4,0.6\n2,1,2,0.5,3,4,0.6\n";
  std::ofstream(dir / "notes.txt") << "not a camera";
  EXPECT_TRUE(is_deeplabcut_directory(dir));
  const auto obs = read_deeplabcut_directory(dir);
  ASSERT_TRUE(obs) << obs.error().to_string();
  ASSERT_TRUE(obs->validate());
  EXPECT_EQ(obs->cameras, (std::vector<std::string>{"cam_a", "cam_b"}));
  EXPECT_EQ(obs->markers, (std::vector<std::string>{"snout", "tail"}));
  ASSERT_EQ(obs->frames[0].size(), 4u);
  const mocap::Observation& b_snout = obs->frames[0][2];
  EXPECT_EQ(b_snout.camera, 1);
  EXPECT_EQ(b_snout.marker, 0);
  EXPECT_EQ(b_snout.pixel, math::Vec2(3, 4));
  EXPECT_EQ(obs->frames[0][3].pixel, math::Vec2(1, 2));
  // Another bodypart, or a frame fewer: refused at that file.
  std::ofstream(dir / "cam_c.csv")
      << "scorer,s,s\nbodyparts,ear,ear\ncoords,x,y\n0,1,2\n1,1,2\n2,1,2\n";
  const auto other = read_deeplabcut_directory(dir);
  ASSERT_FALSE(other);
  EXPECT_NE(other.error().location.file.find("cam_c.csv"), std::string::npos);
  EXPECT_NE(other.error().message.find("bodyparts differ"), std::string::npos);
  std::ofstream(dir / "cam_c.csv") << "scorer,s,s,s,s\nbodyparts,tail,tail,snout,snout\n"
                                      "coords,x,y,x,y\n0,1,2,3,4\n";
  const auto shorter = read_deeplabcut_directory(dir);
  ASSERT_FALSE(shorter);
  EXPECT_EQ(shorter.error().code, core::ErrorCode::kInvalidArgument);
  EXPECT_NE(shorter.error().message.find("1 frames"), std::string::npos) << shorter.error().message;
  const fs::path empty = dir / "empty";
  fs::create_directories(empty);
  EXPECT_FALSE(is_deeplabcut_directory(empty));
  const auto none = read_deeplabcut_directory(empty);
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code, core::ErrorCode::kIo);
  EXPECT_FALSE(is_deeplabcut_directory(dir / "nowhere"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace kinema::io
