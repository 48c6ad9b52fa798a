// crushlab synth-lab: measured data with a hidden effect.
#include <cstdio>
#include <string>
#include <vector>

#include "command.hpp"
#include "crushlab/core/error.hpp"
#include "crushlab/loop/model_loop.hpp"

namespace crushlab::cli {

namespace {

class SynthLabCommand final : public Command {
 public:
  explicit SynthLabCommand(CLI::App& app) {
    app_ = app.add_subcommand("synth-lab", "Measured data with a hidden effect, made through the whole chain (simulation, rendering, image sizing, sieving)");
    app_->add_option("--effect", syo_.effect, "The hidden effects: none, or NAME[=VALUE][+NAME[=VALUE]...] with NAME from --list-effects (VALUE: the parameter; default drawn from the seed)")->capture_default_str();
    app_->add_option("--seed", syo_.seed, "Seed (the effects' parameters; the shots' seeds, speeds and noise, shared by every effect at this seed)")->capture_default_str();
    app_->add_option("--out", out_, "Measured file to write (schema 2; the truth goes to <stem>.truth.json, the shots to <stem>_lab/)");
    app_->add_option("--model", model_, "The scenario behind the shots (default assets/scenarios/impact.yaml)");
    app_->add_option("--settings", settings_, "Loop settings (the lab's modes; default assets/loop/loop.yaml)");
    app_->add_flag("--quick", syo_.quick, "Five conditions at a coarser resolution (modes.lab_quick; for CI)");
    app_->add_option("--cache", syo_.cache_dir, "Keep each measured shot (record, velocity, photo sizes) here by its scenario's hash; data sets at the same seed reuse them");
    app_->add_flag("--list-effects", list_effects_, "Print the effects that can be hidden, one per line, and exit");
    app_->add_option("--threads", threads_, "Threads");
    app_->add_flag("--quiet", quiet_, "No progress output");
  }

  int run(const Mpi&) override {
    if (list_effects_) {
      for (const auto& e : loop::synth_effect_names()) std::printf("%s\n", e.c_str());
      return 0;
  }
  if (out_.empty()) throw InputError("--out", 0, "", "expected the measured file to write (--out M.yaml)");
  loop::SynthOptions syo = syo_;
  syo.out_file = out_;
  syo.model = !model_.empty() ? model_ : asset("scenarios/impact.yaml");
  syo.settings = !settings_.empty() ? settings_ : asset("loop/loop.yaml");
  syo.flight_camera = asset("cameras/highspeed.yaml");
  syo.tray_camera = asset("cameras/tray.yaml");
  syo.sizing_file = asset("imaging/lab_chain.yaml");
  syo.threads = threads_or_default(threads_);
  syo.progress = stage_progress("synth-lab", !quiet_, "");
  stop_on_signals();
  const auto truth = loop::synth_lab(syo);
  std::fprintf(stderr, "%scrushlab: synth-lab: %zu shots measured; wrote %s (the hidden effect in its .truth.json)\n", end_of_progress(!quiet_),
               truth["shots"].size(), out_.c_str());
  return 0;
  }

 private:
  loop::SynthOptions syo_;
  std::string out_, model_, settings_;
  bool list_effects_ = false, quiet_ = false;
  int threads_ = 0;
};

}  // namespace

std::unique_ptr<Command> make_synth_lab_command(CLI::App& app) { return std::make_unique<SynthLabCommand>(app); }

}  // namespace crushlab::cli
