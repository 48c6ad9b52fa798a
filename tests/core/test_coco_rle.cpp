// core/coco_rle: COCO's run-length encoding against hand-worked cases from the format's definition
// (column-major runs, 0s first; the compressed string of maskApi.c) and against a string the COCO
// API itself wrote (pycocotools' mask.encode, from the README of github.com/armengot/COCOtoolsFORK:
// a 50 x 70 mask): decoding it and encoding again must give the same characters.
#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

#include "crushlab/core/coco_rle.hpp"

using namespace crushlab::core;

namespace {

TEST(Core_CocoRle, HandWorkedMaskCountsStringBoxArea) {
  // h = 2, w = 3, row-major:  0 1 1 / 1 1 0  -> column-major 0,1 | 1,1 | 1,0 -> runs 1 zero, 4 ones, 1 zero.
  const std::uint8_t m[6] = {0, 1, 1, 1, 1, 0};
  const coco::Rle r = coco::encode_mask(m, 2, 3);
  EXPECT_EQ(r.counts, (std::vector<std::uint32_t>{1, 4, 1}));
  EXPECT_EQ(coco::to_string(r.counts), "141");  // each count < 16: one character, count + 48
  EXPECT_EQ(coco::area(r), 4u);
  EXPECT_EQ(coco::bbox(r), (std::array<double, 4>{0, 0, 3, 2}));  // the run crosses columns: full height
  EXPECT_EQ(coco::decode(r), std::vector<std::uint8_t>(m, m + 6));
  // 1 0 0 / 0 1 0 -> 1,0 | 0,1 | 0,0 -> counts 0 (a set first pixel), 1, 2, 1, 2; in common with r: pixel (1,1).
  const std::uint8_t n[6] = {1, 0, 0, 0, 1, 0};
  const coco::Rle q = coco::encode_mask(n, 2, 3);
  EXPECT_EQ(q.counts, (std::vector<std::uint32_t>{0, 1, 2, 1, 2}));
  EXPECT_EQ(coco::intersection(r, q), 1u);
  EXPECT_EQ(coco::intersection(q, r), 1u);
  EXPECT_EQ(coco::bbox(q), (std::array<double, 4>{0, 0, 2, 2}));
}

TEST(Core_CocoRle, StringDeltasSignAndContinuation) {
  // 40 = 8 + 1 x 32: '8'|0x20 -> 'X', then '1'. The 4th count is sent as 5 - 40 = -35: low 5 bits 29
  // with more to come -> 29|0x20 + 48 = 'm'; then -2's low bits 30, the last group, its 0x10 the sign -> 'N'.
  const std::vector<std::uint32_t> c = {0, 40, 3, 5};
  EXPECT_EQ(coco::to_string(c), "0X13mN");
  EXPECT_EQ(coco::from_string("0X13mN"), c);
  EXPECT_THROW(coco::from_string("0X1~"), std::invalid_argument);
  EXPECT_THROW(coco::from_string("0X"), std::invalid_argument);  // ends inside a count
}

TEST(Core_CocoRle, StringTheCocoApiWroteRoundTrips) {
  const std::string api =
      "0g05b08J4M2N2NA^O1`0OCO=0E090H080IO68DH;>@C>a0_O_O`0j0OWOF<:CM72I24NL43JM92FN;1ENKO72L0LO91J0MO92INO0NO122OO0M031O000NO31OO11MO40N011MO41MO2"
      "1L06OL021L06OL021L06OL021L060J040L060J040L060J040L060J040L060J040L060J040L060KO31L060KO31L06OL021L06OL021L06OL021MO41MO21MO40N100NO310O00M0310O"
      "00NO1220NO92IONO91KOMO72M0<1EO:2GN63KM34OLM73JF<;=1G_O_Ob0=AC`07EH=1IO71H090F0:1DO>1_O1b0>2N2N3L6H]O";
  const coco::Rle r{50, 70, coco::from_string(api)};
  EXPECT_TRUE(coco::covers_image(r));  // the runs sum to 50 x 70
  EXPECT_EQ(coco::to_string(r.counts), api);
  const std::vector<std::uint8_t> px = coco::decode(r);
  const coco::Rle again = coco::encode_mask(px.data(), 50, 70);
  EXPECT_EQ(again.counts, r.counts);
  EXPECT_EQ(coco::area(again), static_cast<std::uint64_t>(std::count(px.begin(), px.end(), 1)));
}

TEST(Core_CocoRle, LabelImageGivesEachInstanceAsItsOwnMask) {
  const int h = 37, w = 53, labels = 9;
  std::mt19937 rng(7);
  std::vector<std::uint16_t> img(static_cast<size_t>(h * w));
  for (auto& v : img) v = static_cast<std::uint16_t>(rng() % 4 == 0 ? 0 : 1 + rng() % labels);
  img[0] = 3;  // a set first pixel
  const std::vector<coco::Rle> rle = coco::encode_labels(img.data(), h, w, labels + 1);  // label 10 absent
  ASSERT_EQ(rle.size(), static_cast<size_t>(labels + 2));
  std::uint64_t total = 0;
  for (int k = 1; k <= labels + 1; ++k) {
    std::vector<std::uint8_t> m(img.size());
    for (size_t i = 0; i < img.size(); ++i) m[i] = img[i] == k ? 1 : 0;
    EXPECT_EQ(coco::decode(rle[k]), m) << k;
    EXPECT_EQ(rle[k].counts, coco::encode_mask(m.data(), h, w).counts) << k;
    EXPECT_EQ(coco::from_string(coco::to_string(rle[k].counts)), rle[k].counts) << k;
    EXPECT_EQ(coco::intersection(rle[k], rle[k]), coco::area(rle[k]));
    if (k > 1) {
      EXPECT_EQ(coco::intersection(rle[k], rle[k - 1]), 0u);
    }
    total += coco::area(rle[k]);
  }
  EXPECT_EQ(rle[3].counts[0], 0u);
  EXPECT_EQ(rle[labels + 1].counts, (std::vector<std::uint32_t>{static_cast<std::uint32_t>(h * w)}));
  EXPECT_EQ(total, static_cast<std::uint64_t>(std::count_if(img.begin(), img.end(), [](std::uint16_t v) { return v != 0; })));
}

}  // namespace
