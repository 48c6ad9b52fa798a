// The engine's bonds: storage order and incidence (BondSet), the per-step dispatch to each law's
// kernel (bond_kernel.hpp, chosen through the registry), and the break records.
#include <omp.h>

#include <algorithm>
#include <stdexcept>
#include <tuple>

#include "crushlab/sim/bond/bond_registry.hpp"
#include "engine.hpp"

namespace crushlab::sim {

void Engine::init_bonds() {
  const Scenario& s = sc_;
  const BondLawRegistry& laws = *s.laws.bond;
  BondSet& b = bonds_;
  const size_t n = s.spheres.size(), nb = s.bonds.size();
  std::vector<int> class_law(s.bond_classes.size());
  for (size_t c = 0; c < s.bond_classes.size(); ++c) {
    b.geometry.push_back(BondGeometry::of(s.bond_classes[c]));
    class_law[c] = laws.index_of(s.bond_classes[c].law);
    if (class_law[c] < 0) throw std::invalid_argument("bond class " + s.bond_classes[c].name + ": no bond law " + s.bond_classes[c].law);
    b.history_stride = std::max(b.history_stride, laws.at(class_law[c]).history_doubles);
  }
  // Storage order: by law, then (first slot, second slot) ascending.
  std::vector<std::tuple<int, int, int, int>> keyed(nb);
  for (size_t k = 0; k < nb; ++k) {
    int lo = slot_of_[s.bonds[k].a], hi = slot_of_[s.bonds[k].b];
    if (lo > hi) std::swap(lo, hi);
    keyed[k] = {class_law[s.bonds[k].bond_class], lo, hi, static_cast<int>(k)};
  }
  std::sort(keyed.begin(), keyed.end());
  b.first.resize(nb); b.second.resize(nb); b.cls.resize(nb); b.slot.resize(nb); b.scenario_index.resize(nb);
  for (size_t k = 0; k < nb; ++k) {
    const auto [law, lo, hi, scn] = keyed[k];
    b.first[k] = lo;
    b.second[k] = hi;
    b.scenario_index[k] = scn;
    b.slot[scn] = static_cast<int>(k);
    b.cls[k] = s.bonds[scn].bond_class;
    if (k == 0 || law != std::get<0>(keyed[k - 1])) {
      b.group_begin.push_back(static_cast<int>(k));
      b.group_law.push_back(&laws.at(law));
    }
  }
  b.group_begin.push_back(static_cast<int>(nb));
  for (const BondClass& c : s.bond_classes) b.per_bond_geometry = b.per_bond_geometry || c.radius_multiplier > 0.0;
  if (b.per_bond_geometry) {
    b.bond_geometry.resize(nb);
    for (size_t k = 0; k < nb; ++k)
      b.bond_geometry[k] = BondGeometry::of(s.bond_classes[b.cls[k]], st_.radius[b.first[k]], st_.radius[b.second[k]]);
  }
  if (s.effects.bond_flaws.on) {  // drawn in the scenario's bond order: the same whatever the storage
    const std::vector<double> f = bond_flaw_factors(s.effects.bond_flaws, s.seed, nb);
    b.flaw.resize(nb);
    for (size_t k = 0; k < nb; ++k) b.flaw[k] = f[b.scenario_index[k]];
  }
  if (s.effects.rate_strength.on && s.effects.rate_strength.averaging_time_s > 0.0) b.rate_avg.assign(nb, 0.0);
  b.intact.assign(nb, 1);
  b.state.assign(nb, BondForceState{});
  b.history.assign(nb * static_cast<size_t>(b.history_stride), 0.0);
  b.out.assign(nb, BondSet::Out{});
  for (auto* v : {&b.break_t, &b.break_x, &b.break_y, &b.break_z, &b.break_sigma, &b.break_tau}) v->assign(nb, 0.0);
  b.break_mode.assign(nb, 0);
  b.inc_offsets.assign(n + 1, 0);
  for (size_t k = 0; k < nb; ++k) {
    ++b.inc_offsets[b.first[k] + 1];
    ++b.inc_offsets[b.second[k] + 1];
  }
  for (size_t i = 0; i < n; ++i) b.inc_offsets[i + 1] += b.inc_offsets[i];
  b.inc.resize(2 * nb);
  std::vector<int> fill(b.inc_offsets.begin(), b.inc_offsets.end() - 1);
  for (size_t k = 0; k < nb; ++k) {
    b.inc[fill[b.first[k]]++] = static_cast<int>(2 * k);
    b.inc[fill[b.second[k]]++] = static_cast<int>(2 * k + 1);
  }
}

long Engine::bonds_broken() const {
  long c = 0;
  for (auto v : bonds_.intact) c += v == 0;
  return c;
}

std::vector<BondBreak> Engine::bond_breaks() const {
  const BondSet& b = bonds_;
  std::vector<BondBreak> out;
  for (size_t k = 0; k < b.size(); ++k) {
    if (b.intact[k]) continue;
    BondBreak r;
    r.t_s = b.break_t[k];
    r.bond = b.scenario_index[k];
    r.mode = static_cast<BondBreakMode>(b.break_mode[k]);
    r.x_m[0] = b.break_x[k]; r.x_m[1] = b.break_y[k]; r.x_m[2] = b.break_z[k];
    r.sigma_pa = b.break_sigma[k];
    r.tau_pa = b.break_tau[k];
    out.push_back(r);
  }
  std::sort(out.begin(), out.end(), [](const BondBreak& a, const BondBreak& c) {
    return a.t_s != c.t_s ? a.t_s < c.t_s : a.bond < c.bond;
  });
  return out;
}

// Called by every thread of the team: each law's kernel over the bonds of the thread's block in its
// group; no barrier (the caller's closes the force phase: the gather reads every record).
void Engine::bond_forces() {
  if (bonds_.size() == 0) return;
  const int t = omp_get_thread_num();
  const size_t stride = static_cast<size_t>(team_) + 1;
  const BondStepInput in{st_.x.data(), st_.y.data(), st_.z.data(), st_.vx.data(), st_.vy.data(), st_.vz.data(),
                         st_.wx.data(), st_.wy.data(), st_.wz.data(), st_.radius.data(), sc_.bond_classes.data(),
                         dt_, t_, &sc_.effects.rate_strength};
  for (size_t g = 0; g + 1 < bonds_.group_begin.size(); ++g)
    bonds_.group_law[g]->kernel(bonds_, in, bond_part_[g * stride + t], bond_part_[g * stride + t + 1]);
}

}  // namespace crushlab::sim
