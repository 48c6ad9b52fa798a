// crushlab loop: the model against measured data.
#include <cstdio>
#include <string>
#include <vector>

#include "command.hpp"
#include "crushlab/loop/model_loop.hpp"

namespace crushlab::cli {

namespace {

class LoopCommand final : public Command {
 public:
  explicit LoopCommand(CLI::App& app) {
    app_ = app.add_subcommand("loop", "Model against measurements: residuals, the candidate effect that explains them (or none, or unexplained), error before and after");
    app_->add_option("--measured", measured_, "Measured data (schema 2, assets/measured/README.md); repeat to read several files as one data set (impacts and rock tests)")->required();
    app_->add_option("--out", out_dir_, "Output directory (loop.json, report.md, residuals.csv, fitted_scenario.yaml, plots/*.png, cache/, runs/)")->required();
    app_->add_option("--model", model_, "The model's scenario (default assets/scenarios/impact.yaml)");
    app_->add_option("--settings", settings_, "Loop settings: modes, noise floors, decision rule, candidates (default assets/loop/loop.yaml)");
    app_->add_option("--cache", cache_, "Run cache shared between loops of one build (default OUT/cache)");
    app_->add_flag("--quick", quick_, "Coarser model, fewer repeats (modes.quick in the settings; for CI)");
    app_->add_option("--threads", threads_, "Threads (runs in parallel, one thread each); results do not depend on it");
    app_->add_flag("--quiet", quiet_, "No progress output");
  }

  int run(const Mpi& mpi) override {
    loop::LoopOptions lo;
    for (const auto& m : measured_) lo.measured.push_back(m);
    lo.out_dir = out_dir_;
    lo.model = !model_.empty() ? model_ : asset("scenarios/impact.yaml");
    lo.settings = !settings_.empty() ? settings_ : asset("loop/loop.yaml");
    lo.cache_dir = cache_;
    lo.sizing_file = asset("imaging/lab_chain.yaml");
    lo.quick = quick_;
    lo.threads = threads_or_default(threads_);
    lo.mpi_rank = mpi.rank();
    lo.mpi_size = mpi.size();
    if (mpi.size() > 1) lo.allgather = [&](const auto& local) { return mpi.gather(local, true); };
    const bool show = !quiet_ && mpi.rank() == 0;
    lo.progress = stage_progress("loop", show);
    stop_on_signals();
    const auto res = loop::run_loop(lo);
    if (mpi.rank() == 0)
      std::fprintf(stderr, "%scrushlab: loop: %s; error %.3f -> %.3f (held out %.3f); %.1f s; wrote %s (loop.json, report.md, fitted_scenario.yaml, plots/)\n", end_of_progress(show),
                   res["effect"].get<std::string>().c_str(), res["error_before"].get<double>(), res["error_after"].get<double>(),
                   res["error_after_held_out"].get<double>(), res["performance"]["wall_s"].get<double>(), out_dir_.c_str());
    return 0;
  }

 private:
  std::vector<std::string> measured_;
  std::string out_dir_, model_, settings_, cache_;
  bool quick_ = false, quiet_ = false;
  int threads_ = 0;
};

}  // namespace

std::unique_ptr<Command> make_loop_command(CLI::App& app) { return std::make_unique<LoopCommand>(app); }

}  // namespace crushlab::cli
