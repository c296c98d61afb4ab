// PNG and raw frames: files written by an independent encoder (tests/data/images/make_pngs.py,
// Python's zlib), every colour type and depth, round trips, and located errors.
#include "kinema/io/image.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>

#include "kinema_test/paths.hpp"

#include "kinema/core/file.hpp"

namespace kinema::io {
namespace {

const std::filesystem::path kImages = kinema::test::source_dir() / "tests/data/images";

int grey(int x, int y) { return (x * 37 + y * 11) % 256; }

void expect_pattern(const core::Image8& image) {
  ASSERT_EQ(image.width, 13);
  ASSERT_EQ(image.height, 7);
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < 13; ++x) ASSERT_EQ(image.at(x, y), grey(x, y)) << x << "," << y;
}

TEST(Png, DecodesEveryColourTypeToTheStoredGrey) {
  for (const char* name :
       {"grey8.png", "rgb8.png", "grey_alpha8.png", "palette8.png", "interlaced8.png"}) {
    SCOPED_TRACE(name);
    auto image = read_png8(kImages / name);
    ASSERT_TRUE(image) << image.error().to_string();
    expect_pattern(*image);
  }
  auto bits = read_png8(kImages / "grey1.png");
  ASSERT_TRUE(bits) << bits.error().to_string();
  EXPECT_EQ(bits->at(0, 0), 0);
  EXPECT_EQ(bits->at(1, 0), 255);
  EXPECT_EQ(bits->at(1, 1), 0);
}

TEST(Png, SixteenBitFilesKeepTheirValuesOrTheirHighByte) {
  auto deep = read_png16(kImages / "grey16.png");
  ASSERT_TRUE(deep) << deep.error().to_string();
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < 13; ++x) ASSERT_EQ(deep->at(x, y), grey(x, y) * 256 + x);
  auto narrow = read_png8(kImages / "grey16.png");
  ASSERT_TRUE(narrow);
  expect_pattern(*narrow);
  auto widened = read_png16(kImages / "grey8.png");
  ASSERT_TRUE(widened);
  EXPECT_EQ(widened->at(6, 1), grey(6, 1) * 257);
}

TEST(Png, RoundTripsEightAndSixteenBitsThroughAPaddedView) {
  std::mt19937 rng(3);
  core::Image8 image(301, 17);
  for (auto& p : image.pixels) p = static_cast<std::uint8_t>(rng());
  auto bytes = encode_png(image.view(), {.compression_level = 1});
  ASSERT_TRUE(bytes);
  auto back = decode_png8(*bytes);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->pixels, image.pixels);
  // A view into the middle of a larger 16-bit frame.
  core::Image16 big(40, 30);
  for (auto& p : big.pixels) p = static_cast<std::uint16_t>(rng());
  const core::ImageView16 region{big.row(5) + 3, 20, 10, 40 * 2};
  const auto path = kinema::test::binary_dir() / "image_test_region.png";
  ASSERT_TRUE(write_png(path, region));
  auto read = read_png16(path);
  ASSERT_TRUE(read);
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 20; ++x) ASSERT_EQ(read->at(x, y), big.at(x + 3, y + 5));
}

TEST(Png, RefusesBrokenFilesWithWhereAndWhy) {
  const auto expect_error = [](const char* name, core::ErrorCode code, const char* words) {
    auto image = read_png8(kImages / name);
    ASSERT_FALSE(image) << name;
    EXPECT_EQ(image.error().code, code) << name;
    EXPECT_NE(image.error().location.file.find(name), std::string::npos);
    EXPECT_GE(image.error().location.byte_offset, 0);
    EXPECT_NE(image.error().message.find(words), std::string::npos) << image.error().message;
  };
  expect_error("truncated.png", core::ErrorCode::kParse, "malformed PNG");
  expect_error("corrupt.png", core::ErrorCode::kParse, "malformed PNG");
  expect_error("huge.png", core::ErrorCode::kOutOfRange, "larger than kinema reads");
  auto text = decode_png8("P5 not a png at all", "frame.pgm");
  ASSERT_FALSE(text);
  EXPECT_EQ(text.error().to_string(), "frame.pgm: byte 0: not a PNG file (no PNG signature)");
  auto missing = read_png8(kImages / "nope.png");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, core::ErrorCode::kIo);
  EXPECT_FALSE(encode_png(core::ImageView8{}));
}

TEST(Raw, DecodesPackedPaddedAndBigEndianFrames) {
  std::string bytes = "HDR!";
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 5; ++x) bytes += static_cast<char>(10 * y + x);
    bytes += "pad";
  }
  auto padded = decode_raw8(bytes, {.width = 5, .height = 3, .stride_bytes = 8, .header_bytes = 4});
  ASSERT_TRUE(padded) << padded.error().to_string();
  EXPECT_EQ(padded->at(4, 2), 24);
  std::string deep;
  for (int i = 0; i < 6; ++i) {
    deep += static_cast<char>(i);         // high byte (big-endian)
    deep += static_cast<char>(0x10 + i);  // low byte
  }
  auto big =
      decode_raw16(deep, {.width = 3, .height = 2, .bits_per_pixel = 16, .big_endian = true});
  ASSERT_TRUE(big);
  EXPECT_EQ(big->at(2, 1), 5 * 256 + 0x15);
  auto little = decode_raw16(deep, {.width = 3, .height = 2, .bits_per_pixel = 16});
  ASSERT_TRUE(little);
  EXPECT_EQ(little->at(2, 1), 0x15 * 256 + 5);
}

TEST(Raw, RefusesWrongSizesAndLayouts) {
  const std::string bytes(100, '\0');
  auto short_frame = decode_raw8(bytes, {.width = 20, .height = 6}, "cam1.raw");
  ASSERT_FALSE(short_frame);
  EXPECT_EQ(short_frame.error().to_string(),
            "cam1.raw: byte 100: the raw frame ends after 100 bytes; a 20×6 8-bit frame needs 120");
  auto long_frame = decode_raw8(bytes, {.width = 9, .height = 9}, "cam1.raw");
  ASSERT_FALSE(long_frame);
  EXPECT_EQ(long_frame.error().location.byte_offset, 81);
  EXPECT_FALSE(decode_raw8(bytes, {.width = 10, .height = 10, .bits_per_pixel = 12}));
  EXPECT_FALSE(decode_raw8(bytes, {.width = 10, .height = 5, .stride_bytes = 5}));
  EXPECT_FALSE(decode_raw16(bytes, {.width = 10, .height = 5}));  // an 8-bit layout read as 16-bit
  EXPECT_FALSE(decode_raw8(bytes, {.width = 0, .height = 5}));
}

}  // namespace
}  // namespace kinema::io
