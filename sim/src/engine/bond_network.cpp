// The bonded network's highest natural frequency, omega_max^2 = the largest eigenvalue of
// M^{-1/2} K M^{-1/2} for the bonds' linearised stiffness K (stretch, shear of the contact points
// with the spins' lever arms, bending, twist, each law's own: bond_law.hpp, BondStiffness; for the
// parallel bond Potyondy & Cundall 2004 eqs. 5-8), found matrix-free by the Lanczos method (Golub & Van Loan 2013, sec. 10.1): the
// largest Ritz value after m steps is a lower bound on omega_max^2 that converges fast for the
// extreme eigenvalue; without reorthogonalisation only copies ("ghosts") of converged values appear.
#include <Eigen/Dense>

#include <cmath>
#include <numbers>
#include <vector>

#include "crushlab/sim/engine/timestep.hpp"

namespace crushlab::sim {

namespace {

struct BondOp {
  int a, b;
  double n[3], arm_a, arm_b;
  double k_n, k_s, k_b, k_t;  // N/m, N/m, N m/rad, N m/rad
};

inline void cross(const double u[3], const double v[3], double out[3]) {
  out[0] = u[1] * v[2] - u[2] * v[1];
  out[1] = u[2] * v[0] - u[0] * v[2];
  out[2] = u[0] * v[1] - u[1] * v[0];
}

// y = K x for x, y in (u, theta) per sphere (6 each).
void apply_stiffness(const std::vector<BondOp>& ops, const std::vector<double>& x, std::vector<double>& y) {
  std::fill(y.begin(), y.end(), 0.0);
  for (const BondOp& o : ops) {
    const double *ua = &x[6 * o.a], *ta = &x[6 * o.a + 3], *ub = &x[6 * o.b], *tb = &x[6 * o.b + 3];
    // Slip of a's contact point relative to b's: u_a - u_b + (arm_a theta_a + arm_b theta_b) x n.
    const double s[3] = {o.arm_a * ta[0] + o.arm_b * tb[0], o.arm_a * ta[1] + o.arm_b * tb[1], o.arm_a * ta[2] + o.arm_b * tb[2]};
    double sxn[3];
    cross(s, o.n, sxn);
    double d[3], dth[3];
    for (int k = 0; k < 3; ++k) {
      d[k] = ua[k] - ub[k] + sxn[k];
      dth[k] = ta[k] - tb[k];
    }
    const double dn = d[0] * o.n[0] + d[1] * o.n[1] + d[2] * o.n[2];
    const double thn = dth[0] * o.n[0] + dth[1] * o.n[1] + dth[2] * o.n[2];
    double f[3], m[3];
    for (int k = 0; k < 3; ++k) {
      f[k] = o.k_n * dn * o.n[k] + o.k_s * (d[k] - dn * o.n[k]);       // dE/dd
      m[k] = o.k_b * (dth[k] - thn * o.n[k]) + o.k_t * thn * o.n[k];  // dE/d(dtheta)
    }
    double nxf[3];  // d/dtheta_a of f.(arm_a theta_a x n) = arm_a n x f
    cross(o.n, f, nxf);
    double *ya = &y[6 * o.a], *yb = &y[6 * o.b];
    for (int k = 0; k < 3; ++k) {
      ya[k] += f[k];
      yb[k] -= f[k];
      ya[3 + k] += o.arm_a * nxf[k] + m[k];
      yb[3 + k] += o.arm_b * nxf[k] - m[k];
    }
  }
}

}  // namespace

double bond_network_omega2(const Scenario& s, int lanczos_steps) {
  const size_t n = s.spheres.size();
  std::vector<BondOp> ops;
  ops.reserve(s.bonds.size());
  std::vector<double> w(6 * n, 0.0);  // M^{-1/2} per degree of freedom (0: fixed)
  for (size_t i = 0; i < n; ++i) {
    const SphereSpec& sp = s.spheres[i];
    const double m = sphere_mass_kg(s.materials[sp.material].density_kg_m3, sp.radius_m);
    for (int k = 0; k < 3; ++k) {
      w[6 * i + k] = sp.fixed ? 0.0 : 1.0 / std::sqrt(m);
      w[6 * i + 3 + k] = sp.fixed ? 0.0 : 1.0 / std::sqrt(0.4 * m * sp.radius_m * sp.radius_m);
    }
  }
  const std::vector<const BondLawEntry*> laws = bond_class_laws(s);
  for (const auto& b : s.bonds) {
    const SphereSpec &sa = s.spheres[b.a], &sb = s.spheres[b.b];
    const BondClass& c = s.bond_classes[b.bond_class];
    const BondStiffness k = laws[b.bond_class]->stiffness(c, BondGeometry::of(c, sa.radius_m, sb.radius_m));
    const Eigen::Vector3d d = sb.position_m - sa.position_m;
    const double len = d.norm(), ov = sa.radius_m + sb.radius_m - len;
    BondOp o{b.a, b.b, {d.x() / len, d.y() / len, d.z() / len}, sa.radius_m - 0.5 * ov, sb.radius_m - 0.5 * ov,
             k.normal_n_m, k.shear_n_m, k.bending_n_m_rad, k.twist_n_m_rad};
    ops.push_back(o);
  }
  if (ops.empty()) return 0.0;
  // Lanczos on A = W K W from a fixed start (deterministic), alpha/beta the tridiagonal.
  const size_t dim = 6 * n;
  std::vector<double> q(dim), q_prev(dim, 0.0), v(dim), y(dim), x(dim);
  for (size_t k = 0; k < dim; ++k) q[k] = w[k] > 0.0 ? 1.0 + 0.5 * std::sin(1.0 + 0.37 * static_cast<double>(k)) : 0.0;
  double norm = 0.0;
  for (double e : q) norm += e * e;
  if (norm == 0.0) return 0.0;  // every bonded sphere fixed
  for (double& e : q) e /= std::sqrt(norm);
  std::vector<double> alpha, beta;
  double beta_prev = 0.0;
  for (int it = 0; it < lanczos_steps; ++it) {
    for (size_t k = 0; k < dim; ++k) x[k] = w[k] * q[k];
    apply_stiffness(ops, x, y);
    double a = 0.0;
    for (size_t k = 0; k < dim; ++k) {
      v[k] = w[k] * y[k] - beta_prev * q_prev[k];
      a += v[k] * q[k];
    }
    double b2 = 0.0;
    for (size_t k = 0; k < dim; ++k) {
      v[k] -= a * q[k];
      b2 += v[k] * v[k];
    }
    alpha.push_back(a);
    const double b = std::sqrt(b2);
    if (b <= 1e-12 * std::abs(a)) break;  // an invariant subspace: its Ritz values are exact
    beta.push_back(b);
    for (size_t k = 0; k < dim; ++k) {
      q_prev[k] = q[k];
      q[k] = v[k] / b;
    }
    beta_prev = b;
  }
  const int m = static_cast<int>(alpha.size());
  Eigen::MatrixXd t = Eigen::MatrixXd::Zero(m, m);
  for (int i = 0; i < m; ++i) {
    t(i, i) = alpha[i];
    if (i + 1 < m) t(i, i + 1) = t(i + 1, i) = beta[i];
  }
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(t, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
}

double bond_network_time_step_bound(const Scenario& s) {
  const double w2 = bond_network_omega2(s);
  return w2 > 0.0 ? 2.0 / std::sqrt(w2) : std::numeric_limits<double>::infinity();
}

}  // namespace crushlab::sim
