// The loop's measured resolution floors (loop/src/loop_elements.cpp) on hand-made shots with closed
// forms: floor^2 = mean over a group's numbers of (d^2 - sem_d^2), d the mean per-seed difference
// between the two resolutions; numbers zero in every shot at both resolutions carry no floor and do
// not dilute their group's.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "loop_stats.hpp"

using namespace crushlab::loop;
using namespace crushlab::loop::stats;

namespace {

Shot shot(std::vector<double> psd, double crushing_ratio = 0.0) {
  Shot s;
  s.psd = std::move(psd);
  s.crushing_ratio = crushing_ratio;
  return s;
}

Elem psd_class(int cls) {
  Elem e;
  e.group = kPsd, e.cls = e.cls_last = cls;
  return e;
}

TEST(Loop_ResolutionFloors, EmptyClassesCarryNoFloorAndDoNotDiluteTheGroup) {
  // Class 0 differs by exactly 0.03 in every seed; class 1 is empty in every shot at both resolutions.
  const std::vector<std::vector<Shot>> a{{shot({0.53, 0.0, 0.47}), shot({0.63, 0.0, 0.37}), shot({0.43, 0.0, 0.57})}};
  const std::vector<std::vector<Shot>> b{{shot({0.50, 0.0, 0.50}), shot({0.60, 0.0, 0.40}), shot({0.40, 0.0, 0.60})}};
  std::vector<CondElems> elems{{{psd_class(0), psd_class(1), psd_class(2)}, 3}};
  EXPECT_EQ(mark_resolution_free(elems, a, b), 1);
  EXPECT_FALSE(elems[0].elems[0].resolution_free);
  EXPECT_TRUE(elems[0].elems[1].resolution_free);
  std::array<int, kGroups> n{};
  const auto floors = resolution_discrepancy(elems, a, b, n);
  EXPECT_EQ(n[kPsd], 2);
  EXPECT_NEAR(floors[kPsd], 0.03, 1e-12);  // both counted classes differ by 0.03 (not 0.03 sqrt(2/3) over all three)
  // Not marked, the empty class would count as a zero difference.
  elems[0].elems[1].resolution_free = false;
  EXPECT_NEAR(resolution_discrepancy(elems, a, b, n)[kPsd], 0.03 * std::sqrt(2.0 / 3.0), 1e-12);
}

TEST(Loop_ResolutionFloors, NoiseOfTheDifferenceIsSubtracted) {
  // Per-seed differences 0.01, 0.03, 0.05: mean 0.03, sd 0.02, sem^2 = 0.0004 / 3.
  const std::vector<std::vector<Shot>> a{{shot({0.51, 0.49}), shot({0.53, 0.47}), shot({0.55, 0.45})}};
  const std::vector<std::vector<Shot>> b{{shot({0.50, 0.50}), shot({0.50, 0.50}), shot({0.50, 0.50})}};
  std::vector<CondElems> elems{{{psd_class(0)}, 1}};
  EXPECT_EQ(mark_resolution_free(elems, a, b), 0);
  std::array<int, kGroups> n{};
  EXPECT_NEAR(resolution_discrepancy(elems, a, b, n)[kPsd], std::sqrt(0.0009 - 0.0004 / 3.0), 1e-12);
  // All noise, no mean difference: no floor (clipped at zero).
  const std::vector<std::vector<Shot>> c{{shot({0.49, 0.51}), shot({0.50, 0.50}), shot({0.51, 0.49})}};
  EXPECT_DOUBLE_EQ(resolution_discrepancy(elems, c, b, n)[kPsd], 0.0);
}

TEST(Loop_ResolutionFloors, ZeroAtOneResolutionOnlyCountsAndRelativeGroupsScaleByTheData) {
  // A class empty at the reference but not at the mode's resolution is a discrepancy, not empty.
  const std::vector<std::vector<Shot>> a{{shot({0.02, 0.98}, 4.4), shot({0.02, 0.98}, 4.4)}};
  const std::vector<std::vector<Shot>> b{{shot({0.0, 1.0}, 4.0), shot({0.0, 1.0}, 4.0)}};
  Elem ratio;
  ratio.group = kCrushingRatio, ratio.data_mean = 5.0;
  std::vector<CondElems> elems{{{psd_class(0), ratio}, 2}};
  EXPECT_EQ(mark_resolution_free(elems, a, b), 0);
  std::array<int, kGroups> n{};
  const auto floors = resolution_discrepancy(elems, a, b, n);
  EXPECT_NEAR(floors[kPsd], 0.02, 1e-12);
  EXPECT_NEAR(floors[kCrushingRatio], 0.4 / 5.0, 1e-12);  // relative to the measured value
}

}  // namespace

// The held-out units (stats::held_out_units): a condition's numbers from the same shots together, each
// SHPB strength (a specimen of its own) alone; an SHPB-only condition has no shared unit.
TEST(Loop_HeldOut, EachShpbTestIsAUnitAndTheRestOne) {
  using namespace crushlab::loop::stats;
  CondElems rock;
  for (int g : {kUcs, kYoung, kDynamic, kPoisson, kDynamic}) rock.elems.push_back(Elem{g});
  EXPECT_EQ(held_out_units(rock), (std::vector<std::vector<size_t>>{{0, 1, 3}, {2}, {4}}));
  CondElems shpb, impact;
  for (int i = 0; i < 3; ++i) shpb.elems.push_back(Elem{kDynamic}), impact.elems.push_back(Elem{i == 0 ? kPsd : kPieces});
  EXPECT_EQ(held_out_units(shpb), (std::vector<std::vector<size_t>>{{0}, {1}, {2}}));
  EXPECT_EQ(held_out_units(impact), (std::vector<std::vector<size_t>>{{0, 1, 2}}));
}

// The resolution correction (modes.*.resolution_correction): per number, the paired mean of the
// reference's shots minus the mode's, and its standard error; none for a number empty at both
// resolutions or not informative.
TEST(Loop_ResolutionFloors, CorrectionIsThePairedMeanDifferenceWithItsStandardError) {
  // Class 0: per-seed differences (reference - mode) -0.01, -0.03, -0.05: mean -0.03, sd 0.02.
  const std::vector<std::vector<Shot>> a{{shot({0.51, 0.0, 0.49}, 4.0), shot({0.53, 0.0, 0.47}, 4.2), shot({0.55, 0.0, 0.45}, 4.4)}};
  const std::vector<std::vector<Shot>> b{{shot({0.50, 0.0, 0.50}, 5.0), shot({0.50, 0.0, 0.50}, 5.2), shot({0.50, 0.0, 0.50}, 5.4)}};
  Elem ratio;
  ratio.group = kCrushingRatio, ratio.data_mean = 5.0;
  Elem given = psd_class(2);
  given.informative = false;
  std::vector<CondElems> elems{{{psd_class(0), psd_class(1), given, ratio}, 3}};
  mark_resolution_free(elems, a, b);
  set_resolution_corrections(elems, a, b);
  EXPECT_NEAR(elems[0].elems[0].correction, -0.03, 1e-12);
  EXPECT_NEAR(elems[0].elems[0].correction_sem, 0.02 / std::sqrt(3.0), 1e-12);
  EXPECT_EQ(elems[0].elems[1].correction, 0.0);  // empty at both resolutions
  EXPECT_EQ(elems[0].elems[1].correction_sem, 0.0);
  EXPECT_EQ(elems[0].elems[2].correction, 0.0);  // not informative
  EXPECT_NEAR(elems[0].elems[3].correction, 1.0, 1e-12);  // an absolute shift, in the number's own units
  EXPECT_NEAR(elems[0].elems[3].correction_sem, 0.0, 1e-12);
  // The corrected model against the reference's mean: exact where the per-seed difference is constant.
  const Pred p = predict(a[0], elems[0]), ref = predict(b[0], elems[0]);
  EXPECT_NEAR(p.mean[3] + elems[0].elems[3].correction, ref.mean[3], 1e-12);
}

// The discrepancy at the fit with a resolution correction (stats::discrepancy_beyond_correction): only
// what the fit changes of the base model's discrepancy counts, beyond both's noise; without a
// correction, the paired difference beyond its noise.
TEST(Loop_ResolutionFloors, DiscrepancyAtTheFitCountsOnlyWhatTheFitChanges) {
  const Stat at_fit = Stat::of({-0.11, -0.10, -0.09});  // mode - reference at the fit: mean -0.10, sem 0.01 / sqrt(3)
  const double sem2 = 0.0001 / 3.0;
  Elem plain = psd_class(0);
  EXPECT_NEAR(discrepancy_beyond_correction(at_fit, plain), std::sqrt(0.01 - sem2), 1e-12);
  Elem corrected = psd_class(0);
  corrected.correction = 0.10, corrected.correction_sem = 0.02, corrected.corrected = true;  // the base's discrepancy, the same as the fit's
  EXPECT_NEAR(discrepancy_beyond_correction(at_fit, corrected), 0.02, 1e-12);  // nothing beyond the noise: the correction's error alone
  corrected.correction = 0.03;  // the fit changed it by 0.07
  EXPECT_NEAR(discrepancy_beyond_correction(at_fit, corrected), std::sqrt(0.0049 - sem2 - 0.0004 + 0.0004), 1e-12);
  corrected.correction = -0.03;  // the sign matters: the fit and the base on the same side add up
  EXPECT_NEAR(discrepancy_beyond_correction(at_fit, corrected), std::sqrt(0.0169 - sem2 - 0.0004 + 0.0004), 1e-12);
}
