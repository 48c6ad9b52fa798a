// crushlab score: someone else's instance segmentation against crushlab's truth (COCO AP, counts, PSD).
#include <cstdio>
#include <string>

#include "command.hpp"
#include "crushlab/lab/score.hpp"

namespace crushlab::cli {

namespace {

class ScoreCommand final : public Command {
 public:
  explicit ScoreCommand(CLI::App& app) {
    app_ = app.add_subcommand("score",
                              "Score an instance segmentation (a label image or COCO results JSON) against crushlab's truth (annotations.coco.json): "
                              "COCO mask AP@[.5:.95], AP50, AP75, AR, count recall/precision at IoU 0.5 and the PSD agreement");
    app_->add_option("--truth", truth_, "COCO ground truth: the annotations.coco.json render writes beside its frames and tray photos")->required();
    app_->add_option("--masks", masks_, "Label image of the segmentation (8- or 16-bit PNG/TIFF, 0 = background, one value per object)");
    app_->add_option("--results", results_, "COCO results JSON of the segmentation: [{image_id, category_id, segmentation (RLE), score}]");
    app_->add_option("--image", image_, "With --masks: the truth image it segments (file_name or id; default the only one)");
    app_->add_option("--mm-per-px", mm_, "Scale for the PSD (default: the truth image's crushlab_mm_per_px, tray photos)")->check(CLI::PositiveNumber);
    app_->add_option("--out", out_dir_, "Output directory (score.json, score.md, matches.csv)")->required();
    app_->add_flag("--force", force_, "Replace an earlier crushlab output in --out (a folder crushlab did not write is refused)");
  }

  int run(const Mpi&) override {
    lab::ScoreOptions so;
    so.truth = truth_, so.masks = masks_, so.results = results_, so.image = image_, so.out_dir = out_dir_, so.replace_outputs = force_;
    if (mm_ > 0.0) so.mm_per_px = mm_;
    const auto r = lab::score_command(so);
    std::fprintf(stderr, "crushlab: scored %ld detections against %ld truth pieces: AP %.3f, AP50 %.3f, AR %.3f, count recall %.3f, precision %.3f; wrote %s\n",
                 r["detection_count"].get<long>(), r["truth_count"].get<long>(), r["ap"].get<double>(), r["ap50"].get<double>(), r["ar"].get<double>(),
                 r["count_recall"].get<double>(), r["count_precision"].get<double>(), out_dir_.c_str());
    return 0;
  }

 private:
  bool force_ = false;
  std::string truth_, masks_, results_, image_, out_dir_;
  double mm_ = 0.0;
};

}  // namespace

std::unique_ptr<Command> make_score_command(CLI::App& app) { return std::make_unique<ScoreCommand>(app); }

}  // namespace crushlab::cli
