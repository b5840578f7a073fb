#include "scanplan/io/image_io.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <string>

namespace scanplan {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

// A fresh folder per test, removed afterwards.
class ImageIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           fmt::format("scanplan_image_io_{}_{}", info->name(), static_cast<int>(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path WriteBytes(const std::string& name, const std::string& bytes) {
    const fs::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }

  fs::path dir_;
};

// 3x2 RGB: every byte distinct, so a swapped row or channel shows.
Image TestImage(int channels) {
  Image image(3, 2, channels);
  for (size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] = static_cast<uint8_t>(10 * i);
  return image;
}

TEST_F(ImageIoTest, PngRoundTripKeepsEveryByte) {
  for (int channels : {1, 3, 4}) {
    const Image image = TestImage(channels);
    const fs::path path = dir_ / fmt::format("c{}.PNG", channels);
    ASSERT_TRUE(WriteImage(image, path).ok());
    StatusOr<Image> read = ReadImage(path);
    ASSERT_TRUE(read.ok()) << read.status().ToString();
    EXPECT_EQ(read->width, 3);
    EXPECT_EQ(read->height, 2);
    EXPECT_EQ(read->channels, channels);
    EXPECT_EQ(read->pixels, image.pixels);
    EXPECT_EQ(read->at(2, 1, 0), image.at(2, 1, 0));
  }
}

TEST_F(ImageIoTest, JpegRoundTripIsClose) {
  Image image(16, 8, 3);
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 16; ++x) {
      image.at(x, y, 0) = 200;  // flat colour: JPEG keeps it within a few levels
      image.at(x, y, 1) = 100;
      image.at(x, y, 2) = 50;
    }
  }
  const fs::path path = dir_ / "flat.jpg";
  ASSERT_TRUE(WriteImage(image, path, 90).ok());
  StatusOr<Image> read = ReadImage(path);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(read->width, 16);
  EXPECT_EQ(read->height, 8);
  EXPECT_EQ(read->channels, 3);
  for (size_t i = 0; i < read->pixels.size(); ++i) {
    EXPECT_NEAR(read->pixels[i], image.pixels[i], 4) << "byte " << i;
  }
}

TEST_F(ImageIoTest, ReadImageSizeWithoutDecoding) {
  ASSERT_TRUE(WriteImage(Image(7, 5, 3), dir_ / "a.png").ok());
  ASSERT_TRUE(WriteImage(Image(9, 4, 1), dir_ / "b.jpeg").ok());
  StatusOr<std::pair<int, int>> png = ReadImageSize(dir_ / "a.png");
  ASSERT_TRUE(png.ok()) << png.status().ToString();
  EXPECT_EQ(*png, std::make_pair(7, 5));
  StatusOr<std::pair<int, int>> jpeg = ReadImageSize(dir_ / "b.jpeg");
  ASSERT_TRUE(jpeg.ok()) << jpeg.status().ToString();
  EXPECT_EQ(*jpeg, std::make_pair(9, 4));
}

TEST_F(ImageIoTest, DecodeImageFromMemory) {
  ASSERT_TRUE(WriteImage(TestImage(3), dir_ / "m.png").ok());
  std::ifstream in(dir_ / "m.png", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  StatusOr<Image> image =
      DecodeImage(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), "memory");
  ASSERT_TRUE(image.ok()) << image.status().ToString();
  EXPECT_EQ(image->pixels, TestImage(3).pixels);

  const uint8_t junk[] = {1, 2, 3, 4, 5};
  StatusOr<Image> bad = DecodeImage(junk, sizeof(junk), "embedded texture 3");
  EXPECT_EQ(bad.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(bad.status().message(), HasSubstr("embedded texture 3: cannot decode"));
  EXPECT_EQ(DecodeImage(junk, 0, "x").status().code(), StatusCode::kDataLoss);
}

// fuzz_exif: stb_image 2.27 wrote past its Huffman table for a DHT of more
// than 256 codes (UBSan: index 257 out of bounds); refused before stb reads
// the file, whether decoded, sized, or in the middle of a real JPEG.
TEST_F(ImageIoTest, AJpegHuffmanTableOfMoreThan256CodesIsRefused) {
  // SOI, a DHT of class 0 table 0 with 10 codes of length 15 and 255 of 16, EOI.
  const std::vector<uint8_t> bytes = {0xff, 0xd8, 0xff, 0xc4, 0x00, 0x13, 0x00, 0, 0,
                                      0,    0,    0,    0,    0,    0,    0,    0, 0,
                                      0,    0,    0,    0x0a, 0xff, 0xff, 0xd9};
  const std::string dht(bytes.begin(), bytes.end());
  ASSERT_EQ(dht.size(), 25u);
  const auto* data = reinterpret_cast<const uint8_t*>(dht.data());
  StatusOr<Image> decoded = DecodeImage(data, dht.size(), "hostile.jpg");
  EXPECT_EQ(decoded.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(
      decoded.status().message(),
      HasSubstr("hostile.jpg: a JPEG Huffman table (DHT) declares 265 codes, more than 256"));
  std::ofstream(dir_ / "hostile.jpg", std::ios::binary) << dht;
  EXPECT_THAT(ReadImageSize(dir_ / "hostile.jpg").status().message(), HasSubstr("265 codes"));
  // The same table spliced into a good JPEG after its own tables.
  ASSERT_TRUE(WriteImage(TestImage(3), dir_ / "good.jpg").ok());
  std::ifstream in(dir_ / "good.jpg", std::ios::binary);
  std::string good((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_TRUE(ReadImage(dir_ / "good.jpg").ok());
  good.insert(2, dht.substr(2, 21));
  StatusOr<Image> spliced =
      DecodeImage(reinterpret_cast<const uint8_t*>(good.data()), good.size(), "spliced.jpg");
  EXPECT_THAT(spliced.status().message(), HasSubstr("265 codes"));
  // A DHT cut off by the end of the file: stb reads its counts on past the
  // end (here 10 + 255 and the end-of-image marker 0xff 0xd9 = 737) and
  // overflowed all the same.
  const std::vector<uint8_t> cut = {0xff, 0xd8, 0xff, 0xc4, 0x00, 0x13, 0x00, 0x00,
                                    0x00, 0x00, 0x00, 0x0a, 0xff, 0xff, 0xd9};
  EXPECT_THAT(DecodeImage(cut.data(), cut.size(), "cut.jpg").status().message(),
              HasSubstr("cut.jpg: a JPEG Huffman table (DHT) declares 737 codes"));
  // The same after 0xFF fill bytes before the start of the image, which stb skips.
  std::vector<uint8_t> filled(40, 0xff);
  filled.insert(filled.end(), bytes.begin() + 1, bytes.end());
  EXPECT_THAT(DecodeImage(filled.data(), filled.size(), "filled.jpg").status().message(),
              HasSubstr("filled.jpg: a JPEG Huffman table (DHT) declares 265 codes"));
}

TEST_F(ImageIoTest, MissingFileIsNotFound) {
  const fs::path path = dir_ / "nope.png";
  for (const Status& status : {ReadImage(path).status(), ReadImageSize(path).status()}) {
    EXPECT_EQ(status.code(), StatusCode::kNotFound);
    EXPECT_THAT(status.message(), HasSubstr("nope.png: no such file"));
  }
}

TEST_F(ImageIoTest, FolderIsInvalidArgument) {
  fs::create_directory(dir_ / "folder.png");
  StatusOr<Image> image = ReadImage(dir_ / "folder.png");
  EXPECT_EQ(image.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(image.status().message(), HasSubstr("folder.png: is a folder"));
}

TEST_F(ImageIoTest, CorruptJpegIsDataLoss) {
  // A JPEG start-of-image marker, then garbage.
  const fs::path path = WriteBytes("corrupt.jpg", std::string("\xFF\xD8\xFF\xE0garbage", 11));
  StatusOr<Image> image = ReadImage(path);
  EXPECT_EQ(image.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(image.status().message(), HasSubstr("corrupt.jpg: cannot decode image"));
  EXPECT_EQ(ReadImageSize(path).status().code(), StatusCode::kDataLoss);

  // A real JPEG cut in half: the header parses, the pixels do not.
  ASSERT_TRUE(WriteImage(Image(64, 64, 3, 128), dir_ / "whole.jpg").ok());
  std::ifstream in(dir_ / "whole.jpg", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const fs::path half = WriteBytes("half.jpg", bytes.substr(0, 200));
  StatusOr<Image> cut = ReadImage(half);
  EXPECT_EQ(cut.status().code(), StatusCode::kDataLoss);
  EXPECT_THAT(cut.status().message(), HasSubstr("half.jpg"));
}

TEST_F(ImageIoTest, TiffIsNotDecoded) {
  const fs::path path = WriteBytes("scan.tif", "II*\0");
  StatusOr<Image> image = ReadImage(path);
  EXPECT_EQ(image.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(image.status().message(), HasSubstr("scan.tif: TIFF"));
}

TEST_F(ImageIoTest, WriteRejectsBadInput) {
  Status ext = WriteImage(TestImage(3), dir_ / "out.bmp");
  EXPECT_EQ(ext.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(ext.message(), HasSubstr("out.bmp: unknown image extension '.bmp'"));

  Status quality = WriteImage(TestImage(3), dir_ / "out.jpg", 0);
  EXPECT_EQ(quality.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(quality.message(), HasSubstr("jpeg_quality = 0"));

  Status empty = WriteImage(Image(), dir_ / "out.png");
  EXPECT_EQ(empty.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(empty.message(), HasSubstr("out.png: cannot write a 0x0x0 image"));

  Status folder = WriteImage(TestImage(3), dir_ / "missing" / "out.png");
  EXPECT_EQ(folder.code(), StatusCode::kNotFound);
  EXPECT_THAT(folder.message(), HasSubstr("does not exist"));
}

TEST_F(ImageIoTest, ListImageFilesFiltersAndSorts) {
  for (const char* name : {"b.png", "a.JPG", "c.txt", "d.TIFF", "e.jpeg", "f.tif", "noext"}) {
    WriteBytes(name, "x");
  }
  fs::create_directory(dir_ / "g.jpg");  // a folder, not an image
  StatusOr<std::vector<fs::path>> files = ListImageFiles(dir_);
  ASSERT_TRUE(files.ok()) << files.status().ToString();
  std::vector<std::string> names;
  for (const fs::path& file : *files) names.push_back(file.filename().string());
  EXPECT_THAT(names, ElementsAre("a.JPG", "b.png", "d.TIFF", "e.jpeg", "f.tif"));
  EXPECT_EQ((*files)[0], dir_ / "a.JPG");
}

TEST_F(ImageIoTest, ListImageFilesErrors) {
  StatusOr<std::vector<fs::path>> missing = ListImageFiles(dir_ / "none");
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(missing.status().message(), HasSubstr("none: no such folder"));
  const fs::path file = WriteBytes("file.jpg", "x");
  StatusOr<std::vector<fs::path>> not_dir = ListImageFiles(file);
  EXPECT_EQ(not_dir.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(not_dir.status().message(), HasSubstr("file.jpg: is not a folder"));
  fs::create_directory(dir_ / "empty");
  StatusOr<std::vector<fs::path>> empty = ListImageFiles(dir_ / "empty");
  ASSERT_TRUE(empty.ok());
  EXPECT_TRUE(empty->empty());
}

TEST(ImageIoRealDataTest, BrightonPhotos) {
  const fs::path dir = fs::path(SCANPLAN_SHARED_DATA_DIR) / "drone/brighton_beach/images";
  if (!fs::is_directory(dir)) GTEST_FAIL() << "real data not found: " << dir;
  StatusOr<std::vector<fs::path>> files = ListImageFiles(dir);
  ASSERT_TRUE(files.ok()) << files.status().ToString();
  ASSERT_EQ(files->size(), 18u);
  EXPECT_EQ(files->front().filename(), "DJI_0018.JPG");
  EXPECT_EQ(files->back().filename(), "DJI_0035.JPG");
  StatusOr<std::pair<int, int>> size = ReadImageSize(files->front());
  ASSERT_TRUE(size.ok()) << size.status().ToString();
  EXPECT_EQ(*size, std::make_pair(4000, 2250));
}

}  // namespace
}  // namespace scanplan
