// crushlab validate-sizing: the measurement chain against the exact truth.
#include <cstdio>
#include <string>
#include <vector>

#include "command.hpp"
#include "crushlab/core/error.hpp"
#include "crushlab/lab/validate_sizing.hpp"

namespace crushlab::cli {

namespace {

class ValidateCommand final : public Command {
 public:
  explicit ValidateCommand(CLI::App& app) {
    app_ = app.add_subcommand("validate-sizing", "Render a run's flight footage and tray photo, measure them with imaging/, score against the exact truth");
    app_->add_option("run_dir", run_, "A run directory written by 'crushlab run'")->required();
    app_->add_option("--out", out_dir_, "Output directory (validation.json, report.md, matches.csv, matches_scattered.csv, flight/, tray/, tray_scattered/, *_size/)")->required();
    app_->add_flag("--force", force_, "Replace an earlier crushlab output in --out (a folder crushlab did not write is refused)");
    app_->add_option("--look", vo_.look, "photo or dem")->check(CLI::IsMember({"dem", "photo"}))->capture_default_str();
    app_->add_option("--layout", vo_.layout, "The tray scored in full: rows (apart), touching (rows, footprints touch: tests the split) or scattered (poured)")
        ->check(CLI::IsMember({"rows", "touching", "scattered"}))->capture_default_str();
    app_->add_flag("--touching", touching_, "The same as --layout touching (with --layout rows too)");
    app_->add_flag("--no-scattered", no_scattered_, "Skip the second, scattered tray's scores (recall, precision, sizes of a poured pile)");
    app_->add_flag("--sweep", sweep_, "Repeat over a grid of exposure, noise and resolution (assets/imaging/sweep.yaml): sweep.csv, sweep.png");
    app_->add_option("--sweep-file", sweep_file_, "The sweep's grid (FileStorage YAML: exposure_s, read_noise_e, resolution_px)");
    app_->add_option("--sizing", sizing_file_, "Sizing parameters (default assets/imaging/sizing.yaml)");
    app_->add_option("--threads", threads_, "Threads");
  }

  int run(const Mpi&) override {
    lab::ValidateOptions vo = vo_;
    vo.run_dir = run_;
    vo.out_dir = out_dir_;
    vo.replace_outputs = force_;
    if (touching_ && vo.layout != "rows" && vo.layout != "touching") throw InputError("--touching", 0, "", "expected it without --layout " + vo.layout);
    if (touching_) vo.layout = "touching";
    vo.score_scattered = !no_scattered_;
    vo.flight_camera = asset("cameras/highspeed.yaml");
    vo.tray_camera = asset("cameras/tray.yaml");
    vo.sizing_file = !sizing_file_.empty() ? sizing_file_ : asset("imaging/sizing.yaml");
    vo.threads = threads_or_default(threads_);
    if (sweep_) {
      const auto grid = lab::load_sweep_grid(!sweep_file_.empty() ? sweep_file_ : asset("imaging/sweep.yaml"));
      const auto res = lab::sweep_sizing(vo, grid);
      std::fprintf(stderr, "crushlab: sizing sweep of %zu cases; wrote %s (sweep.csv, sweep.png, sweep.json)\n", res["rows"].size(), out_dir_.c_str());
      return 0;
    }
    const auto v = lab::validate_sizing(vo);
    std::fprintf(stderr,
                 "crushlab: validation (%s tray): velocity rel. error %.2e, recall %.3f, precision %.3f, median size error %.3f, psd_agreement %.4f "
                 "(image only %.4f; photo mass %.3f of the feed, its classes' shares %.4f)\n",
                 vo.layout.c_str(), v["velocity_rel_error"].get<double>(), v["count_recall"].get<double>(), v["count_precision"].get<double>(),
                 v["median_size_rel_error"].get<double>(), v["psd_agreement"].get<double>(), v["psd_agreement_image_only"].get<double>(),
                 v["photo_mass_fraction"].get<double>(), v["psd_agreement_image_relative"].get<double>());
    if (v.contains("scattered"))
      std::fprintf(stderr, "crushlab: scattered tray: recall %.3f, precision %.3f, median size error %.3f, psd_agreement_image_only %.4f\n",
                   v["scattered"]["count_recall"].get<double>(), v["scattered"]["count_precision"].get<double>(),
                   v["scattered"]["median_size_rel_error"].get<double>(), v["scattered"]["psd_agreement_image_only"].get<double>());
    std::fprintf(stderr, "crushlab: wrote %s (validation.json, report.md)\n", out_dir_.c_str());
    return 0;
  }

 private:
  bool force_ = false;
  lab::ValidateOptions vo_;
  std::string run_, out_dir_, sweep_file_, sizing_file_;
  bool sweep_ = false, touching_ = false, no_scattered_ = false;
  int threads_ = 0;
};

}  // namespace

std::unique_ptr<Command> make_validate_command(CLI::App& app) { return std::make_unique<ValidateCommand>(app); }

}  // namespace crushlab::cli
