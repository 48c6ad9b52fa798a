// Touching objects (imaging/src/split_touching.cpp, and the holes between them) on shapes whose answer
// is known from geometry: two discs whose waist is known in closed form (the pass of the distance map
// between them is the waist's half-width), chains and rings of touching discs.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "crushlab/imaging.hpp"

using namespace crushlab;
using namespace crushlab::imaging;

namespace {

SizingParams splitting(const std::string& method) {
  SizingParams p;
  p.open_radius_px = 0;
  p.split_touching = true;
  p.split_method = method;
  return p;
}

size_t count(const cv::Mat& img, const SizingParams& p) { return size_particles(img, {}, PlaneScale::uniform(0.1), p).particles.size(); }

// Two discs of radius r, centres `gap` apart: the waist's half-width is sqrt(r^2 - (gap/2)^2).
cv::Mat two_discs(int r, int gap) {
  cv::Mat img = cv::Mat::zeros(160, 100 + gap + 2 * r, CV_8UC1);
  cv::circle(img, cv::Point(50 + r, 80), r, cv::Scalar(255), cv::FILLED);
  cv::circle(img, cv::Point(50 + r + gap, 80), r, cv::Scalar(255), cv::FILLED);
  return img;
}

}  // namespace

TEST(Imaging_SplitTouching, WideWaistedPeanutStaysOnePiece) {
  // r = 30 px, centres 36 px apart: waist half-width 24 px, pass/peak = 0.8 > 0.7: one lobed piece.
  const cv::Mat img = two_discs(30, 36);
  EXPECT_GE(count(img, splitting("dynamic")), 2u);  // the markers alone cut it at the waist (or more)
  EXPECT_EQ(count(img, splitting("merge")), 1u);
  SizingParams strict = splitting("merge");
  strict.split_merge_ratio = 0.85;  // a stricter rule than the waist: cut again
  EXPECT_EQ(count(img, strict), 2u);
}

TEST(Imaging_SplitTouching, NarrowWaistIsCutIntoTwoDiscsOfTheirOwnSize) {
  // r = 30 px, centres 54 px apart: waist half-width 13 px, pass/peak = 0.44 < 0.7: two pieces.
  const cv::Mat img = two_discs(30, 54);
  const SizingResult r = size_particles(img, {}, PlaneScale::uniform(0.1), splitting("merge"));
  ASSERT_EQ(r.particles.size(), 2u);
  const double half_union_px2 = cv::countNonZero(img) / 2.0;  // the cut is the mirror line
  for (const auto& q : r.particles) EXPECT_NEAR(q.area_mm2 / 0.01, half_union_px2, 0.02 * half_union_px2);
}

TEST(Imaging_SplitTouching, ChainOfTouchingDiscsIsCountedOneByOne) {
  // Six discs of radius 15 px, 27 px apart: waists 6.5 px half-wide (pass/peak 0.44).
  cv::Mat img = cv::Mat::zeros(80, 240, CV_8UC1);
  for (int i = 0; i < 6; ++i) cv::circle(img, cv::Point(40 + 27 * i, 40), 15, cv::Scalar(255), cv::FILLED);
  EXPECT_EQ(count(img, splitting("merge")), 6u);
  SizingParams never = splitting("merge");
  never.split_merge_ratio = 0.4;  // merging everything whose pass is wider than 0.4 of a disc: one chain
  EXPECT_EQ(count(img, never), 1u);
}

TEST(Imaging_SplitTouching, IsDeterministicAcrossThreadCounts) {
  cv::Mat img = cv::Mat::zeros(300, 300, CV_8UC1);
  cv::RNG rng(7);
  for (int i = 0; i < 60; ++i)
    cv::circle(img, cv::Point(rng.uniform(20, 280), rng.uniform(20, 280)), rng.uniform(6, 22), cv::Scalar(255), cv::FILLED);
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const SizingResult one = size_particles(img, {}, PlaneScale::uniform(0.1), splitting("merge"));
  cv::setNumThreads(4);
  const SizingResult four = size_particles(img, {}, PlaneScale::uniform(0.1), splitting("merge"));
  cv::setNumThreads(threads);
  EXPECT_GT(one.particles.size(), 10u);
  EXPECT_EQ(cv::norm(one.labels, four.labels, cv::NORM_INF), 0.0);
}

TEST(Imaging_SplitTouching, GapRingedByTouchingPiecesStaysBackground) {
  // Eight discs of radius 20 px on a ring, touching their neighbours all round: the background inside
  // is a hole of the mask. fill_holes auto keeps it open (its level is the background's); all fills it
  // and the pieces become one ring-shaped blob that no distance-map split separates as well.
  cv::Mat img = cv::Mat::zeros(240, 240, CV_8UC1);
  for (int i = 0; i < 8; ++i) {
    const double a = i * M_PI / 4;
    cv::circle(img, cv::Point(120 + static_cast<int>(std::lround(48 * std::cos(a))), 120 + static_cast<int>(std::lround(48 * std::sin(a)))), 20,
               cv::Scalar(200), cv::FILLED);
  }
  cv::circle(img, cv::Point(120 + 48, 120), 3, cv::Scalar(90), cv::FILLED);  // a shaded speck on a piece: under Otsu, over half of it
  SizingParams p = splitting("merge");
  const SizingResult kept = size_particles(img, {}, PlaneScale::uniform(0.1), p);
  EXPECT_EQ(kept.particles.size(), 8u);
  EXPECT_EQ(kept.labels.at<int>(120, 120), 0);   // the gap
  EXPECT_GT(kept.labels.at<int>(120, 168), 0);   // the speck: filled
  p.fill_holes = "all";
  const SizingResult filled = size_particles(img, {}, PlaneScale::uniform(0.1), p);
  EXPECT_GT(filled.labels.at<int>(120, 120), 0);
  p.fill_holes = "none";
  EXPECT_EQ(size_particles(img, {}, PlaneScale::uniform(0.1), p).labels.at<int>(120, 168), 0);
}
