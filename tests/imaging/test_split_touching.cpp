// Touching objects (imaging/src/split_touching.cpp, and the holes between them) on shapes whose answer
// is known from geometry: two discs whose waist is known in closed form (the pass of the distance map
// between them is the waist's half-width), chains and rings of touching discs.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "crushlab/core/error.hpp"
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
  // r = 30 px, centres 36 px apart: waist half-width 24 px, pass/peak = 0.8 > 0.65: one lobed piece.
  const cv::Mat img = two_discs(30, 36);
  EXPECT_EQ(count(img, splitting("dynamic")), 2u);  // the markers alone cut it at the waist: each dome
  SizingParams deep = splitting("dynamic");         // rises 30 - 24 = 6 px above the pass
  deep.split_dynamic_px = 4.5;
  EXPECT_EQ(count(img, deep), 2u);
  deep.split_dynamic_px = 7.5;  // more than the domes' dynamic (about 6 px on the pixel grid): one piece
  EXPECT_EQ(count(img, deep), 1u);
  EXPECT_EQ(count(img, splitting("merge")), 1u);
  SizingParams strict = splitting("merge");
  strict.split_merge_ratio = 0.85;  // a stricter rule than the waist: cut again
  EXPECT_EQ(count(img, strict), 2u);
}

TEST(Imaging_SplitTouching, NarrowWaistIsCutIntoTwoDiscsOfTheirOwnSize) {
  // r = 30 px, centres 54 px apart: waist half-width 13 px, pass/peak = 0.44 < 0.65: two pieces.
  const cv::Mat img = two_discs(30, 54);
  const SizingResult r = size_particles(img, {}, PlaneScale::uniform(0.1), splitting("merge"));
  ASSERT_EQ(r.particles.size(), 2u);
  const double half_union_px2 = cv::countNonZero(img) / 2.0;  // the cut is the mirror line
  for (const auto& q : r.particles) EXPECT_NEAR(q.area_mm2 / 0.01, half_union_px2, 0.02 * half_union_px2);
}

TEST(Imaging_SplitTouching, PiecesOfTwoShadesAreKeptApartAtTheirWaist) {
  // The wide-waisted peanut of the test above (pass/peak 0.8: merged as one lobed piece), but its halves
  // in two shades, 150 and 210 DN, meeting on the mirror line through the waist: two pieces pressed
  // together, one lit more than the other. With textured faces (noise, sigma 8 DN) the 60 DN step is
  // far above the blob's median gradient: split_edge_ratio keeps them apart; one shade stays one piece.
  cv::Mat two = cv::Mat::zeros(160, 196, CV_8UC1), one = two.clone();
  cv::circle(one, cv::Point(80, 80), 30, cv::Scalar(180), cv::FILLED);
  cv::circle(one, cv::Point(116, 80), 30, cv::Scalar(180), cv::FILLED);
  two.setTo(150, one > 0);
  two(cv::Rect(98, 0, 98, 160)).setTo(210, one(cv::Rect(98, 0, 98, 160)) > 0);
  cv::Mat noise(two.size(), CV_16SC1);
  cv::RNG rng(5);
  rng.fill(noise, cv::RNG::NORMAL, 0, 8);
  for (cv::Mat* img : {&two, &one}) {
    const cv::Mat m = *img > 0;
    cv::Mat t;
    img->convertTo(t, CV_16S);
    t += noise;
    t.convertTo(*img, CV_8U);
    img->setTo(0, ~m);
  }
  SizingParams p = splitting("merge");
  p.split_edge_ratio = 0.0;
  EXPECT_EQ(count(two, p), 1u);  // without the edge rule: one, as the shape alone says
  p.split_edge_ratio = 1.5;
  EXPECT_EQ(count(two, p), 2u);
  EXPECT_EQ(count(one, p), 1u);
  p.split_edge_ratio = 12.0;  // the step is about 60 / 2 = 30 DN/px on the line against a median near 4
  EXPECT_EQ(count(two, p), 1u);
}

TEST(Imaging_SplitTouching, ChainOfTouchingDiscsIsCountedOneByOne) {
  // Six discs of radius 15 px, 27 px apart: waists 6.5 px half-wide (pass/peak 0.44).
  cv::Mat img = cv::Mat::zeros(80, 240, CV_8UC1);
  for (int i = 0; i < 6; ++i) cv::circle(img, cv::Point(40 + 27 * i, 40), 15, cv::Scalar(255), cv::FILLED);
  EXPECT_EQ(count(img, splitting("merge")), 6u);
  SizingParams always = splitting("merge");
  always.split_merge_ratio = 0.4;  // merging every pass wider than 0.4 of a disc: one chain
  EXPECT_EQ(count(img, always), 1u);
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
  SizingParams local = p;  // the local threshold: holes compared with Otsu's level
  local.threshold = "adaptive";
  local.adaptive_block_px = 101;
  EXPECT_EQ(size_particles(img, {}, PlaneScale::uniform(0.1), local).labels.at<int>(120, 120), 0);
  p.fill_holes = "all";
  const SizingResult filled = size_particles(img, {}, PlaneScale::uniform(0.1), p);
  EXPECT_GT(filled.labels.at<int>(120, 120), 0);
  p.fill_holes = "none";
  EXPECT_EQ(size_particles(img, {}, PlaneScale::uniform(0.1), p).labels.at<int>(120, 168), 0);
}

TEST(Imaging_SplitTouching, DarkSeamSeparatesPiecesPressedEdgeToEdge) {
  // Two bright squares side by side with a 1 px seam darker than their faces but above Otsu's level:
  // the mask is one rectangle without a waist, which no distance-map split cuts; the black top-hat
  // (seam_radius_px 2: valleys narrower than 5 px) finds the seam 200 - 140 = 60 DN deep.
  cv::Mat img = cv::Mat::zeros(120, 200, CV_8UC1);
  img(cv::Rect(40, 30, 121, 60)).setTo(200);
  img(cv::Rect(100, 30, 1, 60)).setTo(140);
  SizingParams p = splitting("merge");
  EXPECT_EQ(count(img, p), 1u);
  p.seam_radius_px = 2;
  p.seam_depth_dn = 30.0;
  const SizingResult r = size_particles(img, {}, PlaneScale::uniform(0.1), p);
  ASSERT_EQ(r.particles.size(), 2u);
  for (const auto& q : r.particles) EXPECT_NEAR(q.area_px, 60.0 * 60.0, 2.0 * 60.0);  // each square, less its seam
  p.seam_depth_dn = 80.0;  // deeper than the seam: no cut
  EXPECT_EQ(count(img, p), 1u);
}

// seam_radius_px and seam_depth_dn auto (the defaults): seams are cut only in a packed scene (the objects
// fill the image border), as deep as half the objects' contrast over their gaps. Two rows touching the
// border, each a bright pair (220 DN, pressed together along a 1 px seam) and a dim pair (160 DN, a
// 2 px gap of ground between them), on a ground of 20 DN: Otsu's classes are the ground and the objects
// (mean ~190), so the depth is ~85 DN. A seam of 120 DN (100 deep) is cut: 8 objects; one of 150 (70
// deep) is not: 6. Framed by 10 px of ground, the same pieces are not a packed scene: no cut.
TEST(Imaging_SplitTouching, SeamsAreCutByDefaultWhereTheObjectsFillTheBorderAtHalfTheirContrast) {
  auto scene = [](int seam_dn, int margin_px) {
    cv::Mat img(100 + 2 * margin_px, 210 + 2 * margin_px, CV_8UC1, cv::Scalar(20));
    for (int y0 : {0, 51}) {
      const cv::Rect bright(margin_px, margin_px + y0, 99, 49), dim(margin_px + 111, margin_px + y0, 99, 49);
      img(bright).setTo(220);
      img(cv::Rect(bright.x + 49, bright.y, 1, 49)).setTo(seam_dn);
      img(dim).setTo(160);
      img(cv::Rect(dim.x + 48, dim.y, 2, 49)).setTo(20);
    }
    return img;
  };
  SizingParams p = splitting("merge");
  p.polarity = "bright";  // auto reads a border this full (94-98 %) as a bright ground
  ASSERT_EQ(p.seam_radius_px, SizingParams::kSeamAuto);
  ASSERT_EQ(p.seam_depth_dn, SizingParams::kSeamAuto);
  const SizingResult cut = size_particles(scene(120, 0), {}, PlaneScale::uniform(0.1), p);
  EXPECT_EQ(cut.particles.size(), 8u) << cut.seams;
  EXPECT_EQ(cut.seams.rfind("cut: the objects fill the border", 0), 0u) << cut.seams;
  // The depth as the rule gives it, from Otsu's classes computed here.
  cv::Mat objects;
  const cv::Mat packed = scene(120, 0);
  cv::threshold(packed, objects, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  const double half = 0.5 * (cv::mean(packed, objects)[0] - cv::mean(packed, ~objects)[0]);
  EXPECT_NE(cut.seams.find(fmt::format("depth {:.0f} DN, half", half)), std::string::npos) << cut.seams << " against " << half;
  EXPECT_EQ(count(scene(150, 0), p), 6u);  // 70 DN deep: shallower than half the contrast
  SizingParams off = p;
  off.seam_radius_px = 0;
  EXPECT_EQ(count(scene(120, 0), off), 6u);
  const SizingResult framed = size_particles(scene(120, 10), {}, PlaneScale::uniform(0.1), p);
  EXPECT_EQ(framed.particles.size(), 6u) << framed.seams;
  EXPECT_EQ(framed.seams.rfind("none: 0 % of the border band", 0), 0u) << framed.seams;
  SizingParams given = p;  // a radius given cuts in any scene, at the depth given
  given.seam_radius_px = 2;
  given.seam_depth_dn = 90.0;
  EXPECT_EQ(count(scene(120, 10), given), 8u);
}

// A real photo of touching stones (scikit-image's gravel.png, Debian python3-skimage) against the
// manual count shipped with the tests (tests/imaging/gravel_count/README.md): the number of objects
// within 10 % of the counters' mean, per 128 px tile within 12 % rms, and no object larger than three
// stones of the mean area per counted stone.
TEST(Imaging_Gravel, CountAgreesWithTheManualCount) {
  const std::filesystem::path photo = "/usr/lib/python3/dist-packages/skimage/data/gravel.png";
  const std::filesystem::path counts = std::filesystem::path(CRUSHLAB_TESTS_DIR) / "imaging/gravel_count";
  std::map<std::pair<int, int>, double> manual;
  int counters = 0;
  for (const auto& e : std::filesystem::directory_iterator(counts)) {
    if (e.path().filename().string().rfind("counter_", 0) != 0) continue;
    std::ifstream in(e.path());
    std::string line;
    std::getline(in, line);
    ASSERT_EQ(line, "tile_row,tile_col,stones,uncertain") << e.path();
    int r = 0, c = 0, stones = 0, unsure = 0;
    char comma = 0;
    int rows = 0;
    while (in >> r >> comma >> c >> comma >> stones >> comma >> unsure) {
      manual[{r, c}] += stones;
      ++rows;
    }
    ASSERT_TRUE(in.eof()) << e.path() << ": a line after row " << rows << " is not tile_row,tile_col,stones,uncertain";
    ASSERT_EQ(rows, 16) << e.path();
    ++counters;
  }
  ASSERT_GE(counters, 2);
  ASSERT_EQ(manual.size(), 16u);
  double total = 0.0;
  for (auto& [tile, n] : manual) total += (n /= counters);
  const cv::Mat img = cv::imread(photo.string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(img.empty()) << photo;
  const SizingResult r = size_particles(img, {}, PlaneScale::uniform(0.1), load_sizing_params(std::string(CRUSHLAB_ASSETS_DIR) + "/imaging/gravel.yaml"));
  std::map<std::pair<int, int>, double> found;
  double largest_px = 0.0;
  for (const auto& q : r.particles) {
    found[{static_cast<int>(q.centroid_px.y) / 128, static_cast<int>(q.centroid_px.x) / 128}] += 1.0;
    largest_px = std::max(largest_px, q.area_px);
  }
  double sq = 0.0;
  for (const auto& [tile, n] : manual) sq += std::pow((found[tile] - n) / n, 2);
  const double rms = std::sqrt(sq / 16.0), per_stone_px = img.total() / total;
  std::printf("[gravel] %zu objects, manual %.0f (%+.1f %%); tiles %.1f %% rms; largest %.0f px = %.2f stones of %.0f px\n", r.particles.size(), total,
              100.0 * (r.particles.size() - total) / total, 100.0 * rms, largest_px, largest_px / per_stone_px, per_stone_px);
  EXPECT_NEAR(static_cast<double>(r.particles.size()), total, 0.10 * total);
  EXPECT_LT(rms, 0.12);
  EXPECT_LT(largest_px, 3.0 * per_stone_px);
  // With no settings file (the shipped defaults, as `crushlab size` reads them): the packed scene's seam
  // cut (seam_radius_px auto) brings the count within 15 % of the manual count.
  const SizingResult d = size_particles(img, {}, PlaneScale::uniform(0.1), load_sizing_params(std::string(CRUSHLAB_ASSETS_DIR) + "/imaging/sizing.yaml"));
  std::printf("[gravel] defaults: %zu objects (%+.1f %%); seams %s\n", d.particles.size(), 100.0 * (d.particles.size() - total) / total, d.seams.c_str());
  EXPECT_NEAR(static_cast<double>(d.particles.size()), total, 0.15 * total) << d.seams;
}

TEST(Imaging_SplitTouching, OutOfRangeSplitAndSeamSettingsAreRefusedWithTheirLine) {
  const auto f = std::filesystem::temp_directory_path() / ("crushlab_split_" + std::to_string(::getpid()) + ".yaml");
  for (const auto& [key, value] : std::vector<std::pair<std::string, std::string>>{{"split_method", "watershed"},
                                                                                   {"split_merge_ratio", "0"},
                                                                                   {"split_merge_ratio", "1.5"},
                                                                                   {"split_dynamic_px", "0"},
                                                                                   {"split_edge_ratio", "-1"},
                                                                                   {"fill_holes", "some"},
                                                                                   {"seam_radius_px", "-1"},
                                                                                   {"seam_radius_px", "automatic"},
                                                                                   {"seam_depth_dn", "autox"},
                                                                                   {"seam_depth_dn", "0"},
                                                                                   {"seam_depth_dn", "300"},
                                                                                   {"min_area_px", "200000000"}}) {
    std::ofstream(f) << "%YAML:1.0\n---\nthreshold: otsu\n" << key << ": " << value << "\n";
    try {
      load_sizing_params(f);
      ADD_FAILURE() << key << ": " << value << " was taken";
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), key) << e.what();
      EXPECT_EQ(e.line(), 4) << e.what();
    }
  }
  std::filesystem::remove(f);
}
