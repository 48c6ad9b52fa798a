// Running a material test (material_test.hpp): the loading curve, its macro values, the quasi-static
// check, and the run directory.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "crushlab/core/atomic_write.hpp"
#include "crushlab/core/run_dir.hpp"
#include "crushlab/core/error.hpp"
#include "crushlab/core/gnuplot.hpp"
#include "crushlab/sim/engine/simulation.hpp"
#include "crushlab/sim/engine/timestep.hpp"
#include "crushlab/sim/material/material_test.hpp"

namespace crushlab::sim {

namespace {

// The specimen's own strains (ucs), as strain gauges over its middle half: the least-squares slope
// of the axial displacement against the axial position, and the mean radial displacement per radius
// (rigid motion removed).
struct Gauge {
  std::vector<int> slots;
  std::vector<double> x0, y0, z0;
  void init(const Scenario& s, const Simulation& sim, double half_length_m) {
    for (size_t i = 0; i < s.spheres.size(); ++i) {
      const Eigen::Vector3d& p = s.spheres[i].position_m;
      if (std::abs(p.z()) > 0.5 * half_length_m) continue;
      slots.push_back(sim.slot_of(static_cast<int>(i)));
      x0.push_back(p.x()); y0.push_back(p.y()); z0.push_back(p.z());
    }
  }
  void strains(const Simulation& sim, double& axial, double& lateral) const {
    const State& st = sim.state();
    const size_t n = slots.size();
    double mz = 0, uz = 0, ux = 0, uy = 0, mx = 0, my = 0;
    for (size_t k = 0; k < n; ++k) {
      mz += z0[k]; mx += x0[k]; my += y0[k];
      uz += st.z[slots[k]] - z0[k]; ux += st.x[slots[k]] - x0[k]; uy += st.y[slots[k]] - y0[k];
    }
    mz /= n; uz /= n; ux /= n; uy /= n; mx /= n; my /= n;
    double szz = 0, sz2 = 0, srr = 0, sr2 = 0;
    for (size_t k = 0; k < n; ++k) {
      const double dz = z0[k] - mz, dx = x0[k] - mx, dy = y0[k] - my;
      szz += (st.z[slots[k]] - z0[k] - uz) * dz;
      sz2 += dz * dz;
      srr += (st.x[slots[k]] - x0[k] - ux) * dx + (st.y[slots[k]] - y0[k] - uy) * dy;
      sr2 += dx * dx + dy * dy;
    }
    axial = sz2 > 0 ? -szz / sz2 : 0.0;    // compressive strain > 0
    lateral = sr2 > 0 ? srr / sr2 : 0.0;   // expansion > 0
  }
};

double stress_of(const MaterialTestSpec& t, double force_n) {
  switch (t.kind) {
    case MaterialTestKind::Ucs:
    case MaterialTestKind::Tension:
    case MaterialTestKind::Shpb: return force_n / (0.25 * std::numbers::pi * t.diameter_m * t.diameter_m);
    case MaterialTestKind::Brazilian: return 2.0 * force_n / (std::numbers::pi * t.diameter_m * t.length_m);  // ISRM 1978
    case MaterialTestKind::Platen: {  // Hiramatsu & Oka 1966, d the sphere's diameter
      const double d = t.material.particle.spec.diameter_m;
      return 2.8 * force_n / (std::numbers::pi * d * d);
    }
  }
  return 0.0;
}

// The tension test's grips (the fixed sub-spheres): their slots, driven velocity and side.
struct Grips {
  std::vector<int> spheres, slots;
  std::vector<Eigen::Vector3d> velocity_m_s;  // at full speed
  std::vector<int> top;                       // 1: the top grip, 0: the bottom one
  void init(const Scenario& s, const Simulation& sim) {
    for (size_t i = 0; i < s.spheres.size(); ++i) {
      if (!s.spheres[i].fixed) continue;
      spheres.push_back(static_cast<int>(i));
      slots.push_back(sim.slot_of(static_cast<int>(i)));
      velocity_m_s.push_back(s.spheres[i].velocity_m_s);
      top.push_back(s.spheres[i].velocity_m_s.z() > 0.0);
    }
  }
  // The grips at a share of their speed (the ramp).
  void drive(Simulation& sim, double share) const {
    for (size_t k = 0; k < spheres.size(); ++k) sim.set_fixed_velocity(spheres[k], share * velocity_m_s[k]);
  }
  // The specimen's pull on each grip (N, > 0 in tension): near = top, far = bottom.
  void forces(const Simulation& sim, double& near_n, double& far_n) const {
    const State& st = sim.state();
    near_n = far_n = 0.0;
    for (size_t k = 0; k < slots.size(); ++k) (top[k] ? near_n : far_n) += top[k] ? -st.fz[slots[k]] : st.fz[slots[k]];
  }
  // Their separation's change (m): the top grip's displacement less the bottom's.
  double travel_m(const Simulation& sim, const Scenario& s) const {
    const State& st = sim.state();
    double up = 0.0, down = 0.0;
    int nu = 0, nd = 0;
    for (size_t k = 0; k < slots.size(); ++k) {
      const double dz = st.z[slots[k]] - s.spheres[spheres[k]].position_m.z();
      if (top[k]) { up += dz; ++nu; } else { down += dz; ++nd; }
    }
    return (nu ? up / nu : 0.0) - (nd ? down / nd : 0.0);
  }
};

// Least-squares slope of y on x over the rows `rows`.
double slope(const std::vector<double>& x, const std::vector<double>& y, const std::vector<size_t>& rows) {
  double mx = 0, my = 0;
  for (size_t k : rows) { mx += x[k]; my += y[k]; }
  mx /= rows.size(); my /= rows.size();
  double sxy = 0, sxx = 0;
  for (size_t k : rows) { sxy += (x[k] - mx) * (y[k] - my); sxx += (x[k] - mx) * (x[k] - mx); }
  return sxx > 0 ? sxy / sxx : std::nan("");
}

}  // namespace

std::string material_curve_csv(const MaterialCurve& c) {
  std::string s = "t_s,platen_strain,axial_strain,lateral_strain,force_n,stress_pa,bonds_broken,force_near_n,force_far_n\n";
  for (size_t k = 0; k < c.t_s.size(); ++k)
    s += fmt::format("{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{},{:.9g},{:.9g}\n", c.t_s[k], c.platen_strain[k], c.axial_strain[k], c.lateral_strain[k],
                     c.force_n[k], c.stress_pa[k], c.bonds_broken[k], c.force_near_n[k], c.force_far_n[k]);
  return s;
}

MaterialCurve load_specimen(const MaterialTestSpec& t, double speed_m_s, int threads,
                            const std::function<bool(const MaterialTestProgress&)>& progress, PackCache* packs) {
  return load_specimen(t, material_test_scenario(t, speed_m_s, packs), threads, progress);
}

MaterialCurve load_specimen(const MaterialTestSpec& t, const Scenario& s, int threads,
                            const std::function<bool(const MaterialTestProgress&)>& progress) {
  const TimeStepReport ts = choose_time_step(s);
  Simulation sim(s, ts.step_s, threads);
  // Specimen length along the load: between the platens' faces at t = 0, less the two gaps.
  double lo = 1e300, hi = -1e300;
  for (const auto& sp : s.spheres) {
    lo = std::min(lo, sp.position_m.z() - sp.radius_m);
    hi = std::max(hi, sp.position_m.z() + sp.radius_m);
  }
  const double length = hi - lo;
  const bool tension = t.kind == MaterialTestKind::Tension;
  const bool gauged = t.kind == MaterialTestKind::Ucs || tension || t.kind == MaterialTestKind::Shpb;
  Gauge gauge;
  if (gauged) gauge.init(s, sim, 0.5 * length);
  Grips grips;
  double driven = 1.0;  // tension: the share of the grips' speed they are driven at
  if (tension) {
    grips.init(s, sim);
    if (t.ramp_s > 0.0) grips.drive(sim, driven = 0.0);
  }
  const double t_end = s.time.duration_s;
  const long every = std::max(1L, std::lround(t_end / t.samples / ts.step_s));
  MaterialCurve c;
  double peak = 0.0, near_peak = 0.0;
  size_t peak_at = 0;
  const int bottom = 0, top = 1;
  for (;;) {
    if (tension && driven < 1.0)  // a staircase ramp, one stair per sample, up to the full speed (however long a sample)
      grips.drive(sim, driven = sim.time_s() < t.ramp_s ? std::min(1.0, (sim.time_s() + 0.5 * every * ts.step_s) / t.ramp_s) : 1.0);
    sim.run_steps(every);
    double strain = 0.0, near = 0.0, far = 0.0;
    if (tension) {
      strain = grips.travel_m(sim, s) / (length - 2.0 * t.grip_length_m);
      grips.forces(sim, near, far);
    } else {
      const double travel = sim.wall_offset_m(bottom).z() - sim.wall_offset_m(top).z();
      strain = (travel - (t.kind == MaterialTestKind::Shpb ? 1.0 : 2.0) * t.gap_m) / length;  // shpb: only the near platen starts clear
      near = sim.wall_force_n(top).z();
      far = -sim.wall_force_n(bottom).z();
    }
    const double force = t.kind == MaterialTestKind::Shpb ? far : 0.5 * (near + far);
    double axial = strain, lateral = 0.0;
    if (gauged) gauge.strains(sim, axial, lateral);
    if (tension) {  // extension and contraction > 0
      axial = -axial;
      lateral = -lateral;
    }
    c.t_s.push_back(sim.time_s());
    c.platen_strain.push_back(strain);
    c.axial_strain.push_back(axial);
    c.lateral_strain.push_back(lateral);
    c.force_n.push_back(force);
    c.force_near_n.push_back(near);
    c.force_far_n.push_back(far);
    const double stress = stress_of(t, force);
    c.stress_pa.push_back(stress);
    c.bonds_broken.push_back(sim.bonds_broken());
    // shpb: the peak counts once the near platen loads the specimen (before, the far platen reads only
    // the packing's residual overlaps relaxing onto it), and a failure unloads both ends (the far end
    // alone can fall while the wave is still on its way).
    const bool shpb = t.kind == MaterialTestKind::Shpb;
    if ((!shpb || near > 0.0) && stress > peak) { peak = stress; peak_at = c.t_s.size() - 1; }
    near_peak = std::max(near_peak, near);
    // A drop with no bond broken is no failure (start-up vibration of the packing's residual overlaps).
    const bool dropped = peak > 0.0 && c.t_s.size() - 1 > peak_at && stress < t.stop_below_peak * peak && c.bonds_broken.back() > 0 &&
                         (!shpb || near < t.stop_below_peak * near_peak);
    if (progress && !progress({strain, std::clamp(strain / t.max_strain, 0.0, 1.0), 1})) {
      c.complete = false;
      break;
    }
    if (dropped || strain >= t.max_strain) break;
  }
  for (const BondBreak& b : sim.bond_breaks()) (b.mode == BondBreakMode::TensionBending ? c.broken_tension : c.broken_shear) += 1;
  return c;
}

nlohmann::json material_macro_values(const MaterialTestSpec& t, const MaterialCurve& c) {
  nlohmann::json j;
  size_t at = 0;
  for (size_t k = 0; k < c.stress_pa.size(); ++k)
    if (c.stress_pa[k] > c.stress_pa[at]) at = k;
  const double peak = c.stress_pa.empty() ? 0.0 : c.stress_pa[at];
  j["peak_stress_pa"] = peak;
  j["peak_force_n"] = c.force_n.empty() ? 0.0 : c.force_n[at];
  j["platen_strain_at_peak"] = c.platen_strain.empty() ? 0.0 : c.platen_strain[at];
  j["peak_is_last_row"] = at + 1 == c.stress_pa.size();  // no drop seen: the peak may lie beyond max_strain
  const char* what = t.kind == MaterialTestKind::Ucs         ? "ucs_pa"
                     : t.kind == MaterialTestKind::Brazilian ? "tensile_strength_pa"
                     : t.kind == MaterialTestKind::Tension   ? "direct_tensile_strength_pa"
                     : t.kind == MaterialTestKind::Shpb      ? "dynamic_strength_pa"
                                                             : "platen_strength_pa";
  j[what] = peak;
  if (t.kind == MaterialTestKind::Shpb && !c.t_s.empty()) {  // SHPB: the two ends at the peak, the rate at failure
    const double fn = c.force_near_n[at], ff = c.force_far_n[at];
    j["equilibrium_ratio_at_peak"] = fn + ff > 0.0 ? 2.0 * std::abs(fn - ff) / (fn + ff) : std::nan("");
    j["near_end_stress_at_peak_pa"] = stress_of(t, fn);
    std::vector<size_t> pre;  // pre-peak rows from 50 % of the peak
    for (size_t k = 0; k <= at; ++k)
      if (c.stress_pa[k] >= 0.5 * peak) pre.push_back(k);
    // As the bars measure it (the ends' relative speed over L), and as the middle half's gauge sees it.
    j["strain_rate_at_failure_s"] = pre.size() >= 2 ? slope(c.t_s, c.platen_strain, pre) : std::nan("");
    j["gauge_strain_rate_at_failure_s"] = pre.size() >= 2 ? slope(c.t_s, c.axial_strain, pre) : std::nan("");
  }
  if (t.kind != MaterialTestKind::Ucs && t.kind != MaterialTestKind::Tension) return j;
  // The loading branch's rows between 30 % and 70 % of the peak: from the first at 30 % to the first
  // past 70 % after it. A specimen that softens by less than stop_below_peak and hardens again to a
  // higher peak comes back through the band after its first failure; those rows are no modulus (ISRM
  // 1979: E on the rising part of the curve).
  std::vector<size_t> rows;
  size_t k = 0;
  while (k <= at && k < c.stress_pa.size() && c.stress_pa[k] < 0.3 * peak) ++k;
  for (; k <= at && k < c.stress_pa.size() && c.stress_pa[k] <= 0.7 * peak; ++k)
    if (c.stress_pa[k] >= 0.3 * peak) rows.push_back(k);
  if (rows.size() < 3) {
    j["young_modulus_pa"] = nullptr;
    j["poisson_ratio"] = nullptr;
    j["note"] = fmt::format("only {} rows between 30 % and 70 % of the peak: raise loading.samples", rows.size());
    return j;
  }
  j["young_modulus_pa"] = slope(c.axial_strain, c.stress_pa, rows);
  j["young_modulus_platen_strain_pa"] = slope(c.platen_strain, c.stress_pa, rows);
  j["poisson_ratio"] = slope(c.axial_strain, c.lateral_strain, rows);
  j["modulus_rows"] = rows.size();
  return j;
}

MaterialTestResult run_material_test(const MaterialTestSpec& t, const MaterialTestOptions& opt) {
  namespace fs = std::filesystem;
  const Scenario s = material_test_scenario(t, t.platen_speed_m_s);  // refuses bad set-ups: nothing written yet
  const TimeStepReport ts = choose_time_step(s);
  core::prepare_out_dir(opt.out_dir, false);  // new or empty (core/run_dir.hpp), as every command's output folder
  write_file_atomic(opt.out_dir / "run.status", "running\n");
  MaterialTestResult res;
  const auto t0 = std::chrono::steady_clock::now();
  auto pass = [&](int p) {
    return [&opt, p](const MaterialTestProgress& q) { return !opt.progress || opt.progress({q.strain, q.fraction, p}); };
  };
  if (t.kind == MaterialTestKind::Shpb) {
    run_shpb_series(t, opt, res);  // every rate, the static reference, without the rate law
  } else {
    res.curve = load_specimen(t, s, opt.threads, pass(1));
    res.complete = res.curve.complete;
  }
  if (res.complete && t.quasi_static_check) {
    res.half_speed = load_specimen(t, with_platen_speed(s, t, 0.5 * t.platen_speed_m_s), opt.threads, pass(2));
    res.complete = res.half_speed.complete;
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json& j = res.summary;
  j["schema"] = 1;
  j["test"] = material_test_name(t.kind);
  j["name"] = t.name;
  j["status"] = res.complete ? "complete" : "interrupted";
  j["material_from"] = t.material.source_file;
  j["seed"] = t.seed;
  const long nb = static_cast<long>(s.bonds.size());
  j["specimen"] = {{"spheres", s.spheres.size()}, {"bonds", nb}, {"coordination", 2.0 * nb / s.spheres.size()},
                   {"packing", t.cubic ? "cubic" : "random"}};
  if (t.kind != MaterialTestKind::Platen) {
    j["specimen"]["diameter_m"] = t.diameter_m;
    j["specimen"][t.kind == MaterialTestKind::Brazilian ? "thickness_m" : "length_m"] = t.length_m;
    if (t.kind == MaterialTestKind::Tension) {
      long gripped = 0;
      for (const auto& sp : s.spheres) gripped += sp.fixed;
      j["specimen"]["grip_length_m"] = t.grip_length_m;
      j["specimen"]["gripped_spheres"] = gripped;
    }
  } else {
    j["specimen"]["diameter_m"] = t.material.particle.spec.diameter_m;
  }
  j["loading"] = {{t.kind == MaterialTestKind::Tension ? "grip_speed_m_s" : "platen_speed_m_s", t.platen_speed_m_s}, {"ramp_s", t.ramp_s}, {"stop_below_peak", t.stop_below_peak},
                  {"max_strain", t.max_strain}, {"time_step_s", ts.step_s}, {"bond_bound_s", ts.bond_bound_s},
                  {"rayleigh_time_s", ts.rayleigh_time_s}};
  if (t.physical_rate_s > 0.0 && t.kind != MaterialTestKind::Shpb)
    j["loading"]["physical_rate_s"] = t.physical_rate_s;  // the lab's rate: the rate law sees bond rates x physical / simulated
  j["macro"] = material_macro_values(t, res.curve);
  j["curve"] = {{"rows", res.curve.t_s.size()}, {"file", "stress_strain.csv"}, {"bonds_broken_at_end", res.curve.broken_tension + res.curve.broken_shear},
                {"broken_in_tension_bending", res.curve.broken_tension}, {"broken_in_shear_twist", res.curve.broken_shear}};
  if (t.quasi_static_check && res.complete) {
    const nlohmann::json half = material_macro_values(t, res.half_speed);
    const double p1 = j["macro"]["peak_stress_pa"].get<double>(), p2 = half["peak_stress_pa"].get<double>();
    const double change = p1 > 0.0 ? std::abs(p2 - p1) / p1 : 0.0;
    j["quasi_static"] = {{"half_speed_m_s", 0.5 * t.platen_speed_m_s}, {"half_speed_peak_stress_pa", p2}, {"peak_change", change},
                         {"limit", 0.03}, {"quasi_static", change < 0.03}, {"half_speed_macro", half},
                         {"statement", fmt::format("halving the {} speed changed the peak stress by {:.2f} % ({} the 3 % limit)", t.kind == MaterialTestKind::Tension ? "grip" : "platen", 100.0 * change,
                                                   change < 0.03 ? "within" : "OUTSIDE")}};
    write_file_atomic(opt.out_dir / "stress_strain_half_speed.csv", material_curve_csv(res.half_speed));
  } else {
    j["quasi_static"] = {{"checked", false}};
  }
  j["performance"] = {{"wall_s", wall_s}, {"threads", opt.threads}};
  write_file_atomic(opt.out_dir / "stress_strain.csv", material_curve_csv(res.curve));
  // The plot: stress against strain (gnuplot; script and data beside the PNG).
  const bool ucs = t.kind == MaterialTestKind::Ucs || t.kind == MaterialTestKind::Tension;
  std::string gp = fmt::format(
      "set terminal pngcairo size 900,600\nset output 'stress_strain.png'\nset datafile separator ','\n"
      "set xlabel '{}'\nset ylabel 'stress (MPa)'\nset grid\nset key left top\n"
      "set title '{} test: {} (peak {:.3g} MPa)' noenhanced\nplot 'stress_strain.csv' every ::1 using ($2*100):($6/1e6) with lines lw 2 title '{} strain'",
      "strain (%)", material_test_name(t.kind), t.name, 1e-6 * j["macro"]["peak_stress_pa"].get<double>(),
      t.kind == MaterialTestKind::Tension ? "grip" : "platen");
  if (ucs) gp += ", '' every ::1 using ($3*100):($6/1e6) with lines title 'axial gauge strain', '' every ::1 using (-$4*100):($6/1e6) with lines title 'lateral gauge strain (negated)'";
  if (t.kind == MaterialTestKind::Shpb) gp += ", '' every ::1 using ($3*100):($6/1e6) with lines title 'axial gauge strain', '' every ::1 using ($2*100):($8/(0.25*pi*"
                                              + fmt::format("{:.9g}", t.diameter_m * t.diameter_m) + ")/1e6) with lines dt 3 title 'near end (platen strain)'";
  if (j["quasi_static"].contains("peak_change")) gp += ", 'stress_strain_half_speed.csv' every ::1 using ($2*100):($6/1e6) with lines dt 2 title 'half speed'";
  write_file_atomic(opt.out_dir / "stress_strain.gp", gp + "\n");
  j["plot"] = core::draw_gnuplot(opt.out_dir, "stress_strain") ? "stress_strain.png" : "";
  write_json_atomic(opt.out_dir / "summary.json", j);
  write_file_atomic(opt.out_dir / "run.status", res.complete ? "complete\n" : "interrupted\n");
  return res;
}

}  // namespace crushlab::sim
