#include "crushlab/sim/analysis/comminution.hpp"

#include <cmath>

namespace crushlab::sim {

BreakageRecord breakage_record(const Scenario& s, const Simulation& sim, const std::vector<Fragment>& fragments) {
  BreakageRecord r;
  r.feed_diameter_m = s.particle.spec.diameter_m;
  const State& st = sim.state();
  for (size_t f = 0; f < fragments.size(); ++f) {
    r.fragments.push_back({fragments[f].sieve_size_m, fragments[f].mass_kg});
    for (int q : fragments[f].spheres) {
      const double e = sim.wall_loading_energy_j(q);
      if (e <= 0.0) continue;
      const int slot = sim.slot_of(q);
      r.loaded.push_back({static_cast<int>(f), st.mass[slot], 2.0 * st.radius[slot], e});
    }
  }
  return r;
}

void comminute(const BreakageRecord& r, const ComminutionEffect& e, std::vector<SizedMass>& pieces, std::vector<Progeny>& fines) {
  pieces = r.fragments;
  fines.clear();
  if (!e.on) return;
  std::vector<double> lost(r.fragments.size(), 0.0);
  const double alpha = progeny_exponent(e);
  for (const auto& q : r.loaded) {
    const double phi = comminuted_share(e, q.energy_j / q.mass_kg);  // Narayanan & Whiten 1988 form
    if (phi <= 0.0) continue;
    lost[q.fragment] += phi * q.mass_kg;
    fines.push_back({q.diameter_m, phi * q.mass_kg, alpha});
  }
  for (size_t f = 0; f < pieces.size(); ++f) {
    if (lost[f] <= 0.0) continue;
    const double keep = std::max(0.0, 1.0 - lost[f] / pieces[f].mass_kg);
    pieces[f].mass_kg *= keep;
    pieces[f].sieve_size_m *= std::cbrt(keep);  // the same shape, less mass
  }
}

SieveAnalysis sieve_analysis(const BreakageRecord& r, const ComminutionEffect& e, double pieces_threshold_mm) {
  std::vector<SizedMass> pieces;
  std::vector<Progeny> fines;
  comminute(r, e, pieces, fines);
  std::vector<SizedMass> kept;
  for (const auto& p : pieces)
    if (p.mass_kg > 0.0) kept.push_back(p);
  return sieve_analysis(kept, fines, r.feed_diameter_m, pieces_threshold_mm);
}

nlohmann::json to_json(const BreakageRecord& r) {
  std::vector<double> fs, fm, lm, ld, le;
  std::vector<int> lf;
  for (const auto& f : r.fragments) {
    fs.push_back(f.sieve_size_m);
    fm.push_back(f.mass_kg);
  }
  for (const auto& q : r.loaded) {
    lf.push_back(q.fragment);
    lm.push_back(q.mass_kg);
    ld.push_back(q.diameter_m);
    le.push_back(q.energy_j);
  }
  return {{"feed_diameter_m", r.feed_diameter_m},
          {"fragment_sieve_size_m", fs},
          {"fragment_mass_kg", fm},
          {"loaded_fragment", lf},
          {"loaded_mass_kg", lm},
          {"loaded_diameter_m", ld},
          {"loaded_energy_j", le}};
}

BreakageRecord breakage_record_from_json(const nlohmann::json& j) {
  BreakageRecord r;
  r.feed_diameter_m = j.at("feed_diameter_m").get<double>();
  const auto fs = j.at("fragment_sieve_size_m").get<std::vector<double>>(), fm = j.at("fragment_mass_kg").get<std::vector<double>>();
  for (size_t k = 0; k < fs.size(); ++k) r.fragments.push_back({fs[k], fm[k]});
  const auto lf = j.at("loaded_fragment").get<std::vector<int>>();
  const auto lm = j.at("loaded_mass_kg").get<std::vector<double>>(), ld = j.at("loaded_diameter_m").get<std::vector<double>>(),
             le = j.at("loaded_energy_j").get<std::vector<double>>();
  for (size_t k = 0; k < lf.size(); ++k) r.loaded.push_back({lf[k], lm[k], ld[k], le[k]});
  return r;
}

}  // namespace crushlab::sim
