#include "crushlab/sim/run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "crushlab/sim/io.hpp"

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
      "t_s,overlap_m,normal_force_n,tangential_force_n,normal_velocity_m_s,tangential_velocity_m_s,"
      "vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s,contact_points\n";
  for (const auto& s : p.samples)
    out += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{}\n",
                       s.t_s, s.overlap_m, s.normal_force_n, s.tangential_force_n, s.normal_velocity_m_s,
                       s.tangential_velocity_m_s, s.v[0], s.v[1], s.v[2], s.w[0], s.w[1], s.w[2], s.contact_points);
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

}  // namespace

nlohmann::json make_summary(const Scenario& s, const Simulation& sim, const TimeStepReport& ts, const Energies& e0) {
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
               {"hertz_contact_time_s", ts.hertz_contact_time_s},
               {"stability_bound_s", ts.stability_bound_s},
               {"bond_bound_s", std::isfinite(ts.bond_bound_s) ? nlohmann::json(ts.bond_bound_s) : nlohmann::json(nullptr)},
               {"approach_speed_assumed_m_s", ts.approach_speed_m_s},
               {"duration_s", s.time.duration_s},
               {"end_time_s", sim.time_s()},
               {"steps", sim.steps()}};
  j["neighbor"] = {{"skin_m", sim.skin_m()}, {"rebuilds", sim.neighbor_rebuilds()}, {"pairs", sim.pair_count()},
                   {"active_contacts", sim.active_contacts()}};
  j["energies"] = {{"initial", energies_json(e0)}, {"final", energies_json(sim.energies())}};
  const State& st = sim.state();
  nlohmann::json bodies = nlohmann::json::array();
  if (st.size() <= 5000) {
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
  j["bodies_note"] = st.size() <= 5000 ? "all bodies" : "more than 5000 bodies: see final_state.csv";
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
                           {"csv", "probe_" + p.spec.name + ".csv"}};
  }
  j["probes"] = probes;
  return j;
}

RunResult run_scenario(const Scenario& s, const RunOptions& opt) {
  const TimeStepReport ts = choose_time_step(s);  // may refuse the scenario: nothing written yet
  std::filesystem::create_directories(opt.out_dir);
  write_file_atomic(opt.out_dir / "run.status", "running\n");
  write_file_atomic(opt.out_dir / "scenario.yaml", s.resolved_yaml);

  Simulation sim(s, ts.step_s, opt.threads);
  const Energies e0 = sim.energies();
  const long total = std::max(1L, static_cast<long>(std::ceil(s.time.duration_s / ts.step_s - 1e-9)));
  const long energy_every = std::max(1L, total / s.output.energy_samples);
  const long progress_every = std::clamp(total / 200, 1L, 2000L);  // also the latency of a stop request
  std::string energy = "t_s,kinetic_translational_j,kinetic_rotational_j,elastic_normal_j,gravitational_j,total_j\n";
  auto energy_row = [&] {
    const Energies e = sim.energies();
    energy += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", sim.time_s(), e.kinetic_translational_j,
                          e.kinetic_rotational_j, e.elastic_normal_j, e.gravitational_j, e.total());
  };
  energy_row();
  bool complete = true;
  const auto t0 = std::chrono::steady_clock::now();
  double loop_s = 0.0;
  for (long k = 1; k <= total; ++k) {
    sim.step();
    if (k % energy_every == 0 || k == total) energy_row();
    if (opt.progress && (k % progress_every == 0 || k == total)) {
      loop_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (!opt.progress({static_cast<double>(k) / static_cast<double>(total), sim.time_s(), k})) {
        complete = false;
        break;
      }
      loop_s -= std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
  }
  loop_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  nlohmann::json summary = make_summary(s, sim, ts, e0);
  summary["status"] = complete ? "complete" : "interrupted";
  summary["performance"] = {{"wall_s", loop_s},
                            {"particle_steps_per_s", loop_s > 0.0 ? static_cast<double>(s.spheres.size()) *
                                                                        static_cast<double>(sim.steps()) / loop_s
                                                                  : 0.0},
                            {"threads", sim.threads()}};
  for (const auto& p : sim.probes()) write_file_atomic(opt.out_dir / ("probe_" + p.spec.name + ".csv"), probe_csv(p));
  write_file_atomic(opt.out_dir / "energy.csv", energy);
  write_file_atomic(opt.out_dir / "final_state.csv", final_state_csv(s, sim.state()));
  write_json_atomic(opt.out_dir / "summary.json", summary);
  write_file_atomic(opt.out_dir / "run.status", complete ? "complete\n" : "interrupted\n");
  return {summary, complete};
}

}  // namespace crushlab::sim
