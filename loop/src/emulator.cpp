// The loop's emulator: Latin hypercube design and a Gaussian process per model output (emulator.hpp).
#include "emulator.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <tuple>

#include "crushlab/core/random.hpp"

namespace crushlab::loop::emu {

double nearest_distance(const std::vector<double>& x, const std::vector<std::vector<double>>& points) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& p : points) {
    double d2 = 0.0;
    for (size_t j = 0; j < x.size(); ++j) d2 += (x[j] - p[j]) * (x[j] - p[j]);
    best = std::min(best, std::sqrt(d2));
  }
  return best;
}

std::vector<std::vector<double>> latin_hypercube(int n, int d, std::uint64_t seed, int tries) {
  if (n < 1 || d < 1) throw std::invalid_argument("latin_hypercube: expected n >= 1 points in d >= 1 dimensions");
  std::vector<std::vector<double>> best;
  double best_score = -1.0;
  for (int t = 0; t < std::max(tries, 1); ++t) {
    core::Rng rng(seed, core::RngPurpose::Design, static_cast<std::uint64_t>(t));
    std::vector<std::vector<double>> x(n, std::vector<double>(d));
    for (int j = 0; j < d; ++j) {
      std::vector<int> perm(n);
      for (int i = 0; i < n; ++i) perm[i] = i;
      for (int i = n - 1; i > 0; --i) std::swap(perm[i], perm[rng.next() % static_cast<std::uint64_t>(i + 1)]);  // Fisher-Yates
      for (int i = 0; i < n; ++i) x[i][j] = (perm[i] + rng.uniform()) / n;
    }
    double score = std::numeric_limits<double>::infinity();
    for (int i = 1; i < n; ++i) score = std::min(score, nearest_distance(x[i], {x.begin(), x.begin() + i}));
    if (score > best_score) best_score = score, best = std::move(x);
  }
  return best;
}

std::pair<std::vector<double>, double> minimise_in_cube(const std::function<double(const std::vector<double>&)>& f, const std::vector<std::vector<double>>& starts) {
  if (starts.empty()) throw std::invalid_argument("minimise_in_cube: expected a start");
  const unsigned d = static_cast<unsigned>(starts.front().size());
  const std::vector<double> lb(d, 0.0), ub(d, 1.0);
  auto objective = [](unsigned dim, const double* v, double*, void* data) {
    const auto* fn = static_cast<const std::function<double(const std::vector<double>&)>*>(data);
    const double y = (*fn)(std::vector<double>(v, v + dim));
    return std::isfinite(y) ? y : 1e300;
  };
  std::pair<std::vector<double>, double> best{starts.front(), f(starts.front())};
  for (const auto& s : starts) {
    std::vector<double> v = s;
    double y = f(v);
    if (y < best.second) best = {v, y};
    if (d == 0) continue;
    nlopt_opt opt = nlopt_create(NLOPT_LN_BOBYQA, d);
    nlopt_set_lower_bounds(opt, lb.data());
    nlopt_set_upper_bounds(opt, ub.data());
    nlopt_set_min_objective(opt, objective, const_cast<std::function<double(const std::vector<double>&)>*>(&f));
    nlopt_set_xtol_abs1(opt, 1e-5);
    nlopt_set_maxeval(opt, 2000);
    const nlopt_result r = nlopt_optimize(opt, v.data(), &y);
    nlopt_destroy(opt);
    if (r > 0 && y < best.second) best = {v, y};
  }
  return best;
}

namespace {

double matern52(double r) {  // Rasmussen & Williams 2006, eq. 4.17 (nu = 5/2), unit variance
  const double s = std::sqrt(5.0) * r;
  return (1.0 + s + s * s / 3.0) * std::exp(-s);
}

}  // namespace

double Gp::kernel(const std::vector<double>& a, const std::vector<double>& b) const {
  double r2 = 0.0;
  for (size_t j = 0; j < a.size(); ++j) r2 += (a[j] - b[j]) * (a[j] - b[j]) / (length_[j] * length_[j]);
  return signal_var_ * matern52(std::sqrt(r2));
}

Eigen::VectorXd Gp::trend_row(const std::vector<double>& x) const {
  Eigen::VectorXd h(h_.cols());
  h(0) = 1.0;
  for (Eigen::Index j = 1; j < h.size(); ++j) h(j) = x[j - 1];
  return h;
}

// The restricted log marginal likelihood (the trend's coefficients integrated out; Santner et al. 2003,
// sec. 3.3) at log length scales, log signal variance and log nugget; on success the factorisations
// and the GLS trend are kept.
double Gp::fit_hyper(const std::vector<double>& lp) {
  const size_t d = x_.front().size();
  const Eigen::Index n = static_cast<Eigen::Index>(x_.size());
  for (size_t j = 0; j < d; ++j) length_[j] = std::exp(lp[j]);
  signal_var_ = std::exp(lp[d]);
  nugget_ = std::exp(lp[d + 1]);
  Eigen::MatrixXd k(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j <= i; ++j) k(i, j) = k(j, i) = kernel(x_[i], x_[j]);
  k.diagonal() += noise_ + Eigen::VectorXd::Constant(n, nugget_ + 1e-10 * signal_var_);
  llt_.compute(k);
  if (llt_.info() != Eigen::Success) return -std::numeric_limits<double>::infinity();
  kinv_h_ = llt_.solve(h_);
  const Eigen::MatrixXd hkh = h_.transpose() * kinv_h_;
  hkh_.compute(hkh);
  if (hkh_.info() != Eigen::Success) return -std::numeric_limits<double>::infinity();
  beta_ = hkh_.solve(kinv_h_.transpose() * y_);
  alpha_ = llt_.solve(y_ - h_ * beta_);
  const double logdet_k = 2.0 * llt_.matrixL().toDenseMatrix().diagonal().array().log().sum();
  const double logdet_h = 2.0 * hkh_.matrixL().toDenseMatrix().diagonal().array().log().sum();
  const double m = static_cast<double>(n - h_.cols());
  return -0.5 * (y_ - h_ * beta_).dot(alpha_) - 0.5 * logdet_k - 0.5 * logdet_h - 0.5 * m * std::log(2.0 * std::numbers::pi);
}

Gp::Gp(const std::vector<std::vector<double>>& x, const std::vector<double>& y, const std::vector<double>& noise_var, Scale scale) : x_(x), scale_(scale) {
  if (x.size() < 2 || y.size() != x.size() || noise_var.size() != x.size()) throw std::invalid_argument("Gp: expected at least 2 points, one value and one noise variance each");
  if (scale == Scale::Linear) {
    fit(y, noise_var);
    return;
  }
  std::vector<double> log_y(y), log_noise(noise_var);
  for (size_t j = 0; j < y.size(); ++j) {
    if (!(y[j] > 0.0)) throw std::invalid_argument("Gp: a log scale needs every value > 0");
    log_noise[j] /= y[j] * y[j], log_y[j] = std::log(y[j]);
  }
  fit(log_y, log_noise);
}

void Gp::fit(const std::vector<double>& y, const std::vector<double>& noise_var) {
  const std::vector<std::vector<double>>& x = x_;
  const Eigen::Index n = static_cast<Eigen::Index>(x.size());
  const size_t d = x.front().size();
  double mean = 0.0, ss = 0.0, noise_mean = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) mean += y[i] / n, noise_mean += noise_var[i] / n;
  for (Eigen::Index i = 0; i < n; ++i) ss += (y[i] - mean) * (y[i] - mean);
  y_mean_ = mean;
  const double sd = std::sqrt(ss / std::max<Eigen::Index>(n - 1, 1));
  if (sd <= 1e-14 * std::max(1.0, std::abs(mean)) && noise_mean == 0.0) {
    constant_ = true;
    return;
  }
  y_scale_ = sd > 0.0 ? sd : std::sqrt(noise_mean);
  y_.resize(n), noise_.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) y_(i) = (y[i] - mean) / y_scale_, noise_(i) = noise_var[i] / (y_scale_ * y_scale_);
  // The trend: linear in the inputs where the points leave three degrees of freedom beyond it, else a constant.
  const Eigen::Index p = n >= static_cast<Eigen::Index>(d) + 4 ? static_cast<Eigen::Index>(d) + 1 : 1;
  h_.resize(n, p);
  for (Eigen::Index i = 0; i < n; ++i) {
    h_(i, 0) = 1.0;
    for (Eigen::Index j = 1; j < p; ++j) h_(i, j) = x[i][j - 1];
  }
  length_.assign(d, 0.5);
  // Bounds in log space: length scales 0.03 .. 20 of the unit cube, signal and nugget variances in the
  // standardised output's units.
  std::vector<double> lb(d + 2), ub(d + 2);
  for (size_t j = 0; j < d; ++j) lb[j] = std::log(0.03), ub[j] = std::log(20.0);
  lb[d] = std::log(1e-3), ub[d] = std::log(20.0);
  lb[d + 1] = std::log(1e-8), ub[d + 1] = std::log(2.0);
  struct Ctx {
    Gp* gp;
  } ctx{this};
  auto objective = [](unsigned dim, const double* v, double*, void* data) {
    Ctx* c = static_cast<Ctx*>(data);
    const double f = c->gp->fit_hyper(std::vector<double>(v, v + dim));
    return std::isfinite(f) ? f : -1e300;
  };
  std::vector<double> best_at;
  double best = -std::numeric_limits<double>::infinity();
  for (const auto& [l0, s0, g0] : {std::tuple{0.5, 1.0, 1e-3}, std::tuple{0.15, 1.0, 1e-4}, std::tuple{2.0, 0.5, 1e-2}}) {
    std::vector<double> v(d + 2);
    for (size_t j = 0; j < d; ++j) v[j] = std::log(l0);
    v[d] = std::log(s0), v[d + 1] = std::log(g0);
    nlopt_opt opt = nlopt_create(NLOPT_LN_BOBYQA, static_cast<unsigned>(d + 2));
    nlopt_set_lower_bounds(opt, lb.data());
    nlopt_set_upper_bounds(opt, ub.data());
    nlopt_set_max_objective(opt, objective, &ctx);
    nlopt_set_xtol_abs1(opt, 1e-4);
    nlopt_set_maxeval(opt, 400);
    double f = 0.0;
    const nlopt_result r = nlopt_optimize(opt, v.data(), &f);
    nlopt_destroy(opt);
    if (r > 0 && f > best) best = f, best_at = v;
  }
  if (best_at.empty()) throw std::runtime_error("Gp: the marginal likelihood could not be maximised (NLopt BOBYQA failed from every start)");
  lml_ = fit_hyper(best_at);
}

Prediction Gp::predict(const std::vector<double>& x) const {
  const Prediction p = predict_on_scale(x);
  if (scale_ == Scale::Linear) return p;
  const double median = std::exp(p.mean), sd = median * std::sqrt(p.var);
  return {median, sd * sd};  // sqrt(sd * sd) gives sd back to the bit
}

Prediction Gp::predict_on_scale(const std::vector<double>& x) const {
  if (constant_) return {y_mean_, 0.0};
  const Eigen::Index n = static_cast<Eigen::Index>(x_.size());
  Eigen::VectorXd ks(n);
  for (Eigen::Index i = 0; i < n; ++i) ks(i) = kernel(x, x_[i]);
  const Eigen::VectorXd h = trend_row(x);
  const double mean = h.dot(beta_) + ks.dot(alpha_);
  const Eigen::VectorXd kinv_ks = llt_.solve(ks);
  const Eigen::VectorXd u = h - kinv_h_.transpose() * ks;  // h - H^T K^-1 k*
  const double var = signal_var_ - ks.dot(kinv_ks) + u.dot(hkh_.solve(u));
  return {y_mean_ + y_scale_ * mean, y_scale_ * y_scale_ * std::max(var, 0.0)};
}

std::vector<double> Gp::loo_z() const {
  const Eigen::Index n = static_cast<Eigen::Index>(x_.size());
  if (constant_) return std::vector<double>(n, 0.0);
  const Eigen::MatrixXd kinv = llt_.solve(Eigen::MatrixXd::Identity(n, n));
  std::vector<double> z;
  for (Eigen::Index i = 0; i < n; ++i) z.push_back(alpha_(i) / std::sqrt(kinv(i, i)));
  return z;
}

}  // namespace crushlab::loop::emu
