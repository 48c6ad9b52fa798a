// crushlab calibrate: a camera file from chessboard photos.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "command.hpp"
#include "crushlab/core/error.hpp"
#include "crushlab/imaging/calibration.hpp"

namespace crushlab::cli {

namespace {

class CalibrateCommand final : public Command {
 public:
  explicit CalibrateCommand(CLI::App& app) {
    app_ = app.add_subcommand("calibrate", "Camera calibration from chessboard photos (OpenCV), written as a camera file");
    app_->add_option("images", images_, "Chessboard images")->required();
    app_->add_option("--board", board_, "Inner corners, columns x rows")->capture_default_str();
    app_->add_option("--square", square_mm_, "Square side (mm)")->capture_default_str()->check(CLI::PositiveNumber);
    app_->add_option("--out", out_, "Camera file to write (OpenCV FileStorage YAML)")->required();
  }

  int run(const Mpi&) override {
    int bw = 0, bh = 0;
    if (std::sscanf(board_.c_str(), "%dx%d", &bw, &bh) != 2) throw InputError("--board", 0, "", "expected columns x rows, like 9x6");
    const std::vector<std::filesystem::path> files(images_.begin(), images_.end());
    const auto res = imaging::calibrate_chessboard(files, {bw, bh}, 1e-3 * square_mm_);
    res.camera.save(out_);
    std::fprintf(stderr, "crushlab: calibrated from %zu of %zu images: RMS reprojection error %.3f px, fx %.1f px, fy %.1f px; wrote %s\n", res.used.size(),
                 files.size(), res.rms_px, res.camera.K(0, 0), res.camera.K(1, 1), out_.c_str());
    for (const auto& r : res.rejected) std::fprintf(stderr, "crushlab: no %s board found in %s\n", board_.c_str(), r.c_str());
    return 0;
  }

 private:
  std::vector<std::string> images_;
  std::string board_ = "9x6", out_;
  double square_mm_ = 25.0;
};

}  // namespace

std::unique_ptr<Command> make_calibrate_command(CLI::App& app) { return std::make_unique<CalibrateCommand>(app); }

}  // namespace crushlab::cli
