#include "crushlab/sim/contact/hertz_mindlin.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace crushlab::sim {

namespace {

// Dimensionless clipped Hertz oscillator (m = k = 1, impact speed 1; Hertz's law is scale-free
// with this damping, so the restitution depends on c alone):
//   x'' = -max(0, x^{3/2} + c sqrt(3/2) x^{1/4} x'),  x(0) = 0, x'(0) = 1,
// integrated with RK4 until the bodies separate (x back to 0) or the force vanishes while they
// separate (then nothing acts any more). Returns -x' at that moment.
double oscillator_restitution(double c) {
  constexpr int kStepsPerContact = 2000;  // c within 5e-5 of its value at 8000 steps
  constexpr double kContactTime = 3.22;  // 2.868 (1/(3/4)^2)^{1/5}: the undamped contact time
  const double h = kContactTime / kStepsPerContact, cd = c * std::sqrt(1.5);
  auto acc = [cd](double x, double v) {
    if (x <= 0.0) return 0.0;
    const double r = std::sqrt(x);
    const double f = x * r + cd * std::sqrt(r) * v;
    return f > 0.0 ? -f : 0.0;
  };
  double x = 0.0, v = 1.0;
  for (int step = 0; step < 100 * kStepsPerContact; ++step) {
    const double k1x = v, k1v = acc(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
    const double xn = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    const double vn = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    if (vn < 0.0 && (xn <= 0.0 || acc(xn, vn) == 0.0)) return -vn;
    x = xn;
    v = vn;
  }
  return 0.0;  // never separated within 100 contact times: fully damped
}

}  // namespace

double clipped_hertz_restitution(double damping) { return oscillator_restitution(damping); }

double clipped_damping_coefficient(double restitution) {
  if (!(restitution > 0.0 && restitution <= 1.0))
    throw std::invalid_argument("restitution must lie in (0, 1], got " + std::to_string(restitution));
  if (restitution == 1.0) return 0.0;
  // e(c) falls with c from e(0) = 1: bracket, then regula falsi with the Illinois modification.
  double lo = 0.0, f_lo = 1.0 - restitution, hi = 1.0, f_hi = oscillator_restitution(hi) - restitution;
  for (int it = 0; it < 60 && f_hi > 0.0; ++it) {
    lo = hi;
    f_lo = f_hi;
    hi *= 2.0;
    f_hi = oscillator_restitution(hi) - restitution;
  }
  int side = 0;
  double c = hi;
  for (int it = 0; it < 100 && hi - lo > 1e-12 * hi; ++it) {
    c = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
    const double f = oscillator_restitution(c) - restitution;
    if (std::abs(f) < 1e-10) break;
    if (f > 0.0) {
      lo = c;
      f_lo = f;
      if (side == -1) f_hi *= 0.5;
      side = -1;
    } else {
      hi = c;
      f_hi = f;
      if (side == 1) f_lo *= 0.5;
      side = 1;
    }
  }
  return c;
}

double hertz_contact_time(double e_star, double r_eff, double m_eff, double v) {
  return 2.868 * std::pow(m_eff * m_eff / (r_eff * e_star * e_star * v), 0.2);
}

double hertz_max_overlap(double e_star, double r_eff, double m_eff, double v) {
  return std::pow(15.0 * m_eff * v * v / (16.0 * e_star * std::sqrt(r_eff)), 0.4);
}

HertzMindlinCoefficients HertzMindlin::coefficients(const Material& a, const Material& b,
                                                    const PairProperties& p) {
  HertzMindlinCoefficients c;
  // EDEM theory guide: 1/E* = (1-nu_a^2)/E_a + (1-nu_b^2)/E_b ; 1/G* = (2-nu_a)/G_a + (2-nu_b)/G_b
  c.e_star_pa = 1.0 / ((1.0 - a.poisson_ratio * a.poisson_ratio) / a.young_modulus_pa +
                       (1.0 - b.poisson_ratio * b.poisson_ratio) / b.young_modulus_pa);
  c.g_star_pa = 1.0 / ((2.0 - a.poisson_ratio) / a.shear_modulus_pa + (2.0 - b.poisson_ratio) / b.shear_modulus_pa);
  c.damping = clipped_damping_coefficient(p.restitution);  // the clipped law's c for e (header)
  c.extra[0] = std::sqrt(4.0 * c.g_star_pa / c.e_star_pa);  // S_t/S_n = 4 G*/E*: eta_t = eta_n sqrt(S_t/S_n)
  c.mu_s = p.static_friction;
  c.mu_r = p.rolling_friction;
  c.restitution = p.restitution;
  return c;
}

}  // namespace crushlab::sim
