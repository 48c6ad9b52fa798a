// crushlab campaign: conditions x repeats over threads and MPI ranks.
#include <cstdio>
#include <fmt/format.h>
#include <optional>
#include <string>
#include <vector>

#include "command.hpp"
#include "crushlab/sim/campaign/campaign.hpp"

namespace crushlab::cli {

namespace {

class CampaignCommand final : public Command {
 public:
  explicit CampaignCommand(CLI::App& app) {
    app_ = app.add_subcommand("campaign", "Run a campaign (conditions x repeats) over threads, and MPI ranks under mpirun");
    app_->add_option("campaign", campaign_file_, "Campaign file (YAML), e.g. assets/campaigns/paper.yaml")->required();
    app_->add_option("--out", out_dir_, "Output directory (campaign.json, campaign.csv, plots/, runs/)")->required();
    app_->add_option("--repeats", repeats_, "Repeats per condition (replaces the file's)");
    app_->add_option("--scenario", scenario_, "Scenario the conditions apply to (replaces the file's), e.g. a loop's fitted_scenario.yaml");
    app_->add_option("--threads", threads_, "Threads (runs in parallel, one thread each)");
    app_->add_flag("--quiet", quiet_, "No progress output");
  }

  int run(const Mpi& mpi) override {
    const auto c = sim::load_campaign(campaign_file_, repeats_, true, scenario_);
    stop_on_signals();
    sim::CampaignOptions opt;
    opt.out_dir = out_dir_;
    opt.threads = threads_or_default(threads_);
    opt.mpi_rank = mpi.rank();
    opt.mpi_size = mpi.size();
    if (mpi.size() > 1) opt.gather = [&](const auto& local) { return mpi.gather(local); };
    const bool show = !quiet_ && mpi.rank() == 0;
    const auto progress = stage_progress("campaign", show);
    opt.progress = [&](int done, int total) { return progress("", done, total); };
    const auto res = sim::run_campaign(c, opt);
    if (mpi.rank() != 0) return 0;
    const std::string checks = res.contains("comparison") ? fmt::format(", paper_comparison.md: {} of {} checks met", res["comparison"]["met"].get<int>(),
                                                                        res["comparison"]["checks"].get<size_t>())
                                                          : "";
    std::fprintf(stderr, "%scrushlab: campaign %s: %zu runs in %.1f s on %d thread(s) x %d rank(s); wrote %s/campaign.json%s\n", end_of_progress(show),
                 res["status"].get<std::string>().c_str(), res["runs"].size(), res["performance"]["wall_s"].get<double>(), opt.threads, mpi.size(),
                 out_dir_.c_str(), checks.c_str());
    return res["status"] == "complete" ? 0 : 130;
  }

 private:
  std::string campaign_file_, out_dir_, scenario_;
  std::optional<int> repeats_;
  int threads_ = 0;
  bool quiet_ = false;
};

}  // namespace

std::unique_ptr<Command> make_campaign_command(CLI::App& app) { return std::make_unique<CampaignCommand>(app); }

}  // namespace crushlab::cli
