#include "crushlab/sim/campaign/campaign.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cctype>
#include <cstdlib>
#include <exception>
#include "crushlab/sim/engine/timestep.hpp"
#include <fstream>
#include <iterator>
#include <map>
#include <numeric>

#include "crushlab/core/error.hpp"
#include "crushlab/core/run_dir.hpp"
#include "crushlab/core/atomic_write.hpp"
#include "crushlab/core/gnuplot.hpp"
#include "crushlab/sim/engine/run.hpp"
#include "crushlab/sim/scenario/scenario.hpp"
#include "crushlab/core/settings_reader.hpp"
#include "campaign_parts.hpp"

namespace crushlab::sim {

using core::kNonNegative;
using core::kPositive;
using Reader = core::SettingsReader;

namespace {

std::string scalar_text(const YAML::Node& n) {
  YAML::Emitter em;
  em << YAML::Flow << n;
  return em.c_str();
}

struct Stats {
  double mean = 0.0, std = 0.0, min = 0.0, max = 0.0;
};
Stats stats(const std::vector<double>& v) {
  Stats s;
  if (v.empty()) return s;
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  double q = 0.0;
  for (double x : v) q += (x - s.mean) * (x - s.mean);
  s.std = v.size() > 1 ? std::sqrt(q / static_cast<double>(v.size() - 1)) : 0.0;
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  return s;
}
nlohmann::json stats_json(const std::vector<double>& v) {
  const Stats s = stats(v);
  return {{"mean", s.mean}, {"std", s.std}, {"min", s.min}, {"max", s.max}, {"n", v.size()}};
}

// The per-run record kept in campaign.json.
nlohmann::json run_record(const nlohmann::json& summary, const std::string& condition, int repeat, std::uint64_t seed,
                          const std::string& dir) {
  return {{"condition", condition},
          {"repeat", repeat},
          {"seed", seed},
          {"dir", dir},
          {"status", summary.value("status", "")},
          {"end_reason", summary.value("end_reason", "")},
          {"pieces", summary.value("pieces", 0)},
          {"crushing_ratio", summary.value("crushing_ratio", 0.0)},
          {"sand_ratio", summary.value("sand_ratio", 0.0)},
          {"fragments", summary.value("fragments", 0)},
          {"largest_fragment_mass_fraction", summary.value("largest_fragment_mass_fraction", 0.0)},
          {"bonds_broken", summary.value("bonds_broken", 0)},
          {"bonds_initial", summary.value("bonds_initial", 0)},
          {"mass_initial_kg", summary.value("mass_initial_kg", 0.0)},
          {"mass_fragments_kg", summary.value("mass_fragments_kg", 0.0)},
          {"diameter_m", summary["particle"].value("diameter_m", 0.0)},
          {"impact_speed_m_s", summary["particle"].value("impact_speed_m_s", 0.0)},
          {"sub_spheres", summary["particle"].value("sub_spheres", 0)},
          {"solid_fraction", summary["particle"].value("solid_fraction", 0.0)},
          {"psd_sieve_mm", summary["psd"]["sieve_mm"]},
          {"psd_retained_mass_fraction", summary["psd"]["retained_mass_fraction"]},
          {"psd_cumulative_passing", summary["psd"]["cumulative_passing"]},
          {"end_time_s", summary["time"].value("end_time_s", 0.0)},
          {"steps", summary["time"].value("steps", 0)},
          {"wall_s", summary["performance"].value("wall_s", 0.0)}};
}

nlohmann::json condition_stats(const std::string& name, const std::vector<nlohmann::json>& runs) {
  std::vector<double> pieces, ratio, sand, largest, broken_share;
  std::vector<std::vector<double>> retained, passing;
  nlohmann::json sieve;
  double d = 0.0, v = 0.0;
  for (const auto& r : runs) {
    pieces.push_back(r["pieces"].get<double>());
    ratio.push_back(r["crushing_ratio"].get<double>());
    sand.push_back(r["sand_ratio"].get<double>());
    largest.push_back(r["largest_fragment_mass_fraction"].get<double>());
    broken_share.push_back(r["bonds_broken"].get<double>() / std::max(1.0, r["bonds_initial"].get<double>()));
    const auto rf = r["psd_retained_mass_fraction"].get<std::vector<double>>();
    const auto cp = r["psd_cumulative_passing"].get<std::vector<double>>();
    if (retained.empty()) {
      retained.resize(rf.size());
      passing.resize(cp.size());
    }
    for (size_t k = 0; k < rf.size(); ++k) retained[k].push_back(rf[k]);
    for (size_t k = 0; k < cp.size(); ++k) passing[k].push_back(cp[k]);
    sieve = r["psd_sieve_mm"];
    d = r["diameter_m"].get<double>();
    v = r["impact_speed_m_s"].get<double>();
  }
  nlohmann::json rm = nlohmann::json::array(), rs = nlohmann::json::array(), pm = nlohmann::json::array(),
                 ps = nlohmann::json::array();
  for (size_t k = 0; k < retained.size(); ++k) {
    const Stats a = stats(retained[k]), b = stats(passing[k]);
    rm.push_back(a.mean); rs.push_back(a.std); pm.push_back(b.mean); ps.push_back(b.std);
  }
  return {{"name", name},
          {"diameter_m", d},
          {"impact_speed_m_s", v},
          {"runs", runs.size()},
          {"pieces", stats_json(pieces)},
          {"crushing_ratio", stats_json(ratio)},
          {"sand_ratio", stats_json(sand)},
          {"largest_fragment_mass_fraction", stats_json(largest)},
          {"bonds_broken_share", stats_json(broken_share)},
          {"psd", {{"sieve_mm", sieve}, {"retained_mass_fraction_mean", rm}, {"retained_mass_fraction_std", rs},
                   {"cumulative_passing_mean", pm}, {"cumulative_passing_std", ps}}}};
}

}  // namespace

Campaign load_campaign(const std::filesystem::path& file, std::optional<int> repeats, bool build, const std::filesystem::path& scenario) {
  YAML::Node root = core::load_yaml_file(file, "campaign file");
  const Reader r(file.string(), {});
  r.keys(root, "", {"schema", "name", "scenario", "measured", "repeats", "seed_base", "conditions", "plots"});
  Campaign c;
  c.source_file = file.string();
  if (r.integer(root, "", "schema", 1, 1, 1) != 1) r.fail(root["schema"], "schema", "expected 1");
  c.name = r.text(root, "", "name", file.stem().string());
  const auto base = file.parent_path();
  c.scenario = base / r.text(root, "", "scenario", std::nullopt);
  if (!scenario.empty()) {  // the caller's scenario replaces the file's (a fitted model, say)
    if (!std::filesystem::is_regular_file(scenario)) throw InputError(scenario.string(), 0, "scenario", "expected an existing scenario file");
    c.scenario = scenario;
  }
  if (!std::filesystem::is_regular_file(c.scenario))
    r.fail(root["scenario"], "scenario", fmt::format("expected an existing scenario file, '{}' not found", c.scenario.string()));
  const std::string measured = r.text(root, "", "measured", std::string());
  if (!measured.empty()) {
    c.measured = base / measured;
    if (!std::filesystem::is_regular_file(c.measured))
      r.fail(root["measured"], "measured", fmt::format("expected an existing file, '{}' not found", c.measured.string()));
  }
  c.repeats = repeats ? *repeats : static_cast<int>(r.integer(root, "", "repeats", 10, 1, 100000));
  c.seed_base = static_cast<std::uint64_t>(r.integer(root, "", "seed_base", 1000, 0, 1LL << 62));
  YAML::Node conds = r.sequence(root, "", "conditions");
  if (conds.size() == 0) r.fail(root, "conditions", "expected at least one condition");
  for (size_t i = 0; i < conds.size(); ++i) {
    const std::string path = fmt::format("conditions.{}", i);
    r.keys(conds[i], path, {"name", "set"});
    CampaignCondition cc;
    cc.name = r.text(conds[i], path, "name", std::nullopt);
    for (char ch : cc.name)
      if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.'))
        r.fail(conds[i]["name"], path + ".name", "expected letters, digits, '_', '-' or '.' (it names a folder)");
    for (const auto& other : c.conditions)
      if (other.name == cc.name) r.fail(conds[i]["name"], path + ".name", fmt::format("condition '{}' is already defined", cc.name));
    YAML::Node set = conds[i]["set"];
    if (set.IsDefined() && !set.IsNull()) {
      r.require_map(set, path + ".set");
      for (const auto& kv : set) cc.overrides.push_back(kv.first.as<std::string>() + "=" + scalar_text(kv.second));
    }
    c.conditions.push_back(cc);
  }
  YAML::Node plots = r.sequence(root, "", "plots");
  for (size_t i = 0; i < plots.size(); ++i) {
    const std::string path = fmt::format("plots.{}", i);
    r.keys(plots[i], path, {"name", "x", "conditions"});
    CampaignPlot p;
    p.name = r.text(plots[i], path, "name", std::nullopt);
    p.x = r.text(plots[i], path, "x", std::nullopt);
    if (p.x != "impact_speed_m_s" && p.x != "diameter_m") r.fail(plots[i]["x"], path + ".x", "expected impact_speed_m_s or diameter_m");
    const YAML::Node names = r.sequence(plots[i], path, "conditions");
    for (size_t k = 0; k < names.size(); ++k) {
      if (!names[k].IsScalar()) r.fail(names[k], path + ".conditions", "expected condition names");
      p.conditions.push_back(names[k].Scalar());
    }
    c.plots.push_back(p);
  }
  if (!c.measured.empty()) {  // compared after the runs: checked before, against these conditions
    std::vector<std::string> names;
    for (const auto& cc : c.conditions) names.push_back(cc.name);
    check_measured_checks(c.measured, core::load_yaml_file(c.measured, "measured-data file"), &names);
  }
  // Every condition's overrides must make a valid scenario: check now, before any run.
  // Every condition must make a valid scenario with a stable time step: check now, before any run
  // (the particle is built, so the check is complete; at the campaign's first seed).
  for (const auto& cc : c.conditions) {
    try {
      const Scenario s = load_scenario(c.scenario, cc.overrides, c.seed_base, build);
      if (build) choose_time_step(s);
    } catch (const InputError& e) {
      throw InputError(c.source_file, 0, "conditions." + cc.name, e.what());
    }
  }
  return c;
}

nlohmann::json run_campaign(const Campaign& c, const CampaignOptions& opt) {
  if (opt.mpi_rank == 0) core::ensure_out_dir(opt.out_dir);
  struct Job { int condition, repeat; std::uint64_t seed; std::string dir; };
  std::vector<Job> jobs;
  for (size_t k = 0; k < c.conditions.size(); ++k)
    for (int r = 0; r < c.repeats; ++r)  // the same seeds in every condition: common random numbers
      jobs.push_back({static_cast<int>(k), r, c.seed_base + static_cast<std::uint64_t>(r),
                      fmt::format("runs/{}_s{}", c.conditions[k].name, c.seed_base + r)});
  std::vector<RunJob> run;
  for (const Job& j : jobs) {
    RunJob rj{c.scenario, c.conditions[j.condition].overrides, j.seed, j.dir, 1.0};
    for (const auto& o : rj.overrides)  // cost ~ sub-spheres ~ D^3
      if (o.rfind("cohesive_particle.diameter_m=", 0) == 0) rj.cost = std::pow(std::stod(o.substr(o.find('=') + 1)), 3);
    run.push_back(rj);
  }
  JobOptions jo;
  jo.out_dir = opt.out_dir;
  jo.threads = opt.threads;
  jo.mpi_rank = opt.mpi_rank;
  jo.mpi_size = opt.mpi_size;
  jo.progress = opt.progress;
  jo.gather = opt.gather;
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<nlohmann::json> summaries = run_jobs(run, jo);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<std::string> results(jobs.size());
  for (size_t i = 0; i < jobs.size(); ++i)
    if (!summaries[i].is_null())
      results[i] = run_record(summaries[i], c.conditions[jobs[i].condition].name, jobs[i].repeat, jobs[i].seed, jobs[i].dir).dump();
  if (opt.mpi_rank != 0) return {};
  nlohmann::json runs = nlohmann::json::array();
  std::map<std::string, std::vector<nlohmann::json>> by_condition;
  for (size_t i = 0; i < jobs.size(); ++i) {
    if (results[i].empty()) continue;  // interrupted
    const auto rec = nlohmann::json::parse(results[i]);
    runs.push_back(rec);
    by_condition[rec["condition"].get<std::string>()].push_back(rec);
  }
  nlohmann::json conds = nlohmann::json::array();
  for (const auto& cc : c.conditions)
    if (by_condition.count(cc.name)) conds.push_back(condition_stats(cc.name, by_condition[cc.name]));
  nlohmann::json out;
  out["schema"] = 1;
  out["campaign"] = c.name;
  out["scenario"] = c.scenario.lexically_normal().string();
  out["repeats"] = c.repeats;
  out["seed_base"] = c.seed_base;
  out["status"] = runs.size() == jobs.size() ? "complete" : "interrupted";
  out["conditions"] = conds;
  out["runs"] = runs;
  out["performance"] = {{"wall_s", wall}, {"threads", opt.threads}, {"mpi_ranks", opt.mpi_size}, {"runs", runs.size()}};
  out["plots"] = campaign_parts::write_plots(c, conds, opt.out_dir);
  // campaign.csv: one row per run.
  std::string csv = "condition,repeat,seed,diameter_m,impact_speed_m_s,pieces,crushing_ratio,sand_ratio,fragments,"
                    "largest_fragment_mass_fraction,bonds_broken,bonds_initial,end_time_s,wall_s\n";
  for (const auto& r : runs)
    csv += fmt::format("{},{},{},{},{},{},{:.8g},{:.8g},{},{:.8g},{},{},{:.8g},{:.6g}\n", r["condition"].get<std::string>(),
                       r["repeat"].get<int>(), r["seed"].get<std::uint64_t>(), r["diameter_m"].get<double>(),
                       r["impact_speed_m_s"].get<double>(), r["pieces"].get<int>(), r["crushing_ratio"].get<double>(),
                       r["sand_ratio"].get<double>(), r["fragments"].get<int>(), r["largest_fragment_mass_fraction"].get<double>(),
                       r["bonds_broken"].get<int>(), r["bonds_initial"].get<int>(), r["end_time_s"].get<double>(),
                       r["wall_s"].get<double>());
  write_file_atomic(opt.out_dir / "campaign.csv", csv);
  if (!c.measured.empty()) {
    const nlohmann::json cmp = compare_with_measured(out, c.measured);
    write_json_atomic(opt.out_dir / "paper_comparison.json", cmp);
    write_file_atomic(opt.out_dir / "paper_comparison.md", campaign_parts::markdown_comparison(cmp));
    out["comparison"] = {{"file", "paper_comparison.json"}, {"met", cmp["met"]}, {"checks", cmp["checks"].size()}};
  }
  write_json_atomic(opt.out_dir / "campaign.json", out);
  return out;
}

}  // namespace crushlab::sim
