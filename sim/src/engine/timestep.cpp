#include "crushlab/sim/engine/timestep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "crushlab/core/error.hpp"

namespace crushlab::sim {

double rayleigh_time(double radius_m, double density_kg_m3, double shear_modulus_pa, double poisson_ratio) {
  return std::numbers::pi * radius_m * std::sqrt(density_kg_m3 / shear_modulus_pa) / (0.1631 * poisson_ratio + 0.8766);
}

std::vector<const BondLawEntry*> bond_class_laws(const Scenario& s) {
  std::vector<const BondLawEntry*> laws;
  for (const BondClass& c : s.bond_classes) {
    const int law = s.laws.bond->index_of(c.law);
    if (law < 0) throw std::invalid_argument("bond class " + c.name + ": no bond law '" + c.law + "' in the registry");
    laws.push_back(&s.laws.bond->at(law));
  }
  return laws;
}

double bonded_pair_omega2(const BondStiffness& k, double m_a, double i_a, double arm_a, double m_b, double i_b, double arm_b,
                          bool fixed_a, bool fixed_b) {
  // The bond's four modes (bond_law.hpp: BondStiffness), in mass-normalised coordinates q = M^{1/2} x,
  // each with stiffness k along a unit pattern g: K = k g g^T, eigenvalue k |g|^2.
  const double k_n = k.normal_n_m, k_s = k.shear_n_m, k_b = k.bending_n_m_rad, k_t = k.twist_n_m_rad;
  const double im_a = fixed_a ? 0.0 : 1.0 / m_a, im_b = fixed_b ? 0.0 : 1.0 / m_b;
  const double ii_a = fixed_a ? 0.0 : 1.0 / i_a, ii_b = fixed_b ? 0.0 : 1.0 / i_b;
  const double axial = k_n * (im_a + im_b);   // stretch along the normal
  const double torsion = k_t * (ii_a + ii_b);  // twist about it
  // Per transverse direction: shear (the contact points' relative slip, translations and spins,
  // g = (1/sqrt m_a, -1/sqrt m_b, arm_a/sqrt I_a, arm_b/sqrt I_b)) and bending (relative spin,
  // h = (0, 0, 1/sqrt I_a, -1/sqrt I_b)) share the spins: the larger eigenvalue of the rank-2 block
  // k_s g g^T + k_b h h^T, from its 2 x 2 Gram matrix.
  const double gg = im_a + im_b + arm_a * arm_a * ii_a + arm_b * arm_b * ii_b, hh = ii_a + ii_b;
  const double gh = arm_a * ii_a - arm_b * ii_b;
  const double p = k_s * gg, q = k_b * hh, r = std::sqrt(k_s * k_b) * gh;
  const double transverse = 0.5 * (p + q) + std::sqrt(0.25 * (p - q) * (p - q) + r * r);
  return std::max({axial, torsion, transverse});
}

double bond_time_step_bound(const Scenario& s) {
  // omega_max^2 <= max over spheres of the sum of their bonds' pair eigenvalues (each bond's
  // stiffness K_b <= lambda_b on its two spheres' coordinates, so x^T K x <= sum_b lambda_b |x_b|^2
  // <= max_i (sum_{b at i} lambda_b) |x|^2); exact for a single bonded pair, an upper bound for a
  // network. Velocity Verlet is stable for dt < 2 / omega_max.
  const size_t n = s.spheres.size();
  const std::vector<const BondLawEntry*> laws = bond_class_laws(s);
  std::vector<double> sum(n, 0.0);
  auto mass = [&](int i) {
    const double r = s.spheres[i].radius_m;
    return s.materials[s.spheres[i].material].density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  };
  for (const auto& b : s.bonds) {
    const SphereSpec &sa = s.spheres[b.a], &sb = s.spheres[b.b];
    const double ma = mass(b.a), mb = mass(b.b);
    const double ov = sa.radius_m + sb.radius_m - (sa.position_m - sb.position_m).norm();  // < 0 across a gap
    const BondClass& bc = s.bond_classes[b.bond_class];
    const BondStiffness k = laws[b.bond_class]->stiffness(bc, BondGeometry::of(bc, sa.radius_m, sb.radius_m));
    const double lambda = bonded_pair_omega2(k, ma, 0.4 * ma * sa.radius_m * sa.radius_m,
                                             sa.radius_m - 0.5 * ov, mb, 0.4 * mb * sb.radius_m * sb.radius_m, sb.radius_m - 0.5 * ov,
                                             sa.fixed, sb.fixed);
    sum[b.a] += lambda;
    sum[b.b] += lambda;
  }
  double omega2 = 0.0;
  for (size_t i = 0; i < n; ++i) omega2 = std::max(omega2, sum[i]);
  return omega2 > 0.0 ? 2.0 / std::sqrt(omega2) : std::numeric_limits<double>::infinity();
}

TimeStepReport choose_time_step(const Scenario& s) {
  TimeStepReport rep;
  // Smallest sphere of each material, and the fastest speed anywhere.
  std::map<int, double> rmin;
  double vmax = 0.0;
  for (const auto& sp : s.spheres) {
    auto [it, ins] = rmin.try_emplace(sp.material, sp.radius_m);
    if (!ins) it->second = std::min(it->second, sp.radius_m);
    vmax = std::max(vmax, sp.velocity_m_s.norm() + sp.angular_velocity_rad_s.norm() * sp.radius_m);
  }
  vmax += s.gravity_m_s2.norm() * s.time.duration_s;
  vmax = std::max(vmax, 1e-6);
  rep.approach_speed_m_s = 2.0 * vmax;
  rep.rayleigh_time_s = std::numeric_limits<double>::infinity();
  rep.contact_time_s = std::numeric_limits<double>::infinity();
  double contact_bound = std::numeric_limits<double>::infinity();
  const ContactLawEntry* law = nullptr;  // the scenario's contact law, asked for its time scales
  auto consider = [&](const Material& a, const Material& b, const PairProperties& p, double r_eff, double m_eff, double v) {
    if (law == nullptr) {
      const int i = s.laws.contact->index_of(s.contact_law);
      if (i < 0) throw std::invalid_argument("no contact law '" + s.contact_law + "' in the registry");
      law = &s.laws.contact->at(i);
    }
    const ContactTimeScales t = law->time_scales(law->coefficients(a, b, p), r_eff, m_eff, v);
    rep.contact_time_s = std::min(rep.contact_time_s, t.duration_s);
    contact_bound = std::min(contact_bound, 2.0 * std::sqrt(m_eff / t.max_stiffness_n_m));  // velocity Verlet: dt < 2/omega
  };
  for (const auto& [ma, ra] : rmin) {
    const Material& a = s.materials[ma];
    rep.rayleigh_time_s = std::min(rep.rayleigh_time_s, rayleigh_time(ra, a.density_kg_m3, a.shear_modulus_pa, a.poisson_ratio));
    const double mass_a = a.density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * ra * ra * ra;
    for (const auto& [mb, rb] : rmin) {
      const PairProperties* p = s.pair(ma, mb);
      if (p == nullptr) continue;
      const Material& b = s.materials[mb];
      const double mass_b = b.density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * rb * rb * rb;
      consider(a, b, *p, ra * rb / (ra + rb), mass_a * mass_b / (mass_a + mass_b), 2.0 * vmax);
    }
    for (const auto& w : s.walls) {
      const PairProperties* p = s.pair(ma, w.material);
      if (p == nullptr) continue;
      consider(a, s.materials[w.material], *p, ra, mass_a, vmax + w.velocity_m_s.norm());  // a moving wall's speed adds
    }
  }
  rep.bond_bound_s = bond_time_step_bound(s);
  rep.bond_network_bound_s = bond_network_time_step_bound(s);
  rep.stability_bound_s = std::min({rep.rayleigh_time_s, contact_bound, rep.bond_network_bound_s});
  if (s.time.step_s) {
    rep.automatic = false;
    rep.step_s = *s.time.step_s;
    if (rep.step_s > rep.stability_bound_s)
      throw InputError(s.time.step_line > 0 ? s.source_file : std::string("--set"), s.time.step_line, "time.step_s",
                       fmt::format("expected a step below the stability bound {:.4g} s (Rayleigh time {:.4g} s, "
                                   "contact time {:.4g} s at {:.4g} m/s, bonds {:.4g} s), got {:.4g} s",
                                   rep.stability_bound_s, rep.rayleigh_time_s, rep.contact_time_s,
                                   rep.approach_speed_m_s, rep.bond_network_bound_s, rep.step_s));
  } else {
    rep.step_s = std::min({s.time.safety_factor * rep.rayleigh_time_s, rep.contact_time_s / s.time.steps_per_contact,
                           s.time.bond_safety_factor ? *s.time.bond_safety_factor * rep.bond_network_bound_s
                                                     : s.time.safety_factor * rep.bond_bound_s});
  }
  return rep;
}

}  // namespace crushlab::sim
