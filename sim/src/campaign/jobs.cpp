// The campaign runner's job list: runs over threads and MPI ranks, with a result cache by scenario hash.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>

#include "crushlab/core/atomic_write.hpp"
#include "crushlab/core/error.hpp"
#include "crushlab/sim/campaign/campaign.hpp"
#include "campaign_parts.hpp"
#include <atomic>
#include <fstream>
#include <chrono>
#include <exception>
#include <omp.h>

#include "crushlab/sim/engine/run.hpp"
#include "crushlab/sim/particle/pack_cache.hpp"
#include "crushlab/sim/scenario/scenario.hpp"

namespace crushlab::sim {

std::string scenario_key(const std::string& resolved_yaml) {
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a 64 (Fowler, Noll, Vo)
  for (unsigned char ch : resolved_yaml) {
    h ^= ch;
    h *= 1099511628211ULL;
  }
  return fmt::format("{:016x}", h);
}

std::string run_cache_text(const Scenario& s) {
  std::string text = s.resolved_yaml;
  for (const WallSpec& w : s.walls) {
    if (w.mesh_file.empty()) continue;
    std::ifstream in(w.mesh_file, std::ios::binary);
    if (!in) throw std::runtime_error(w.mesh_file + ": cannot read the mesh for the run cache's key");
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string token = fmt::format("{} (content {})", std::filesystem::path(w.mesh_file).filename().string(), scenario_key(bytes));
    for (size_t at = text.find(w.mesh_file); at != std::string::npos; at = text.find(w.mesh_file, at + token.size())) text.replace(at, w.mesh_file.size(), token);
  }
  return text;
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
  PackCache own_packs;
  PackCache* const packs = opt.packs ? opt.packs : &own_packs;
#pragma omp parallel for schedule(dynamic, 1) num_threads(std::max(1, opt.threads))
  for (int q = 0; q < static_cast<int>(mine.size()); ++q) {
    if (stop) continue;
    const RunJob& j = jobs[mine[q]];
    try {  // an exception must not leave the parallel region: keep the first, stop, rethrow after
      const Scenario s = load_scenario(j.scenario, j.overrides, j.seed, true, {}, packs);
      const std::filesystem::path cached = opt.cache_dir.empty() ? std::filesystem::path() : opt.cache_dir / (scenario_key(run_cache_text(s) + (opt.breakage_record ? "\n# breakage_record" : "")) + ".json");
      if (!cached.empty() && std::filesystem::is_regular_file(cached)) {
        std::ifstream in(cached);
        results[mine[q]] = std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      } else {
        RunOptions ro;
        ro.out_dir = opt.out_dir / j.dir;
        ro.threads = 1;
        ro.light = true;
        ro.replace_outputs = true;  // the job owns its directory (an earlier, interrupted try may be there)
        ro.breakage_record = opt.breakage_record;
        ro.end_state = opt.end_state;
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

}  // namespace crushlab::sim
