// imaging/src/image_file.cpp: damaged, truncated and oversized image files are refused with the
// decoder's own message; whole files read as OpenCV reads them. Real files: OpenCV's sample photos
// (Debian opencv-doc) and scikit-image's coins.png, cut short here.
#include <gtest/gtest.h>

#include <unistd.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "crushlab/core/error.hpp"
#include "crushlab/imaging.hpp"

using namespace crushlab;
using namespace crushlab::imaging;
namespace fs = std::filesystem;

namespace {

const fs::path kJpeg = "/usr/share/doc/opencv-doc/examples/data/left01.jpg";
const fs::path kPng = "/usr/lib/python3/dist-packages/skimage/data/coins.png";

std::vector<char> bytes(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

fs::path scratch(const std::string& name, const std::vector<char>& data) {
  const fs::path dir = fs::temp_directory_path() / ("crushlab_image_file_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary).write(data.data(), static_cast<std::streamsize>(data.size()));
  return dir / name;
}

std::string refusal(const fs::path& f) {
  try {
    read_image_file(f, cv::IMREAD_UNCHANGED);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A PNG chunk with its CRC (PNG specification, sec. 5.3).
void chunk(std::vector<char>& out, const char* type, const std::vector<unsigned char>& data) {
  const auto be32 = [&](unsigned long v) {
    for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<char>((v >> s) & 0xFF));
  };
  be32(data.size());
  std::vector<unsigned char> td(type, type + 4);
  td.insert(td.end(), data.begin(), data.end());
  out.insert(out.end(), td.begin(), td.end());
  be32(crc32(0L, td.data(), static_cast<uInt>(td.size())));
}

TEST(Imaging_ImageFile, WholeFilesReadAsOpenCvReadsThem) {
  for (const fs::path& f : {kJpeg, kPng}) {
    const cv::Mat ours = read_image_file(f, cv::IMREAD_UNCHANGED), cv = cv::imread(f.string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(ours.empty());
    EXPECT_EQ(cv::norm(ours, cv, cv::NORM_INF), 0.0) << f;
  }
}

// scikit-image ships a truncated JPEG of its own (truncated.jpg), refused; and page.png, whose iCCP
// profile libpng finds odd ("invalid rendering intent"): a colour profile, not damage, so it is read.
TEST(Imaging_ImageFile, RealFilesTruncatedOrWithOddProfiles) {
  const fs::path data = kPng.parent_path();
  EXPECT_NE(refusal(data / "truncated.jpg").find("Premature end of JPEG file"), std::string::npos) << refusal(data / "truncated.jpg");
  EXPECT_EQ(refusal(data / "page.png"), "");
}

TEST(Imaging_ImageFile, TruncatedJpegIsRefusedWithLibjpegsWarning) {
  const std::vector<char> all = bytes(kJpeg);
  ASSERT_GT(all.size(), 2000u);
  // OpenCV itself decodes the half file with a grey fill: the case this reader exists for.
  const fs::path half = scratch("half.jpg", {all.begin(), all.begin() + static_cast<long>(all.size() / 2)});
  EXPECT_FALSE(cv::imread(half.string(), cv::IMREAD_UNCHANGED).empty());
  EXPECT_NE(refusal(half).find("Premature end of JPEG file"), std::string::npos) << refusal(half);
  const fs::path head = scratch("head.jpg", {all.begin(), all.begin() + 700});
  EXPECT_NE(refusal(head).find("expected a whole, undamaged JPEG"), std::string::npos) << refusal(head);
  std::vector<char> flipped = all;  // a run of entropy-coded bytes made junk mid-file
  for (size_t i = all.size() / 2; i < all.size() / 2 + 64; ++i) flipped[i] = static_cast<char>(0xFF);
  EXPECT_NE(refusal(scratch("junk.jpg", flipped)).find("libjpeg"), std::string::npos);
}

TEST(Imaging_ImageFile, TruncatedOrCorruptPngIsRefused) {
  const std::vector<char> all = bytes(kPng);
  const fs::path half = scratch("half.png", {all.begin(), all.begin() + static_cast<long>(all.size() / 2)});
  EXPECT_NE(refusal(half).find("expected a whole, undamaged PNG: libpng"), std::string::npos) << refusal(half);
  std::vector<char> bad_crc = all;
  bad_crc[40] = static_cast<char>(bad_crc[40] ^ 0x55);  // inside the first IDAT: its CRC no longer holds
  EXPECT_NE(refusal(scratch("crc.png", bad_crc)).find("libpng"), std::string::npos);
}

TEST(Imaging_ImageFile, OversizedHeaderIsRefusedBeforeDecoding) {
  std::vector<char> png = {'\x89', 'P', 'N', 'G', '\r', '\n', '\x1a', '\n'};
  const unsigned w = 100000, h = 100000;
  chunk(png, "IHDR", {static_cast<unsigned char>(w >> 24), static_cast<unsigned char>(w >> 16), static_cast<unsigned char>(w >> 8),
                      static_cast<unsigned char>(w), static_cast<unsigned char>(h >> 24), static_cast<unsigned char>(h >> 16),
                      static_cast<unsigned char>(h >> 8), static_cast<unsigned char>(h), 8, 0, 0, 0, 0});
  chunk(png, "IDAT", {0x78, 0x9C, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01});  // zlib's empty stream: the header is read up to here
  chunk(png, "IEND", {});
  const std::string why = refusal(scratch("huge.png", png));
  EXPECT_NE(why.find("100000 x 100000"), std::string::npos) << why;
  EXPECT_NE(why.find("at most 268435456 pixels"), std::string::npos) << why;
}

TEST(Imaging_ImageFile, JunkIsNoImage) {
  EXPECT_NE(refusal(scratch("junk.png", std::vector<char>(100, 'x'))).find("no image format"), std::string::npos);
  EXPECT_NE(refusal(fs::temp_directory_path() / "crushlab_no_such_image.png").find("expected an image file"), std::string::npos);
}

TEST(Imaging_Sizing, UniformImageNamesItsOwnGreyLevel) {
  const SizingResult r = size_particles(cv::Mat(100, 100, CV_8UC1, cv::Scalar(200)), {}, PlaneScale::uniform(0.1), SizingParams{});
  EXPECT_EQ(r.no_object, "the image is uniform (grey level 200 everywhere)");
  EXPECT_TRUE(r.particles.empty());
}

}  // namespace
