// lab/score: COCO's mask AP against hand computations from cocoeval.py's definition (greedy matching
// by score, precision made monotone, read at the 101 recall points 0:0.01:1, thresholds 0.50:0.05:0.95).
// Masks are pixel strips of chosen areas, so each IoU is a ratio of small integers away from the thresholds.
#include <gtest/gtest.h>

#include <vector>

#include "crushlab/lab/score.hpp"

using namespace crushlab;
using namespace crushlab::lab;

namespace {

constexpr int kH = 10, kW = 20;

// Pixels [from, to) in column-major order (COCO's), of a 10 x 20 image.
core::coco::Rle run(int from, int to) { return {kH, kW, {static_cast<std::uint32_t>(from), static_cast<std::uint32_t>(to - from), static_cast<std::uint32_t>(kH * kW - to)}}; }

CocoInstance truth(long id, int from, int to, bool crowd = false) { return {1, 1, run(from, to), 1.0, crowd, id}; }
CocoInstance det(long id, int from, int to, double score) { return {1, 1, run(from, to), score, false, id}; }

TEST(Lab_Score, OnePieceFoundAtIouFiveEighths) {
  // Truth 8 px, detection its first 5: IoU 0.625 -> matched at 0.50, 0.55, 0.60 only.
  const CocoScore s = coco_evaluate({truth(1, 0, 8)}, {det(1, 0, 5, 0.9)});
  EXPECT_DOUBLE_EQ(s.ap50, 1.0);
  EXPECT_NEAR(s.ap, 0.3, 1e-12);  // 3 of 10 thresholds at AP 1
  EXPECT_NEAR(s.ar, 0.3, 1e-12);
  EXPECT_DOUBLE_EQ(s.ap_at[3], 0.0);
  EXPECT_EQ(s.matched_at_50, 1);
  ASSERT_EQ(s.matches.size(), 1u);
  EXPECT_DOUBLE_EQ(s.matches[0].iou, 0.625);
}

TEST(Lab_Score, FalsePositiveRankedBetweenTwoHits) {
  // Truth A, B of 25 px; d1 (0.9) on A with IoU 23/25, d2 (0.8) on nothing, d3 (0.7) on B with 23/25.
  // Up to t = 0.90: precision 1, 1/2, 2/3 at recall 1/2, 1/2, 1 -> monotone 1, 2/3, 2/3; the 51 recall
  // points 0..0.50 read 1, the 50 above 2/3: AP_t = (51 + 50 x 2/3) / 101. At t = 0.95 nothing matches.
  const CocoScore s = coco_evaluate({truth(1, 0, 25), truth(2, 100, 125)},
                                    {det(1, 0, 23, 0.9), det(2, 60, 70, 0.8), det(3, 100, 123, 0.7)});
  const double ap_t = (51.0 + 50.0 * 2.0 / 3.0) / 101.0;
  EXPECT_NEAR(s.ap50, ap_t, 1e-12);
  EXPECT_NEAR(s.ap_at[8], ap_t, 1e-12);
  EXPECT_DOUBLE_EQ(s.ap_at[9], 0.0);
  EXPECT_NEAR(s.ap, 0.9 * ap_t, 1e-12);
  EXPECT_NEAR(s.ar, 0.9, 1e-12);
  EXPECT_DOUBLE_EQ(s.count_recall, 1.0);
  EXPECT_NEAR(s.count_precision, 2.0 / 3.0, 1e-12);
}

TEST(Lab_Score, TouchingPiecesMergedIntoOneDetection) {
  // Three touching pieces P1 (13 px), P2 (8 px), P3 (10 px). The segmenter merges P1 + P2 into D1
  // (score 0.9: IoU 13/21 with P1, 8/21 with P2) and finds P3 exactly (D2, 0.8).
  // t <= 0.60: D1 -> P1, D2 -> P3: precision 1 to recall 2/3: 67 of the 101 points read 1.
  // t >= 0.65: D1 misses, D2 hits: precision 0, 1/2 at recall 0, 1/3 -> monotone 1/2, 1/2: 34 points read 1/2.
  const CocoScore s = coco_evaluate({truth(1, 0, 13), truth(2, 13, 21), truth(3, 21, 31)}, {det(1, 0, 21, 0.9), det(2, 21, 31, 0.8)});
  EXPECT_NEAR(s.ap50, 67.0 / 101.0, 1e-12);
  EXPECT_NEAR(s.ap_at[3], 17.0 / 101.0, 1e-12);
  EXPECT_NEAR(s.ap, (3.0 * 67.0 + 7.0 * 17.0) / 1010.0, 1e-12);
  EXPECT_NEAR(s.ar, (3.0 * 2.0 / 3.0 + 7.0 / 3.0) / 10.0, 1e-12);
  EXPECT_NEAR(s.count_recall, 2.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.count_precision, 1.0);
}

TEST(Lab_Score, DetectionsOnACrowdRegionAreIgnored) {
  // A crowd region (the three touching pieces annotated as one, iscrowd 1) and a piece T: the two
  // detections inside the crowd (IoU there = intersection / detection area = 1) are neither hits nor
  // false positives; the one on T is a hit at every threshold: AP 1, and the crowd is no truth to find.
  const CocoScore s = coco_evaluate({truth(1, 0, 31, true), truth(2, 100, 120)},
                                    {det(1, 0, 21, 0.95), det(2, 21, 31, 0.9), det(3, 100, 120, 0.5)});
  EXPECT_DOUBLE_EQ(s.ap, 1.0);
  EXPECT_DOUBLE_EQ(s.ar, 1.0);
  EXPECT_EQ(s.truth_count, 1);
  EXPECT_EQ(s.detection_count, 1);
}

TEST(Lab_Score, ThresholdsAsNumpyLinspace) {
  const std::array<double, 10> t = coco_iou_thresholds();
  EXPECT_EQ(t[0], 0.5);
  EXPECT_EQ(t[9], 0.95);
  EXPECT_EQ(t[1], 1 * ((0.95 - 0.5) / 9.0) + 0.5);
}

}  // namespace

namespace {

TEST(Lab_Score, DetectionsWithoutTruthAreFalsePositivesAndNoAp) {
  // cocoeval: a category with no ground truth has no AP (-1); its detections are still unmatched.
  const CocoScore s = coco_evaluate({}, {det(1, 0, 5, 0.9), det(2, 40, 50, 0.8)});
  EXPECT_EQ(s.ap, -1.0);
  EXPECT_EQ(s.detection_count, 2);
  EXPECT_EQ(s.matched_at_50, 0);
  EXPECT_EQ(s.count_precision, 0.0);
}

}  // namespace
