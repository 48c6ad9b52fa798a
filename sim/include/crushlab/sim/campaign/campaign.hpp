#pragma once
// Campaigns: many runs of one scenario under named conditions (overrides), each repeated with
// recorded seeds. Runs spread over threads (one thread each) and, built with MPI, over ranks; rank 0
// gathers the results, which are identical to a run without MPI (every run is deterministic).
// Writes campaign.json, campaign.csv, PNG plots (gnuplot) and, with measured observations,
// paper_comparison.json and paper_comparison.md.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

namespace crushlab::sim {
struct Scenario;

class PackCache;

struct CampaignCondition {
  std::string name;
  std::vector<std::string> overrides;  // dotted.key=value
};

struct CampaignPlot {
  std::string name;                    // file stem of the PNG
  std::string x;                       // "impact_speed_m_s" or "diameter_m"
  std::vector<std::string> conditions;
};

struct Campaign {
  std::string source_file, name;
  std::filesystem::path scenario, measured;  // measured may be empty
  int repeats = 10;
  std::uint64_t seed_base = 1000;
  std::vector<CampaignCondition> conditions;
  std::vector<CampaignPlot> plots;
};

// Reads and checks a campaign. build = true (the default) builds each condition's particle to check its
// time step too; false validates the conditions' scenarios without building (fast: the fuzzing suite).
// `scenario` non-empty replaces the file's scenario (the loop's fitted_scenario.yaml, say).
Campaign load_campaign(const std::filesystem::path& file, std::optional<int> repeats = std::nullopt, bool build = true,
                       const std::filesystem::path& scenario = {});

struct CampaignOptions {
  std::filesystem::path out_dir;
  int threads = 1;
  int mpi_rank = 0, mpi_size = 1;      // set by the caller when running under MPI
  std::function<bool(int done, int total)> progress;  // return false to stop
  // Exchanges run results between ranks: given this rank's (index, json) results, returns all of
  // them on rank 0 (MPI gather); null without MPI.
  std::function<std::vector<std::pair<int, std::string>>(const std::vector<std::pair<int, std::string>>&)> gather;
};

// One run of a job list: a scenario file with overrides and a seed, written to out_dir / dir.
struct RunJob {
  std::filesystem::path scenario;
  std::vector<std::string> overrides;  // dotted.key=value
  std::uint64_t seed = 0;
  std::string dir;                     // relative to the options' out_dir
  double cost = 1.0;                   // relative run time: the longest start first
};

struct JobOptions {
  std::filesystem::path out_dir;
  int threads = 1;
  int mpi_rank = 0, mpi_size = 1;
  std::function<bool(int done, int total)> progress;  // return false to stop
  // As CampaignOptions::gather; to have the results on every rank, return all of them everywhere.
  std::function<std::vector<std::pair<int, std::string>>(const std::vector<std::pair<int, std::string>>&)> gather;
  bool breakage_record = false;        // summaries keep the breakage record (comminution.hpp)
  bool end_state = false;              // the runs write final_state.csv (their tray photo is rendered: RunOptions::end_state)
  // Non-empty: a job whose resolved scenario (seed included) was run before is read from
  // cache_dir/<hash>.json instead of running again; new summaries are stored there.
  std::filesystem::path cache_dir;
  // Packed cohesive particles shared by the jobs (pack_cache.hpp); null: a cache for this call only.
  PackCache* packs = nullptr;
};

// Runs jobs one per thread (longest first), jobs i with i % mpi_size == mpi_rank on this rank; returns
// the summaries by job index (null: interrupted or on another rank and not gathered).
std::vector<nlohmann::json> run_jobs(const std::vector<RunJob>& jobs, const JobOptions& opt);

// The cache key of a resolved scenario (FNV-1a 64 of its YAML text, which holds the seed), 16 hex digits.
std::string scenario_key(const std::string& resolved_yaml);
// The text a run cache's key hashes: the resolved scenario with each mesh wall's file path replaced by
// the file's name and the hash of its bytes — a cache made in another checkout (another clone, a
// committed test fixture) is read, and an edited mesh is not.
std::string run_cache_text(const Scenario& s);

// Runs the campaign; on rank 0 writes the outputs and returns campaign.json's content.
nlohmann::json run_campaign(const Campaign& c, const CampaignOptions& opt);

// Compares campaign results with measured observations (assets/measured/*.yaml); also used by loop/.
nlohmann::json compare_with_measured(const nlohmann::json& campaign, const std::filesystem::path& measured_file);
// Checks a measured-data file's `checks` (the paper's stated observations) before anything runs:
// each kind's keys, typed and finite, and (given `conditions`) every condition it names one of them; an
// InputError with file, line and key otherwise.
void check_measured_checks(const std::filesystem::path& measured_file, const YAML::Node& root,
                           const std::vector<std::string>* conditions = nullptr);

}  // namespace crushlab::sim
