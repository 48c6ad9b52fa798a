// The loop's emulator (loop/src/emulator.hpp): the design, the Gaussian process, the optimiser.
#include "emulator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "crushlab/core/random.hpp"

namespace crushlab::loop::emu {
namespace {

// Every axis of a Latin hypercube holds one point in each of its n strata (McKay et al. 1979).
TEST(Loop_Emulator, LatinHypercubeHoldsOnePointPerStratumOnEveryAxis) {
  const int n = 17, d = 4;
  const auto x = latin_hypercube(n, d, 3, 20);
  ASSERT_EQ(static_cast<int>(x.size()), n);
  for (int j = 0; j < d; ++j) {
    std::vector<int> count(n, 0);
    for (const auto& p : x) {
      ASSERT_GE(p[j], 0.0);
      ASSERT_LT(p[j], 1.0);
      ++count[static_cast<int>(p[j] * n)];
    }
    for (int c : count) EXPECT_EQ(c, 1) << "axis " << j;
  }
  EXPECT_EQ(x, latin_hypercube(n, d, 3, 20));  // seeded: the same design again
  // The maximin choice: the best of 20 draws is at least as spread as the first draw alone.
  auto spread = [](const std::vector<std::vector<double>>& pts) {
    double s = 1e9;
    for (size_t i = 1; i < pts.size(); ++i) s = std::min(s, nearest_distance(pts[i], {pts.begin(), pts.begin() + static_cast<long>(i)}));
    return s;
  };
  EXPECT_GE(spread(x), spread(latin_hypercube(n, d, 3, 1)));
}

// Without noise a Gaussian process interpolates its training values (R&W 2006, eq. 2.19 at a training
// point): the mean equals the value and the variance vanishes there.
TEST(Loop_Emulator, InterpolatesNoiseFreeTrainingValues) {
  const auto x = latin_hypercube(12, 2, 5, 10);
  std::vector<double> y, noise(x.size(), 0.0);
  for (const auto& p : x) y.push_back(std::sin(3.0 * p[0]) + p[1] * p[1]);
  const Gp gp(x, y, noise);
  for (size_t i = 0; i < x.size(); ++i) {
    const Prediction pr = gp.predict(x[i]);
    EXPECT_NEAR(pr.mean, y[i], 2e-3 * (1.0 + std::abs(y[i])));
    EXPECT_LT(pr.var, 1e-4);
  }
}

// A smooth function of two inputs from 30 points: held-out points predicted to 2 % of its range, and
// the 95 % intervals cover 85-100 % of them (calibrated, not over- or under-confident).
TEST(Loop_Emulator, PredictsHeldOutPointsWithinItsIntervals) {
  const auto f = [](const std::vector<double>& p) { return std::sin(3.0 * p[0]) + 0.5 * p[1] * p[1] + 0.3 * p[0] * p[1]; };
  const auto x = latin_hypercube(30, 2, 7, 20);
  std::vector<double> y, noise(x.size(), 0.0);
  for (const auto& p : x) y.push_back(f(p));
  const Gp gp(x, y, noise);
  int in = 0;
  double worst = 0.0;
  const auto test = latin_hypercube(200, 2, 8, 1);
  for (const auto& p : test) {
    const Prediction pr = gp.predict(p);
    worst = std::max(worst, std::abs(pr.mean - f(p)));
    in += std::abs(pr.mean - f(p)) <= 1.96 * std::sqrt(pr.var) + 1e-9;
  }
  EXPECT_LT(worst, 0.03);
  const double coverage = in / 200.0;
  EXPECT_GE(coverage, 0.85);
}

// Known noise: y = 1 + 2 x + e, sd(e) = 0.1 given. The mean follows the line within its interval, the
// variance of the mean falls below the noise's (it averages), and the leave-one-out residuals are
// standard normal (their mean square near 1).
TEST(Loop_Emulator, AveragesKnownNoiseAndItsLeaveOneOutResidualsAreStandard) {
  core::Rng rng(11, core::RngPurpose::Noise);
  const auto x = latin_hypercube(40, 1, 9, 5);
  std::vector<double> y, noise;
  for (const auto& p : x) y.push_back(1.0 + 2.0 * p[0] + 0.1 * rng.normal()), noise.push_back(0.01);
  const Gp gp(x, y, noise);
  int in = 0;
  for (double t = 0.05; t < 1.0; t += 0.1) {
    const Prediction pr = gp.predict({t});
    EXPECT_LT(pr.var, 0.01);
    in += std::abs(pr.mean - (1.0 + 2.0 * t)) <= 3.0 * std::sqrt(pr.var);
  }
  EXPECT_GE(in, 9);
  double ms = 0.0;
  const std::vector<double> z = gp.loo_z();
  for (double v : z) ms += v * v / static_cast<double>(z.size());
  EXPECT_GT(ms, 0.5);
  EXPECT_LT(ms, 1.6);
}

// Noise the training values do not declare: y = 1 + 2 x + e, sd(e) = 0.1, given as noise-free. The
// fitted nugget takes it up (R&W eq. 2.24): its variance within a factor 2 of 0.01. New noisy values
// (fresh draws, as a wave's runs are) fall within the noisy predictive interval, var + nugget, about
// 95 % of the time, and within the mean's interval alone far less often. Declared exactly, the noise
// leaves the nugget near zero.
TEST(Loop_Emulator, NuggetLearnsUndeclaredNoiseAndCoversFreshNoisyRuns) {
  core::Rng rng(12, core::RngPurpose::Noise);
  const auto x = latin_hypercube(60, 1, 10, 5);
  std::vector<double> y, none(x.size(), 0.0), declared(x.size(), 0.01);
  for (const auto& p : x) y.push_back(1.0 + 2.0 * p[0] + 0.1 * rng.normal());
  const Gp gp(x, y, none);
  EXPECT_GT(gp.nugget_var(), 0.005);
  EXPECT_LT(gp.nugget_var(), 0.02);
  EXPECT_LT(Gp(x, y, declared).nugget_var(), 0.003);
  int in_noisy = 0, in_mean = 0;
  const int n = 400;
  for (int k = 0; k < n; ++k) {
    const double t = (k + 0.5) / n, fresh = 1.0 + 2.0 * t + 0.1 * rng.normal();
    const Prediction pr = gp.predict({t});
    in_noisy += std::abs(fresh - pr.mean) <= 1.959964 * std::sqrt(pr.var + gp.nugget_var());
    in_mean += std::abs(fresh - pr.mean) <= 1.959964 * std::sqrt(pr.var);
  }
  EXPECT_GE(in_noisy, 0.90 * n);
  EXPECT_LE(in_noisy, 0.99 * n);
  EXPECT_LT(in_mean, 0.6 * n);
}

TEST(Loop_Emulator, ConstantOutputIsThatValue) {
  const auto x = latin_hypercube(5, 2, 1, 1);
  const Gp gp(x, std::vector<double>(5, 4.25), std::vector<double>(5, 0.0));
  EXPECT_TRUE(gp.constant());
  EXPECT_EQ(gp.predict({0.3, 0.9}).mean, 4.25);
  EXPECT_EQ(gp.predict({0.3, 0.9}).var, 0.0);
}

// On the log scale: y = 3 * 2^(1.5 x0 - 0.5 x1), a scale the inputs multiply, is log-linear — the trend
// carries it across the box — where the output scale's GP must bend. Held-out points predicted to
// 0.1 % on the log scale, the Gp's variance its own on that scale mapped by (exp(mean))^2, the nugget
// likewise; every value must be > 0.
TEST(Loop_Emulator, LogScaleCarriesAMultiplicativeOutputAndMapsItsVarianceBack) {
  const auto x = latin_hypercube(10, 2, 3, 10);
  auto f = [](const std::vector<double>& p) { return 3.0 * std::exp2(1.5 * p[0] - 0.5 * p[1]); };
  std::vector<double> y, noise;
  for (const auto& p : x) y.push_back(f(p)), noise.push_back(std::pow(0.01 * f(p), 2));  // 1 % scatter
  const Gp log_gp(x, y, noise, Scale::Log);
  std::vector<double> log_y, log_noise;
  for (size_t i = 0; i < y.size(); ++i) log_y.push_back(std::log(y[i])), log_noise.push_back(noise[i] / (y[i] * y[i]));
  const Gp on_log(x, log_y, log_noise);  // the same process, trained on log y by hand
  for (const auto& p : latin_hypercube(20, 2, 99, 1)) {
    const Prediction pr = log_gp.predict(p), l = on_log.predict(p);
    EXPECT_NEAR(pr.mean, f(p), 1e-3 * f(p));
    EXPECT_DOUBLE_EQ(pr.mean, std::exp(l.mean));
    EXPECT_DOUBLE_EQ(pr.var, std::exp(2.0 * l.mean) * l.var);
  }
  EXPECT_DOUBLE_EQ(log_gp.nugget_var_at(5.0), 25.0 * on_log.nugget_var());
  EXPECT_DOUBLE_EQ(on_log.nugget_var_at(5.0), on_log.nugget_var());
  y[3] = 0.0;
  EXPECT_THROW(Gp(x, y, noise, Scale::Log), std::invalid_argument);
}

// BOBYQA in the unit cube: an interior minimum, and one on the boundary.
TEST(Loop_Emulator, MinimisesInTheUnitCube) {
  const auto [x, f] = minimise_in_cube([](const std::vector<double>& v) { return (v[0] - 0.3) * (v[0] - 0.3) + 4.0 * (v[1] - 0.7) * (v[1] - 0.7) + 1.0; }, {{0.9, 0.1}});
  EXPECT_NEAR(x[0], 0.3, 1e-4);
  EXPECT_NEAR(x[1], 0.7, 1e-4);
  EXPECT_NEAR(f, 1.0, 1e-8);
  const auto [xb, fb] = minimise_in_cube([](const std::vector<double>& v) { return (v[0] + 0.5) * (v[0] + 0.5); }, {{0.5}});
  EXPECT_NEAR(xb[0], 0.0, 1e-6);
  EXPECT_NEAR(fb, 0.25, 1e-6);
}

}  // namespace
}  // namespace crushlab::loop::emu
