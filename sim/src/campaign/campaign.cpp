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
#include "crushlab/core/atomic_write.hpp"
#include "crushlab/sim/engine/run.hpp"
#include "crushlab/sim/scenario/scenario.hpp"
#include "crushlab/core/settings_reader.hpp"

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

// gnuplot (Debian gnuplot-nox) draws the PNGs from data files written beside them; the scripts
// stay in plots/ so users can restyle them.
nlohmann::json write_plots(const Campaign& c, const nlohmann::json& conds, const std::filesystem::path& dir) {
  const std::filesystem::path pdir = dir / "plots";
  std::filesystem::create_directories(pdir);
  auto find = [&](const std::string& n) -> const nlohmann::json* {
    for (const auto& x : conds)
      if (x["name"] == n) return &x;
    return nullptr;
  };
  nlohmann::json made = nlohmann::json::array();
  // PSD curves: cumulative passing (mean, spread over repeats) against sieve size.
  {
    std::string plot = "set terminal pngcairo size 900,600\nset output 'psd.png'\nset logscale x\n"
                       "set xlabel 'sieve aperture (mm)'\nset ylabel 'cumulative passing (% of mass)'\n"
                       "set yrange [0:100]\nset key left top\nset grid\n"
                       "set title 'Particle-size distribution after impact (mean, bars: std over repeats)'\nplot ";
    int i = 0;
    for (const auto& x : conds) {
      std::string data = "# sieve_mm passing_mean_pct passing_std_pct\n";
      const auto& ps = x["psd"];
      for (size_t k = 0; k + 1 < ps["sieve_mm"].size(); ++k)  // the pan (0 mm) cannot be drawn on a log axis
        data += fmt::format("{} {} {}\n", ps["sieve_mm"][k].get<double>(), 100 * ps["cumulative_passing_mean"][k].get<double>(),
                            100 * ps["cumulative_passing_std"][k].get<double>());
      const std::string f = fmt::format("psd_{}.dat", x["name"].get<std::string>());
      write_file_atomic(pdir / f, data);
      plot += fmt::format("{}'{}' using 1:2:3 with yerrorlines title '{}' noenhanced", i++ ? ", " : "", f, x["name"].get<std::string>());
    }
    write_file_atomic(pdir / "psd.gp", plot + "\n");
    made.push_back("plots/psd.png");
  }
  for (const CampaignPlot& p : c.plots) {
    std::string data = "# x crushing_ratio_mean crushing_ratio_std sand_ratio_mean_pct sand_ratio_std_pct pieces_mean pieces_std\n";
    for (const auto& n : p.conditions) {
      const nlohmann::json* x = find(n);
      if (!x) continue;
      const double xv = p.x == "diameter_m" ? 1e3 * (*x)["diameter_m"].get<double>() : (*x)["impact_speed_m_s"].get<double>();
      data += fmt::format("{} {} {} {} {} {} {}\n", xv, (*x)["crushing_ratio"]["mean"].get<double>(),
                          (*x)["crushing_ratio"]["std"].get<double>(), 100 * (*x)["sand_ratio"]["mean"].get<double>(),
                          100 * (*x)["sand_ratio"]["std"].get<double>(), (*x)["pieces"]["mean"].get<double>(),
                          (*x)["pieces"]["std"].get<double>());
    }
    write_file_atomic(pdir / (p.name + ".dat"), data);
    const std::string xl = p.x == "diameter_m" ? "particle diameter (mm)" : "impact velocity (m/s)";
    const std::string gp = fmt::format(
        "set terminal pngcairo size 900,600\nset output '{0}.png'\nset xlabel '{1}'\nset ylabel 'crushing ratio i'\n"
        "set y2label 'sand-forming ratio S_p (%)'\nset ytics nomirror\nset y2tics\nset grid\nset key left top\n"
        "set title 'Crushing ratio and sand-forming ratio (mean, bars: std over repeats)'\n"
        "plot '{0}.dat' using 1:2:3 with yerrorlines axes x1y1 title 'crushing ratio i', "
        "'{0}.dat' using 1:4:5 with yerrorlines axes x1y2 title 'sand-forming ratio S_p'\n",
        p.name, xl);
    write_file_atomic(pdir / (p.name + ".gp"), gp);
    made.push_back("plots/" + p.name + ".png");
  }
  // Draw. gnuplot writes the PNG itself; a missing gnuplot leaves the data and scripts.
  nlohmann::json drawn = nlohmann::json::array();
  for (const auto& m : made) {
    const std::string stem = std::filesystem::path(m.get<std::string>()).stem().string();
    const std::string cmd = fmt::format("cd '{}' && gnuplot '{}.gp' > /dev/null 2>&1", pdir.string(), stem);
    if (std::system(cmd.c_str()) == 0 && std::filesystem::exists(pdir / (stem + ".png"))) drawn.push_back(m);
  }
  return drawn;
}

double linear_r2(const std::vector<double>& x, const std::vector<double>& y, double& slope) {
  const double n = static_cast<double>(x.size());
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / n, my = std::accumulate(y.begin(), y.end(), 0.0) / n;
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  slope = sxx > 0 ? sxy / sxx : 0.0;
  return (sxx > 0 && syy > 0) ? sxy * sxy / (sxx * syy) : 0.0;
}

std::string markdown_comparison(const nlohmann::json& cmp) {
  std::string md = fmt::format("# Comparison with {}\n\n{} of {} checks met.\n\n| check | expected | simulated | met | source |\n|---|---|---|---|---|\n",
                               cmp["measured"].get<std::string>(), cmp["met"].get<int>(), cmp["checks"].size());
  for (const auto& c : cmp["checks"])
    md += fmt::format("| {} | {} | {} | {} | {} |\n", c["name"].get<std::string>(), c["expected"].get<std::string>(),
                      c["simulated"].get<std::string>(), c["met"].get<bool>() ? "yes" : "**no**", c["source"].get<std::string>());
  return md;
}

}  // namespace

Campaign load_campaign(const std::filesystem::path& file, std::optional<int> repeats) {
  YAML::Node root = core::load_yaml_file(file, "campaign file");
  const Reader r(file.string(), {});
  r.keys(root, "", {"schema", "name", "scenario", "measured", "repeats", "seed_base", "conditions", "plots"});
  Campaign c;
  c.source_file = file.string();
  c.name = r.text(root, "", "name", file.stem().string());
  const auto base = file.parent_path();
  c.scenario = base / r.text(root, "", "scenario", std::nullopt);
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
    for (const auto& n : r.sequence(plots[i], path, "conditions")) p.conditions.push_back(n.as<std::string>());
    c.plots.push_back(p);
  }
  // Every condition's overrides must make a valid scenario: check now, before any run.
  // Every condition must make a valid scenario with a stable time step: check now, before any run
  // (the particle is built, so the check is complete; at the campaign's first seed).
  for (const auto& cc : c.conditions) {
    try {
      choose_time_step(load_scenario(c.scenario, cc.overrides, c.seed_base));
    } catch (const InputError& e) {
      throw InputError(c.source_file, 0, "conditions." + cc.name, e.what());
    }
  }
  return c;
}

std::string scenario_key(const std::string& resolved_yaml) {
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a 64 (Fowler, Noll, Vo)
  for (unsigned char ch : resolved_yaml) {
    h ^= ch;
    h *= 1099511628211ULL;
  }
  return fmt::format("{:016x}", h);
}

std::vector<nlohmann::json> run_jobs(const std::vector<RunJob>& jobs, const JobOptions& opt) {
  std::vector<int> mine;
  for (int i = 0; i < static_cast<int>(jobs.size()); ++i)
    if (i % opt.mpi_size == opt.mpi_rank) mine.push_back(i);
  // Longest runs first, so the threads finish together; results are stored by job index, so the
  // order does not change them.
  std::stable_sort(mine.begin(), mine.end(), [&](int a, int b) { return jobs[a].cost > jobs[b].cost; });
  std::vector<std::string> results(jobs.size());
  std::atomic<int> done{0};
  std::atomic<bool> stop{false};
  std::exception_ptr first_error;
  if (!opt.cache_dir.empty()) std::filesystem::create_directories(opt.cache_dir);
#pragma omp parallel for schedule(dynamic, 1) num_threads(std::max(1, opt.threads))
  for (int q = 0; q < static_cast<int>(mine.size()); ++q) {
    if (stop) continue;
    const RunJob& j = jobs[mine[q]];
    try {  // an exception must not leave the parallel region: keep the first, stop, rethrow after
      const Scenario s = load_scenario(j.scenario, j.overrides, j.seed);
      const std::filesystem::path cached = opt.cache_dir.empty() ? std::filesystem::path() : opt.cache_dir / (scenario_key(s.resolved_yaml + (opt.breakage_record ? "\n# breakage_record" : "")) + ".json");
      if (!cached.empty() && std::filesystem::is_regular_file(cached)) {
        std::ifstream in(cached);
        results[mine[q]] = std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      } else {
        RunOptions ro;
        ro.out_dir = opt.out_dir / j.dir;
        ro.threads = 1;
        ro.light = true;
        ro.breakage_record = opt.breakage_record;
        ro.progress = [&](const RunProgress&) { return !stop.load(); };
        const RunResult res = run_scenario(s, ro);
        results[mine[q]] = res.summary.dump();  // an interrupted run's summary says so (status)
        if (res.complete && !cached.empty()) write_file_atomic(cached, results[mine[q]]);
      }
    } catch (...) {
#pragma omp critical(crushlab_campaign_error)
      if (!first_error) first_error = std::current_exception();
      stop = true;
      continue;
    }
    const int d = ++done;
    if (opt.progress && omp_get_thread_num() == 0 && !opt.progress(d, static_cast<int>(mine.size()))) stop = true;
  }
  if (first_error) std::rethrow_exception(first_error);
  if (opt.gather) {
    std::vector<std::pair<int, std::string>> local;
    for (int i : mine) local.push_back({i, results[i]});
    for (const auto& [i, js] : opt.gather(local)) results[i] = js;
  }
  std::vector<nlohmann::json> out(jobs.size());
  for (size_t i = 0; i < jobs.size(); ++i)
    if (!results[i].empty()) out[i] = nlohmann::json::parse(results[i]);
  return out;
}

nlohmann::json run_campaign(const Campaign& c, const CampaignOptions& opt) {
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
  out["plots"] = write_plots(c, conds, opt.out_dir);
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
    write_file_atomic(opt.out_dir / "paper_comparison.md", markdown_comparison(cmp));
    out["comparison"] = {{"file", "paper_comparison.json"}, {"met", cmp["met"]}, {"checks", cmp["checks"].size()}};
  }
  write_json_atomic(opt.out_dir / "campaign.json", out);
  return out;
}

nlohmann::json compare_with_measured(const nlohmann::json& campaign, const std::filesystem::path& measured_file) {
  YAML::Node root = core::load_yaml_file(measured_file, "measured-data file");
  const Reader r(measured_file.string(), {});
  r.keys(root, "", {"schema", "name", "material", "checks", "conditions"});
  std::map<std::string, nlohmann::json> cond;
  for (const auto& c : campaign["conditions"]) cond[c["name"].get<std::string>()] = c;
  auto get = [&](const std::string& n) -> const nlohmann::json& {
    auto it = cond.find(n);
    if (it == cond.end()) throw InputError(measured_file.string(), 0, "checks", fmt::format("condition '{}' is not in the campaign", n));
    return it->second;
  };
  nlohmann::json checks = nlohmann::json::array();
  int met = 0;
  YAML::Node list = r.sequence(root, "", "checks");
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node& n = list[i];
    const std::string path = fmt::format("checks.{}", i);
    const std::string kind = r.text(n, path, "kind", std::nullopt);
    nlohmann::json c = {{"name", r.text(n, path, "name", std::nullopt)}, {"kind", kind}, {"source", r.text(n, path, "source", "")}};
    bool ok = false;
    if (kind == "pieces") {
      const auto& x = get(r.text(n, path, "condition", std::nullopt));
      const double lo = n["expected"][0].as<double>(), hi = n["expected"][1].as<double>();
      const auto& p = x["pieces"];
      ok = p["mean"].get<double>() >= lo - 0.5 && p["mean"].get<double>() <= hi + 0.5;
      c["expected"] = lo == hi ? fmt::format("{}", lo) : fmt::format("{}-{}", lo, hi);
      c["simulated"] = fmt::format("{:.1f} ± {:.1f} (range {}-{})", p["mean"].get<double>(), p["std"].get<double>(),
                                   p["min"].get<double>(), p["max"].get<double>());
    } else if (kind == "mass_share_between") {
      const double lo = n["range_mm"][0].as<double>(), hi = n["range_mm"][1].as<double>();
      const double need = n["expected"][0].as<double>();
      std::string sim;
      ok = true;
      for (const auto& cn : n["conditions"]) {
        const auto& ps = get(cn.as<std::string>())["psd"];
        double share = 0.0;  // mass retained on sieves in [lo, hi)
        for (size_t k = 0; k < ps["sieve_mm"].size(); ++k) {
          const double w = ps["sieve_mm"][k].get<double>();
          if (w >= lo && w < hi) share += ps["retained_mass_fraction_mean"][k].get<double>();
        }
        ok = ok && share >= need;
        sim += fmt::format("{}{}: {:.0f} %", sim.empty() ? "" : ", ", cn.as<std::string>(), 100 * share);
      }
      c["expected"] = fmt::format(">= {:.0f} % of mass in {}-{} mm", 100 * need, lo, hi);
      c["simulated"] = sim;
    } else if (kind == "increasing_linear" || kind == "decreasing" || kind == "argmax") {
      const std::string obs = r.text(n, path, "observable", std::nullopt);
      std::vector<double> y;
      std::vector<std::string> names;
      for (const auto& cn : n["conditions"]) {
        names.push_back(cn.as<std::string>());
        y.push_back(get(names.back())[obs]["mean"].get<double>());
      }
      std::string sim;
      for (size_t k = 0; k < y.size(); ++k) sim += fmt::format("{}{}: {:.3g}", k ? ", " : "", names[k], y[k]);
      if (kind == "increasing_linear") {
        std::vector<double> x;
        for (const auto& v : n["x"]) x.push_back(v.as<double>());
        double slope = 0.0;
        const double r2 = linear_r2(x, y, slope), need = n["min_r2"].as<double>();
        ok = slope > 0.0 && r2 >= need;
        c["expected"] = fmt::format("rising, linear (R² >= {})", need);
        sim += fmt::format(" (slope {:.3g}, R² {:.2f})", slope, r2);
      } else if (kind == "decreasing") {
        ok = true;
        for (size_t k = 1; k < y.size(); ++k) ok = ok && y[k] < y[k - 1];
        c["expected"] = "falling";
      } else {
        const size_t best = static_cast<size_t>(std::max_element(y.begin(), y.end()) - y.begin());
        const std::string want = r.text(n, path, "expected", std::nullopt);
        ok = names[best] == want;
        c["expected"] = "largest at " + want;
        sim += " (largest at " + names[best] + ")";
      }
      c["simulated"] = sim;
    } else {
      r.fail(n["kind"], path + ".kind", "expected pieces, mass_share_between, increasing_linear, decreasing or argmax");
    }
    c["met"] = ok;
    met += ok;
    checks.push_back(c);
  }
  return {{"schema", 1}, {"measured", measured_file.filename().string()}, {"met", met}, {"checks", checks}};
}

}  // namespace crushlab::sim
