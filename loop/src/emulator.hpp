#pragma once
// The loop's emulator (private to loop/src): a space-filling design and a Gaussian-process emulator of
// one model output over the unit cube of the calibrated parameters.
//
//   design     Latin hypercube (McKay, Beckman & Conover 1979, Technometrics 21, 239), the best of
//              `tries` draws by the maximin distance (Morris & Mitchell 1995, J. Stat. Plan. Inf. 43, 381).
//   emulator   Gaussian process (Rasmussen & Williams 2006, Gaussian Processes for Machine Learning,
//              MIT Press): a linear trend in the inputs (universal kriging: the trend's coefficients by
//              generalised least squares, their uncertainty in the predictive variance; Santner,
//              Williams & Notz 2003, sec. 4.1), a Matern 5/2 kernel with one length scale per input
//              (R&W eq. 4.17), each training value's own known noise variance (the model's repeat
//              scatter, sem^2) plus a fitted nugget (what the common seeds do not average out). The
//              hyperparameters maximise the log marginal likelihood (R&W eq. 5.8) with NLopt's BOBYQA
//              (Powell 2009) from three starts, in bounded log space.
//   validation leave-one-out standardised residuals in closed form (R&W eq. 5.12).
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include <Eigen/Dense>

namespace crushlab::loop::emu {

// n points of a Latin hypercube in [0, 1]^d: the best of `tries` draws by their smallest distance.
std::vector<std::vector<double>> latin_hypercube(int n, int d, std::uint64_t seed, int tries);

// The smallest distance from x to any of `points` (infinity when there are none).
double nearest_distance(const std::vector<double>& x, const std::vector<std::vector<double>>& points);

// The minimum of f over [0, 1]^d by NLopt's BOBYQA (Powell 2009) from each start; the best of them.
std::pair<std::vector<double>, double> minimise_in_cube(const std::function<double(const std::vector<double>&)>& f, const std::vector<std::vector<double>>& starts);

struct Prediction {
  double mean = 0.0, var = 0.0;  // the model output's mean (not a noisy repeat) and its variance
};

// The scale the process lives on: the output itself, or its log (a positive output: y > 0 at every
// point; trained on log y with each noise variance carried over to first order, (sd / y)^2).
enum class Scale { Linear, Log };

class Gp {
 public:
  // x: n points in [0, 1]^d; y: the output there; noise_var: each value's known variance (>= 0).
  Gp(const std::vector<std::vector<double>>& x, const std::vector<double>& y, const std::vector<double>& noise_var, Scale scale = Scale::Linear);
  // In the output's units: on the log scale the median exp(mean) and, to first order (delta method),
  // the variance (exp(mean) sd)^2.
  Prediction predict(const std::vector<double>& x) const;
  // Leave-one-out standardised residuals of the noisy training values (R&W eq. 5.12), the trend held.
  std::vector<double> loo_z() const;
  // The fitted nugget in the output's units: the variance of a new run's value about the emulated mean
  // beyond its own sem^2 (R&W eq. 2.24 against 2.26: the predictive distribution of a noisy target).
  // On the process's own scale; nugget_var_at: in the output's units where the emulated value is `mean`.
  double nugget_var() const { return constant_ ? 0.0 : y_scale_ * y_scale_ * nugget_; }
  double nugget_var_at(double mean) const { return scale_ == Scale::Log ? nugget_var() * mean * mean : nugget_var(); }
  double log_marginal_likelihood() const { return lml_; }
  const std::vector<double>& length_scales() const { return length_; }
  bool constant() const { return constant_; }  // every training value equal, no noise: the output is that value

 private:
  void fit(const std::vector<double>& y, const std::vector<double>& noise_var);  // on the process's scale
  Prediction predict_on_scale(const std::vector<double>& x) const;
  double kernel(const std::vector<double>& a, const std::vector<double>& b) const;
  double fit_hyper(const std::vector<double>& log_params);  // the log marginal likelihood at these, factorising K
  Eigen::VectorXd trend_row(const std::vector<double>& x) const;

  std::vector<std::vector<double>> x_;
  Eigen::VectorXd y_, noise_;  // standardised: (y - mean) / scale, noise / scale^2
  double y_mean_ = 0.0, y_scale_ = 1.0;
  Scale scale_ = Scale::Linear;
  bool constant_ = false;
  std::vector<double> length_;
  double signal_var_ = 1.0, nugget_ = 0.0, lml_ = 0.0;
  Eigen::MatrixXd h_;               // trend basis at the training points (n x p)
  Eigen::LLT<Eigen::MatrixXd> llt_; // K = k(X, X) + diag(noise + nugget)
  Eigen::VectorXd beta_, alpha_;    // GLS trend; K^-1 (y - H beta)
  Eigen::MatrixXd kinv_h_;          // K^-1 H
  Eigen::LLT<Eigen::MatrixXd> hkh_; // H^T K^-1 H
};

}  // namespace crushlab::loop::emu
