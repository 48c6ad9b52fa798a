// loop/'s model selection (loop/src/loop_select.hpp) on problems with closed forms: the chi2 + 1
// interval of a quadratic, a step function (not identifiable), the profile interval of correlated
// linear parameters ((G^T G)^-1), and forward stepwise selection of two effects out of three.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "loop_select.hpp"

using namespace crushlab::loop::select;

namespace {

TEST(Loop_Select, QuadraticIntervalMatchesTheClosedForm) {
  for (const double sigma : {0.01, 1e-5, 1.0}) {  // 1e-5: far below any scan step of the range
    const auto f = [&](double x) { return std::pow((x - 0.03) / sigma, 2) + 5.0; };
    const Interval iv = interval_1d(f, 0.03, 5.0, -0.2, 0.4);
    EXPECT_TRUE(iv.identifiable);
    EXPECT_FALSE(iv.step);
    if (sigma < 0.5) {
      EXPECT_NEAR(iv.lo, 0.03 - sigma, 2e-3 * sigma) << sigma;
      EXPECT_NEAR(iv.hi, 0.03 + sigma, 2e-3 * sigma) << sigma;
    } else {  // wider than the range: both limits reached and said
      EXPECT_TRUE(iv.lo_at_limit && iv.hi_at_limit);
      EXPECT_DOUBLE_EQ(iv.lo, -0.2);
      EXPECT_DOUBLE_EQ(iv.hi, 0.4);
    }
  }
}

TEST(Loop_Select, PiecewiseConstantChi2IsNotIdentifiable) {
  // chi2 in steps of 0.05 (a model whose fragments change class at step edges): flat on [0.1, 0.15).
  const auto f = [](double x) { return 4.0 * std::pow(std::floor(x / 0.05) - 2.0, 2) + 10.0; };
  const Interval iv = interval_1d(f, 0.12, f(0.12), -0.3, 0.3);
  EXPECT_FALSE(iv.identifiable);
  EXPECT_TRUE(iv.step);
  EXPECT_NEAR(iv.flat_lo, 0.10, 1e-4);  // resolved to 1e-3 of the distance from the minimum
  EXPECT_NEAR(iv.flat_hi, 0.15, 1e-4);
}

TEST(Loop_Select, MinimumAtTheRangeLimitIsSaid) {
  const Interval iv = interval_1d([](double x) { return std::pow(x / 0.1, 2); }, 0.0, 0.0, 0.0, 1.0);
  EXPECT_TRUE(iv.lo_at_limit);
  EXPECT_DOUBLE_EQ(iv.lo, 0.0);
  EXPECT_NEAR(iv.hi, 0.1, 2e-4);
}

// A linear model: residuals r = e + G (theta_true - theta) over 4 conditions of 12 numbers, three
// candidates with correlated signatures; the third is not in the data.
struct Linear {
  Eigen::MatrixXd g;      // numbers x candidates
  Eigen::VectorXd d;      // the data's residual at theta = 0
  Space space;
  Linear(const Eigen::Vector3d& truth, double noise) {
    std::mt19937_64 rng(7);
    auto normal = [&] {
      const double u = 1.0 - static_cast<double>(rng() >> 11) * 0x1.0p-53, v = static_cast<double>(rng() >> 11) * 0x1.0p-53;
      return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * M_PI * v);
    };
    g.resize(48, 3);
    for (int i = 0; i < 48; ++i) {
      const double a = normal(), b = normal();
      g(i, 0) = 3.0 * a;
      g(i, 1) = 2.0 * (0.6 * a + 0.8 * b);  // correlated with the first
      g(i, 2) = 2.0 * normal();
    }
    d.resize(48);
    for (int i = 0; i < 48; ++i) d(i) = noise * normal();
    d += g * truth;
    for (const char* n : {"a", "b", "c"}) space.params.push_back({n, -1.0, 1.0, {}, 0.1, false});
    space.conditions = 4;
    space.residuals = [this](const std::vector<int>& set, const std::vector<double>& theta) {
      Eigen::VectorXd r = d;
      for (size_t j = 0; j < set.size(); ++j) r -= theta[j] * g.col(set[j]);
      Residuals out(4);
      for (int i = 0; i < 48; ++i) out[i / 12].push_back(r(i));
      return out;
    };
  }
};

TEST(Loop_Select, ProfileIntervalOfCorrelatedParametersIsTheCovariance) {
  const Linear m(Eigen::Vector3d(0.4, -0.3, 0.0), 1.0);
  Objective o(m.space);
  const SetFit f = fit_set(o, {0, 1}, {0.0, 0.0}, 2.0);
  const Eigen::MatrixXd g2 = m.g.leftCols(2);
  const Eigen::Vector2d best = (g2.transpose() * g2).ldlt().solve(g2.transpose() * m.d);  // least squares
  const Eigen::Matrix2d cov = (g2.transpose() * g2).inverse();
  for (size_t j = 0; j < 2; ++j) {
    EXPECT_NEAR(f.theta[j], best(j), 1e-4) << j;
    const Interval iv = profile_interval(o, f, j);
    const double half = std::sqrt(cov(j, j));  // profile chi2 + 1: sqrt of the covariance's diagonal
    EXPECT_NEAR(0.5 * (iv.hi - iv.lo), half, 3e-3 * half) << j;
    // Holding the other parameter instead gives 1 / sqrt(G_j^T G_j), narrower: the profile is not that.
    EXPECT_GT(half, 1.05 / m.g.col(static_cast<int>(j)).norm());
  }
}

TEST(Loop_Select, StepwiseAdoptsBothEffectsAndNotTheThird) {
  const Linear m(Eigen::Vector3d(0.5, -0.8, 0.0), 1.0);
  Objective o(m.space);
  const std::vector<Step> steps = stepwise(o, Decision{}, 48);
  ASSERT_EQ(steps.size(), 3u);  // base, one effect, two effects
  EXPECT_FALSE(steps[1].by_targeted_test || steps[2].by_targeted_test);  // adopted on their drops
  std::vector<int> set = steps.back().fit.set;
  std::sort(set.begin(), set.end());
  EXPECT_EQ(set, (std::vector<int>{0, 1}));
  EXPECT_GT(steps.back().p, 0.01);
  EXPECT_LT(steps[1].p, 0.01);  // one effect alone leaves a residual beyond the noise
  ASSERT_EQ(steps.back().fit.intervals.size(), 2u);
  for (size_t j = 0; j < 2; ++j) {
    const double truth = steps.back().fit.set[j] == 0 ? 0.5 : -0.8;
    const Interval& iv = steps.back().fit.intervals[j];
    EXPECT_LE(iv.lo - 3.0 * (iv.hi - iv.lo), truth);
    EXPECT_GE(iv.hi + 3.0 * (iv.hi - iv.lo), truth);
  }
}

TEST(Loop_Select, StepwiseAdoptsNothingOnNoise) {
  const Linear m(Eigen::Vector3d(0.0, 0.0, 0.0), 1.0);
  Objective o(m.space);
  const std::vector<Step> steps = stepwise(o, Decision{}, 48);
  EXPECT_EQ(steps.size(), 1u);
  EXPECT_GT(steps[0].p, 0.01);
  for (const Try& t : steps[0].tries) EXPECT_TRUE(t.fitted);  // the base model's candidates are fitted anyway
}

// The targeted test (Decision::targeted): where no drop counts (min_improvement out of reach), a
// candidate is adopted only where the test passes for it and its held-out drop pays its parameter.
TEST(Loop_Select, TargetedTestAdoptsOnlyWhereItPassesAndThePenaltyIsPaid) {
  const Linear m(Eigen::Vector3d(0.3, 0.0, 0.0), 1.0);
  Objective o(m.space);
  Decision d;
  d.min_improvement = 1e9;  // no drop counts
  EXPECT_EQ(stepwise(o, d, 48).size(), 1u);
  int asked = 0;
  d.targeted = [&](const SetFit& current, const SetFit& candidate) {
    ++asked;
    return current.set.empty() && candidate.set == std::vector<int>{2};  // passes for c alone, not in the data
  };
  const std::vector<Step> only_c = stepwise(o, d, 48);
  EXPECT_GT(asked, 0);
  // c's fit on noise: adopted only if its held-out drop exceeds the penalty; never a or b.
  for (const Step& s : only_c) EXPECT_TRUE(s.added < 0 || (s.added == 2 && s.by_targeted_test));
  d.targeted = [](const SetFit& current, const SetFit&) { return current.set.empty(); };
  const std::vector<Step> steps = stepwise(o, d, 48);
  ASSERT_EQ(steps.size(), 2u);  // the first step only: the test fails once a set is adopted
  EXPECT_TRUE(steps[1].by_targeted_test);
  EXPECT_EQ(steps[1].fit.set, std::vector<int>{0});  // the best-predicting of those passing
  EXPECT_NEAR(steps[1].fit.theta[0], 0.3, 0.1);
  ASSERT_EQ(steps[1].fit.intervals.size(), 1u);
  d.penalty_per_parameter = 1e8;  // no drop pays it
  EXPECT_EQ(stepwise(o, d, 48).size(), 1u);
  // At the first step only (where the null sets measure it): two real effects, the test always passing.
  const Linear two(Eigen::Vector3d(0.3, 0.25, 0.0), 1.0);
  Objective o2(two.space);
  Decision always;
  always.min_improvement = 1e9;
  always.targeted = [](const SetFit&, const SetFit&) { return true; };
  const std::vector<Step> first_only = stepwise(o2, always, 48);
  ASSERT_EQ(first_only.size(), 2u);
  EXPECT_TRUE(first_only[1].by_targeted_test);
}

}  // namespace

// "Not unique" on steps given by hand: at step 1 candidate 0 is adopted (chi2 100 -> 20); candidate 1
// (21) and 2 (22) fit as well within the margin 4, 3 (30) does not, 4 is fitted at 0 (the set before)
// and 5 trails the adopted fit by more than it improves on the step before. Candidate 1 is adopted at
// step 2: then it is in the answer, not an alternative to it.
TEST(Loop_Select, AsGoodAlternativesLeaveOutWhatALaterStepAdopts) {
  auto tried = [](int cand, double theta, double chi2) {
    Try t;
    t.cand = cand, t.fitted = t.adoptable = true;
    t.fit.set = {cand}, t.fit.theta = {theta}, t.fit.chi2 = chi2;
    return t;
  };
  std::vector<Step> steps(3);
  steps[0].fit.chi2 = 100.0;
  steps[0].tries = {tried(0, 0.5, 20.0), tried(1, 0.3, 21.0), tried(2, 0.1, 22.0), tried(3, 0.2, 30.0), tried(4, 0.0, 20.5)};
  steps[1].added = 0, steps[1].fit.set = {0}, steps[1].fit.chi2 = 20.0;
  steps[1].tries = {tried(1, 0.3, 1.0), tried(2, 0.1, 15.0)};
  steps[2].added = 1, steps[2].fit.set = {0, 1}, steps[2].fit.chi2 = 1.0;
  auto names = [](const std::vector<std::pair<const Try*, const Try*>>& v) {
    std::vector<std::pair<int, int>> out;
    for (const auto& [a, b] : v) out.emplace_back(a->cand, b->cand);
    return out;
  };
  using Pairs = std::vector<std::pair<int, int>>;
  EXPECT_EQ(names(as_good_alternatives(steps, 4.0)), (Pairs{{0, 2}}));
  // Stopped after step 1: candidate 1 is then an alternative too.
  steps.pop_back();
  EXPECT_EQ(names(as_good_alternatives(steps, 4.0)), (Pairs{{0, 1}, {0, 2}}));
  // One that trails the adopted fit (5: by 3) more than it improves on the step before (by 2) is not;
  // 2 (trails by 2, improves by 3) still is.
  steps[0].fit.chi2 = 25.0;
  steps[0].tries.push_back(tried(5, 0.4, 23.0));
  EXPECT_EQ(names(as_good_alternatives(steps, 4.0)), (Pairs{{0, 1}, {0, 2}}));
}
