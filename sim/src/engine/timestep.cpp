#include "crushlab/sim/engine/timestep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>

#include "crushlab/core/error.hpp"
#include "crushlab/sim/contact/hertz_mindlin.hpp"
#include "crushlab/sim/bond/parallel_bond.hpp"

namespace crushlab::sim {

double rayleigh_time(double radius_m, double density_kg_m3, double shear_modulus_pa, double poisson_ratio) {
  return std::numbers::pi * radius_m * std::sqrt(density_kg_m3 / shear_modulus_pa) / (0.1631 * poisson_ratio + 0.8766);
}

double hertz_contact_time(double e_star, double r_eff, double m_eff, double v) {
  return 2.868 * std::pow(m_eff * m_eff / (r_eff * e_star * e_star * v), 0.2);
}

double hertz_max_overlap(double e_star, double r_eff, double m_eff, double v) {
  return std::pow(15.0 * m_eff * v * v / (16.0 * e_star * std::sqrt(r_eff)), 0.4);
}

double bond_time_step_bound(const Scenario& s) {
  // Each sphere with its bonds as springs in parallel: translational stiffness sum(k_n + k_t),
  // rotational sum(S_n J/2 + S_t J + k_t arm^2); dt < 2/omega for velocity Verlet.
  const size_t n = s.spheres.size();
  std::vector<double> kt(n, 0.0), kr(n, 0.0);
  for (const auto& b : s.bonds) {
    const BondClass& c = s.bond_classes[b.bond_class];
    const double a = ParallelBond::area(c), j = ParallelBond::polar(c);
    const double k_n = c.normal_stiffness_n_m3 * a, k_s = c.shear_stiffness_n_m3 * a;
    for (int end : {b.a, b.b}) {
      const double arm = s.spheres[end].radius_m;
      kt[end] += k_n + k_s;
      kr[end] += c.normal_stiffness_n_m3 * 0.5 * j + c.shear_stiffness_n_m3 * j + k_s * arm * arm;
    }
  }
  double omega = 0.0;
  for (size_t i = 0; i < n; ++i) {
    if (kt[i] == 0.0 || s.spheres[i].fixed) continue;
    const double r = s.spheres[i].radius_m;
    const double m = s.materials[s.spheres[i].material].density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    omega = std::max({omega, std::sqrt(kt[i] / m), std::sqrt(kr[i] / (0.4 * m * r * r))});
  }
  return omega > 0.0 ? 2.0 / omega : std::numeric_limits<double>::infinity();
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
  rep.hertz_contact_time_s = std::numeric_limits<double>::infinity();
  double contact_bound = std::numeric_limits<double>::infinity();
  auto consider = [&](const HertzMindlinCoefficients& c, double r_eff, double m_eff, double v) {
    rep.hertz_contact_time_s = std::min(rep.hertz_contact_time_s, hertz_contact_time(c.e_star_pa, r_eff, m_eff, v));
    const double dmax = hertz_max_overlap(c.e_star_pa, r_eff, m_eff, v);
    const double kmax = 2.0 * c.e_star_pa * std::sqrt(r_eff * dmax);
    contact_bound = std::min(contact_bound, 2.0 * std::sqrt(m_eff / kmax));  // velocity Verlet: dt < 2/omega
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
      consider(HertzMindlin::coefficients(a, b, *p), ra * rb / (ra + rb), mass_a * mass_b / (mass_a + mass_b), 2.0 * vmax);
    }
    for (const auto& w : s.walls) {
      const PairProperties* p = s.pair(ma, w.material);
      if (p == nullptr) continue;
      consider(HertzMindlin::coefficients(a, s.materials[w.material], *p), ra, mass_a, vmax);
    }
  }
  rep.bond_bound_s = bond_time_step_bound(s);
  rep.stability_bound_s = std::min({rep.rayleigh_time_s, contact_bound, rep.bond_bound_s});
  if (s.time.step_s) {
    rep.automatic = false;
    rep.step_s = *s.time.step_s;
    if (rep.step_s > rep.stability_bound_s)
      throw InputError(s.time.step_line > 0 ? s.source_file : std::string("--set"), s.time.step_line, "time.step_s",
                       fmt::format("expected a step below the stability bound {:.4g} s (Rayleigh time {:.4g} s, "
                                   "Hertz contact time {:.4g} s at {:.4g} m/s, bonds {:.4g} s), got {:.4g} s",
                                   rep.stability_bound_s, rep.rayleigh_time_s, rep.hertz_contact_time_s,
                                   rep.approach_speed_m_s, rep.bond_bound_s, rep.step_s));
  } else {
    rep.step_s = std::min({s.time.safety_factor * rep.rayleigh_time_s, rep.hertz_contact_time_s / s.time.steps_per_contact,
                           s.time.safety_factor * rep.bond_bound_s});
  }
  return rep;
}

}  // namespace crushlab::sim
