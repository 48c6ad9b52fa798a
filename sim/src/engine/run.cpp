#include "crushlab/sim/engine/run.hpp"

#include "crushlab/sim/analysis/comminution.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <cmath>

#include "crushlab/sim/analysis/fragments.hpp"
#include "crushlab/core/atomic_write.hpp"
#include "crushlab/core/run_dir.hpp"
#include "crushlab/sim/engine/vtk.hpp"

namespace crushlab::sim {

namespace {

nlohmann::json vec(const double v[3]) { return nlohmann::json::array({v[0], v[1], v[2]}); }

nlohmann::json energies_json(const Energies& e) {
  return {{"kinetic_translational_j", e.kinetic_translational_j},
          {"kinetic_rotational_j", e.kinetic_rotational_j},
          {"elastic_normal_j", e.elastic_normal_j},
          {"gravitational_j", e.gravitational_j},
          {"bond_strain_j", e.bond_strain_j},
          {"total_j", e.total()}};
}

std::string probe_csv(const ProbeRecord& p) {
  std::string out =
      "t_s,overlap_m,normal_force_n,tangential_force_n,normal_velocity_m_s,tangential_velocity_m_s,friction_power_w,"
      "vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s,contact_points\n";
  for (const auto& s : p.samples)
    out += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{}\n",
                       s.t_s, s.overlap_m, s.normal_force_n, s.tangential_force_n, s.normal_velocity_m_s,
                       s.tangential_velocity_m_s, s.friction_power_w, s.v[0], s.v[1], s.v[2], s.w[0], s.w[1], s.w[2], s.contact_points);
  return out;
}

std::string final_state_csv(const Scenario& s, const State& st) {
  std::string out = "id,material,radius_m,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s\n";
  std::vector<size_t> slot(st.size());
  for (size_t i = 0; i < st.size(); ++i) slot[st.id[i]] = i;
  for (size_t o = 0; o < st.size(); ++o) {
    const size_t i = slot[o];
    out += fmt::format("{},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", o,
                       s.materials[st.material[i]].name, st.radius[i], st.x[i], st.y[i], st.z[i], st.vx[i], st.vy[i],
                       st.vz[i], st.wx[i], st.wy[i], st.wz[i]);
  }
  return out;
}

std::string csv_row(std::initializer_list<double> v) {
  std::string out;
  for (double x : v) {
    if (!out.empty()) out.push_back(',');
    out.append(fmt::format("{:.10g}", x));
  }
  out.push_back('\n');
  return out;
}

// The built cohesive particle (relative to its centre at t = 0): its spheres and bonds.
void write_particle(const Scenario& s, const std::filesystem::path& dir) {
  const CohesiveParticleInfo& info = s.particle;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int i = 0; i < info.sphere_count; ++i) c += s.spheres[info.first_sphere + i].position_m / info.sphere_count;
  std::string sp = "sphere,x_m,y_m,z_m,radius_m,part,type\n";
  for (int i = 0; i < info.sphere_count; ++i) {
    const SphereSpec& q = s.spheres[info.first_sphere + i];
    const Eigen::Vector3d p = q.position_m - c;
    sp += fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g},{},{}\n", info.first_sphere + i, p.x(), p.y(), p.z(), q.radius_m, q.part, q.type);
  }
  write_file_atomic(dir / "particle_spheres.csv", sp);
  std::string bd = "bond,sphere_a,sphere_b,class,crack\n";
  for (int b = 0; b < info.bond_count; ++b) {
    const BondSpec& q = s.bonds[info.first_bond + b];
    bd += fmt::format("{},{},{},{},{}\n", info.first_bond + b, q.a, q.b, s.bond_classes[q.bond_class].name,
                      s.spheres[q.a].part != s.spheres[q.b].part ? 1 : 0);
  }
  write_file_atomic(dir / "particle_bonds.csv", bd);
}

// Fragments, sieve analysis and broken bonds of the cohesive particle.
void write_fragment_outputs(const Scenario& s, const Simulation& sim, const std::filesystem::path& dir, bool with_record,
                            nlohmann::json& j) {
  const CohesiveParticleInfo& info = s.particle;
  const std::vector<Fragment> frags = find_fragments(s, sim);
  const BreakageRecord record = breakage_record(s, sim, frags);
  // The comminution effect turns part of the loaded sub-spheres into fines (off: the fragments as they are).
  const SieveAnalysis psd = sieve_analysis(record, s.effects.comminution);
  if (with_record) j["breakage_record"] = to_json(record);
  std::string fcsv =
      "id,spheres,mass_kg,volume_m3,equivalent_diameter_m,a_m,b_m,c_m,sieve_size_m,cx_m,cy_m,cz_m,vx_m_s,vy_m_s,vz_m_s\n";
  for (const Fragment& f : frags)
    fcsv += fmt::format("{},{},", f.id, f.spheres.size()) +
            csv_row({f.mass_kg, f.volume_m3, f.equivalent_diameter_m, f.a_m, f.b_m, f.c_m, f.sieve_size_m, f.centroid_m.x(),
                     f.centroid_m.y(), f.centroid_m.z(), f.velocity_m_s.x(), f.velocity_m_s.y(), f.velocity_m_s.z()});
  write_file_atomic(dir / "fragments.csv", fcsv);
  std::string pcsv = "sieve_mm,retained_mass_kg,retained_mass_fraction,cumulative_passing\n";
  for (size_t k = 0; k < psd.sieve_mm.size(); ++k)
    pcsv += csv_row({psd.sieve_mm[k], psd.retained_mass_kg[k], psd.retained_mass_fraction[k], psd.cumulative_passing[k]});
  write_file_atomic(dir / "psd.csv", pcsv);
  std::string bcsv = "t_s,bond,sphere_a,sphere_b,class,mode,x_m,y_m,z_m,sigma_pa,tau_pa\n";
  const std::vector<BondBreak> breaks = sim.bond_breaks();  // sorted once, used twice
  for (const BondBreak& b : breaks)
    bcsv += fmt::format("{:.10g},{},{},{},{},{},", b.t_s, b.bond, s.bonds[b.bond].a, s.bonds[b.bond].b,
                        s.bond_classes[s.bonds[b.bond].bond_class].name,
                        b.mode == BondBreakMode::TensionBending ? "tension_bending" : "shear_twist") +
            csv_row({b.x_m[0], b.x_m[1], b.x_m[2], b.sigma_pa, b.tau_pa});
  write_file_atomic(dir / "bonds_broken.csv", bcsv);
  double mass = 0.0;
  for (const Fragment& f : frags) mass += f.mass_kg;
  j["crushing_ratio"] = psd.crushing_ratio;
  j["sand_ratio"] = psd.sand_ratio;
  j["pieces"] = psd.pieces;
  j["pieces_threshold_mm"] = psd.pieces_threshold_mm;
  j["mean_size_mm"] = psd.mean_size_mm;
  j["mass_initial_kg"] = info.mass_kg;
  j["mass_fragments_kg"] = mass;
  j["fragments"] = frags.size();
  j["largest_fragment_mass_fraction"] = frags.empty() ? 0.0 : frags[0].mass_kg / mass;
  j["psd"] = {{"sieve_mm", psd.sieve_mm},
              {"retained_mass_fraction", psd.retained_mass_fraction},
              {"cumulative_passing", psd.cumulative_passing}};
  j["bonds_initial"] = info.bond_count;
  j["bonds_broken"] = sim.bonds_broken();
  long cracks = 0, tension = 0;
  for (const BondBreak& b : breaks) {
    cracks += s.bonds[b.bond].crack;
    tension += b.mode == BondBreakMode::TensionBending;
  }
  j["bonds_broken_crack"] = cracks;
  j["bonds_broken_tension_bending"] = tension;
  j["particle"] = {{"diameter_m", info.spec.diameter_m},
                   {"impact_speed_m_s", info.speed_m_s},
                   {"unit_impact_energy_j_m3", 0.5 * info.bulk_density_kg_m3 * info.speed_m_s * info.speed_m_s},
                   {"sub_spheres", info.sphere_count},
                   {"bonds", info.bond_count},
                   {"coordination", info.coordination},
                   {"crack_bonds", info.crack_bonds},
                   {"defect_bonds", info.defect_bonds},
                   {"solid_fraction", info.solid_fraction},
                   {"max_overlap_of_min_radius", info.max_overlap_rel},
                   {"sub_sphere_density_kg_m3", s.materials[info.sub_material].density_kg_m3},
                   {"packing_iterations", info.packing_iterations},
                   {"build_s", info.build_s}};
}

}  // namespace

nlohmann::json make_summary(const Scenario& s, const Simulation& sim, const TimeStepReport& ts, const Energies& e0,
                            bool with_bodies) {
  nlohmann::json j;
  j["schema"] = 1;
  j["crushlab_version"] = CRUSHLAB_VERSION;
  j["scenario"] = s.name;
  j["seed"] = s.seed;
  j["particles"] = s.spheres.size();
  j["walls"] = s.walls.size();
  j["time"] = {{"step_s", ts.step_s},
               {"step_automatic", ts.automatic},
               {"rayleigh_time_s", ts.rayleigh_time_s},
               {"hertz_contact_time_s", ts.contact_time_s},
               {"stability_bound_s", ts.stability_bound_s},
               {"bond_bound_s", std::isfinite(ts.bond_bound_s) ? nlohmann::json(ts.bond_bound_s) : nlohmann::json(nullptr)},
               {"bond_network_bound_s",
                std::isfinite(ts.bond_network_bound_s) ? nlohmann::json(ts.bond_network_bound_s) : nlohmann::json(nullptr)},
               {"approach_speed_assumed_m_s", ts.approach_speed_m_s},
               {"duration_s", s.time.duration_s},
               {"end_time_s", sim.time_s()},
               {"steps", sim.steps()}};
  j["neighbor"] = {{"skin_m", sim.skin_m()}, {"rebuilds", sim.neighbor_rebuilds()}, {"mesh_rebuilds", sim.mesh_rebuilds()},
                   {"pairs", sim.pair_count()},
                   {"active_contacts", sim.active_contacts()}};
  j["energies"] = {{"initial", energies_json(e0)}, {"final", energies_json(sim.energies())}};
  const State& st = sim.state();
  nlohmann::json bodies = nlohmann::json::array();
  if (with_bodies && st.size() <= 5000) {
    for (size_t o = 0; o < st.size(); ++o) {
      const size_t i = static_cast<size_t>(sim.slot_of(static_cast<int>(o)));
      bodies.push_back({{"id", o},
                        {"material", s.materials[st.material[i]].name},
                        {"radius_m", st.radius[i]},
                        {"mass_kg", st.mass[i]},
                        {"position_m", {st.x[i], st.y[i], st.z[i]}},
                        {"velocity_m_s", {st.vx[i], st.vy[i], st.vz[i]}},
                        {"angular_velocity_rad_s", {st.wx[i], st.wy[i], st.wz[i]}}});
    }
  }
  j["bodies"] = bodies;
  j["bodies_note"] = !with_bodies ? "not written (campaign run)" : st.size() <= 5000 ? "all bodies" : "more than 5000 bodies: see final_state.csv";
  nlohmann::json probes = nlohmann::json::object();
  for (const auto& p : sim.probes()) {
    const ProbeSummary& m = p.summary;
    probes[p.spec.name] = {{"sphere", p.spec.sphere},
                           {"other_sphere", p.spec.other_sphere},
                           {"wall", p.spec.wall},
                           {"contacts", m.contacts},
                           {"contact_start_s", m.contact_start_s},
                           {"contact_end_s", m.contact_end_s},
                           {"contact_duration_s", m.contact_duration_s},
                           {"max_overlap_m", m.max_overlap_m},
                           {"max_normal_force_n", m.max_normal_force_n},
                           {"max_contact_points", m.max_contact_points},
                           {"incident_velocity_m_s", vec(m.incident_velocity)},
                           {"incident_angular_velocity_rad_s", vec(m.incident_angular_velocity)},
                           {"rebounded", m.rebounded},
                           {"rebound_velocity_m_s", vec(m.rebound_velocity)},
                           {"rebound_angular_velocity_rad_s", vec(m.rebound_angular_velocity)},
                           {"contact_normal", vec(m.normal)},
                           {"rebound_angle_deg", m.rebound_angle_deg},
                           {"friction_work_j", m.friction_work_j},
                           {"max_friction_work_j", m.max_friction_work_j},
                           {"csv", "probe_" + p.spec.name + ".csv"}};
  }
  j["probes"] = probes;
  return j;
}

RunResult run_scenario(const Scenario& s, const RunOptions& opt) {
  const TimeStepReport ts = choose_time_step(s);  // may refuse the scenario: nothing written yet
  Simulation sim(s, ts.step_s, opt.threads);      // may refuse initial overlaps: nothing written yet
  core::prepare_out_dir(opt.out_dir, opt.replace_outputs);
  write_file_atomic(opt.out_dir / "run.status", "running\n");
  write_file_atomic(opt.out_dir / "scenario.yaml", s.resolved_yaml);
  if (s.particle.present && !opt.light) write_particle(s, opt.out_dir);

  const Energies e0 = sim.energies();
  const long total = std::max(1L, static_cast<long>(std::ceil(s.time.duration_s / ts.step_s - 1e-9)));
  const long energy_every = std::max(1L, total / s.output.energy_samples);
  const long progress_every = std::clamp(total / 200, 1L, 2000L);  // also the latency of a stop request
  std::string energy =
      "t_s,kinetic_translational_j,kinetic_rotational_j,elastic_normal_j,gravitational_j,bond_strain_j,total_j,dissipated_j\n";
  auto energy_row = [&] {  // dissipated: what the mechanical energy lost (damping, friction, broken bonds' strain)
    const Energies e = sim.energies();
    energy += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", sim.time_s(), e.kinetic_translational_j,
                          e.kinetic_rotational_j, e.elastic_normal_j, e.gravitational_j, e.bond_strain_j, e.total(),
                          e0.total() - e.total());
  };
  energy_row();
  bool complete = true;
  std::string end_reason = "duration";
  const auto t0 = std::chrono::steady_clock::now();
  double loop_s = 0.0;
  const CohesiveParticleInfo& info = s.particle;
  const long settle_every = info.present ? std::max(1L, static_cast<long>(info.settle_check_s / ts.step_s)) : 0;
  const double contact_time = info.present && info.speed_m_s > 0.0 ? info.gap_m / info.speed_m_s : 0.0;
  double last_break = 0.0;
  long broken_seen = 0;
  // Advance in chunks between events (energy rows, progress, settle checks): the OpenMP team of a
  // chunk lives for all its steps.
  auto next_multiple = [](long k, long every) { return every > 0 ? (k / every + 1) * every : std::numeric_limits<long>::max(); };
  VtkSeries vtk(opt.out_dir);
  const long vtk_every = s.output.vtk_every_s > 0.0 ? std::max(1L, std::lround(s.output.vtk_every_s / ts.step_s)) : 0;
  std::vector<long> state_steps;  // first step at or after each requested time
  for (double t : s.output.state_times_s) state_steps.push_back(static_cast<long>(std::ceil(t / ts.step_s - 1e-9)));
  size_t next_state = 0;
  if (vtk_every > 0 || (!state_steps.empty() && state_steps[0] == 0)) vtk.write(s, sim);
  while (next_state < state_steps.size() && state_steps[next_state] == 0) ++next_state;
  for (long k = 0; k < total;) {
    long next = std::min({total, next_multiple(k, energy_every), next_multiple(k, progress_every),
                          next_multiple(k, settle_every), next_multiple(k, vtk_every)});
    if (next_state < state_steps.size()) next = std::min(next, state_steps[next_state]);
    sim.run_steps(next - k);
    k = next;
    bool stop = false;
    bool frame = vtk_every > 0 && k % vtk_every == 0;
    while (next_state < state_steps.size() && state_steps[next_state] <= k) {
      frame = true;
      ++next_state;
    }
    if (frame) vtk.write(s, sim);
    if (k % energy_every == 0 || k == total) energy_row();
    if (settle_every > 0 && k % settle_every == 0) {
      // Settled: no bond has broken for quiet_time_s since the impact (fragmentation is over).
      const long broken = sim.bonds_broken();
      if (broken != broken_seen) {
        broken_seen = broken;
        last_break = sim.time_s();
      }
      if (sim.time_s() > contact_time + info.quiet_time_s && sim.time_s() - last_break >= info.quiet_time_s) {
        end_reason = "settled";
        if (k % energy_every != 0 && k != total) energy_row();
        stop = true;
      }
    }
    if (opt.progress && (k % progress_every == 0 || k == total || stop)) {
      loop_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (!opt.progress({stop ? 1.0 : static_cast<double>(k) / static_cast<double>(total), sim.time_s(), k})) {
        complete = false;
        stop = true;
      }
      loop_s -= std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    if (stop) break;
  }
  loop_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  nlohmann::json summary = make_summary(s, sim, ts, e0, !opt.light);
  summary["status"] = complete ? "complete" : "interrupted";
  if (const InitialOverlaps& ov = sim.initial_overlaps(); ov.count() > 0)  // allowed by the scenario
    summary["initial_overlaps"] = {{"sphere_pairs", ov.sphere_pairs}, {"sphere_walls", ov.sphere_walls}, {"deepest", ov.worst},
                                   {"max_overlap_m", ov.max_overlap_m}, {"max_overlap_share_of_radius", ov.max_overlap_rel}};
  summary["end_reason"] = complete ? end_reason : "interrupted";
  if (vtk.frames() > 0) summary["paraview"] = {{"file", "run.pvd"}, {"frames", vtk.frames()}};
  if (info.present) write_fragment_outputs(s, sim, opt.out_dir, opt.breakage_record, summary);
  summary["performance"] = {{"wall_s", loop_s},
                            {"particle_steps_per_s", loop_s > 0.0 ? static_cast<double>(s.spheres.size()) *
                                                                        static_cast<double>(sim.steps()) / loop_s
                                                                  : 0.0},
                            {"threads", sim.threads()}};
  for (const auto& p : sim.probes()) write_file_atomic(opt.out_dir / ("probe_" + p.spec.name + ".csv"), probe_csv(p));
  if (!opt.light) write_file_atomic(opt.out_dir / "energy.csv", energy);
  if (!opt.light || opt.end_state) write_file_atomic(opt.out_dir / "final_state.csv", final_state_csv(s, sim.state()));
  write_json_atomic(opt.out_dir / "summary.json", summary);
  write_file_atomic(opt.out_dir / "run.status", complete ? "complete\n" : "interrupted\n");
  return {summary, complete};
}

}  // namespace crushlab::sim
