#pragma once
// An annotations.coco.json checked against the masks it was written from, with its own decoder
// written from the COCO format's definition (cocodataset.org "Data format"; the COCO API's
// maskApi.c rleFrString): independent of crushlab's encoder (core/coco_rle.cpp).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace e2e {

// The compressed counts: 6-bit groups (char - 48), 0x20 = more, 0x10 of the last = negative;
// from the third count on each is the delta to the count two before.
inline std::vector<long> coco_counts(const std::string& s) {
  std::vector<long> cnts;
  for (size_t p = 0; p < s.size();) {
    long x = 0;
    int k = 0;
    for (bool more = true; more; ++k) {
      const long c = s.at(p++) - 48;
      x |= (c & 0x1f) << (5 * k);
      more = (c & 0x20) != 0;
      if (!more && (c & 0x10)) x |= -1L << (5 * (k + 1));
    }
    if (cnts.size() > 2) x += cnts[cnts.size() - 2];
    cnts.push_back(x);
  }
  return cnts;
}

// Each annotation's RLE decoded (column-major, 0s first) equals its fragment's pixels in the
// image's crushlab_mask exactly; area and bbox agree; every fragment in a mask has its annotation.
// Returns the number of annotations.
inline size_t check_coco(const std::filesystem::path& dir) {
  const auto j = nlohmann::json::parse(std::ifstream(dir / "annotations.coco.json"));
  EXPECT_EQ(j["categories"].size(), 1u);
  std::map<int, cv::Mat> masks;
  std::map<int, std::map<int, int>> seen;  // image -> fragment id -> annotations
  for (const auto& im : j["images"]) {
    const cv::Mat m = cv::imread((dir / im["crushlab_mask"].get<std::string>()).string(), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(m.type(), CV_16UC1);
    EXPECT_EQ(m.cols, im["width"].get<int>());
    EXPECT_EQ(m.rows, im["height"].get<int>());
    EXPECT_TRUE(std::filesystem::exists(dir / im["file_name"].get<std::string>()));
    masks[im["id"].get<int>()] = m;
  }
  for (const auto& a : j["annotations"]) {
    const cv::Mat& m = masks.at(a["image_id"].get<int>());
    const int id = a["crushlab_id"].get<int>();
    EXPECT_EQ(a["iscrowd"], 0);
    EXPECT_EQ(a["segmentation"]["size"], nlohmann::json({m.rows, m.cols}));
    const std::vector<long> cnts = coco_counts(a["segmentation"]["counts"].get<std::string>());
    cv::Mat decoded(m.rows, m.cols, CV_8UC1, cv::Scalar(0));
    long at = 0, set = 0;
    for (size_t r = 0; r < cnts.size(); ++r) {
      EXPECT_GE(cnts[r], 0);
      for (long i = at; r % 2 == 1 && i < at + cnts[r]; ++i) decoded.at<unsigned char>(static_cast<int>(i % m.rows), static_cast<int>(i / m.rows)) = 1;
      at += cnts[r];
      if (r % 2 == 1) set += cnts[r];
    }
    EXPECT_EQ(at, static_cast<long>(m.total()));
    EXPECT_EQ(cv::countNonZero(decoded != cv::Mat(m == id) / 255), 0) << "annotation " << a["id"] << " differs from its mask";
    EXPECT_EQ(a["area"].get<long>(), set);
    const cv::Rect box = cv::boundingRect(m == id);
    EXPECT_EQ(a["bbox"], nlohmann::json({box.x, box.y, box.width, box.height}));
    EXPECT_GT(a["sieve_size_mm"].get<double>(), 0.0);
    ++seen[a["image_id"].get<int>()][id];
  }
  for (const auto& [image, m] : masks)
    for (int y = 0; y < m.rows; ++y)
      for (int x = 0; x < m.cols; ++x)
        if (const int id = m.at<std::uint16_t>(y, x); id > 0) {
          EXPECT_EQ(seen[image][id], 1) << "fragment " << id << " of image " << image;
        }
  return j["annotations"].size();
}

}  // namespace e2e
