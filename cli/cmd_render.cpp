// crushlab render: high-speed-camera frames or the tray photo of a run.
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "command.hpp"
#include "crushlab/core/error.hpp"
#include "crushlab/render/render_run.hpp"

namespace crushlab::cli {

namespace {

class RenderCommand final : public Command {
 public:
  explicit RenderCommand(CLI::App& app) {
    app_ = app.add_subcommand("render", "High-speed-camera frames of a run, with masks, depth and truth per frame");
    app_->add_option("run_dir", run_dir_, "A run directory written by 'crushlab run' (its scenario.yaml is re-simulated)")->required();
    app_->add_option("--out", out_dir_, "Output directory (flight: frame_NNNN.png, mask_NNNN.png, depth_NNNN.tiff, frame_NNNN.json, contact_sheet.png, impact.avi; tray: tray.png, tray_mask.png, tray_depth.tiff, tray.json)")->required();
    app_->add_flag("--force", force_, "Replace an earlier crushlab output in --out (a folder crushlab did not write is refused)");
    app_->add_option("--scene", scene_, "flight: the high-speed camera's side view of the impact; tray: the collected fragments, settled and laid out (--layout) under a top-down camera")
        ->check(CLI::IsMember({"flight", "tray"}))->capture_default_str();
    app_->add_option("--look", look_, "dem: sub-spheres coloured by type (paper Fig. 3); photo: rock pieces from Voronoi cells, limestone material (default: photo)")
        ->check(CLI::IsMember({"dem", "photo"}));
    app_->add_option("--camera", camera_file_, "Camera file (OpenCV FileStorage YAML; default assets/cameras/highspeed.yaml, or tray.yaml for --scene tray)");
    app_->add_option("--layout", layout_, "Tray: rows (apart), touching (rows, neighbours' footprints touch) or scattered (poured, settled together as a pile)")
        ->check(CLI::IsMember({"rows", "touching", "scattered"}))->capture_default_str();
    app_->add_flag("--touching", touching_, "Tray: the same as --layout touching");
    app_->add_option("--min-sieve-mm", min_sieve_mm_, "Tray: only fragments retained on this sieve (the lab sizes > 4.75 mm optically)")->capture_default_str();
    app_->add_option("--export-meshes", export_meshes_, "Photo look: also write the fragment meshes of each frame (obj, ply or gltf)")
        ->check(CLI::IsMember({"obj", "ply", "gltf"}));
    app_->add_option("--times", times_us_, "Frame times in us after first contact (default 0,78,152,295: the paper's Figure 7)")->delimiter(',');
    app_->add_option("--fps", fps_, "Frames at this rate instead of --times")->check(CLI::PositiveNumber);
    app_->add_option("--from", from_us_, "With --fps: first frame in us after contact (default: five frames of free flight)");
    app_->add_option("--to", to_us_, "With --fps: last frame (us after contact)")->capture_default_str();
    app_->add_option("--threads", threads_, "Threads (simulation and llvmpipe)");
  }

  int run(const Mpi&) override {
    render::RenderRunOptions ro;
    ro.run_dir = run_dir_;
    ro.out_dir = out_dir_;
    ro.replace_outputs = force_;
    ro.scene = scene_;
    ro.look = look_.empty() ? "photo" : look_;
    ro.camera_file = !camera_file_.empty() ? camera_file_ : asset(scene_ == "tray" ? "cameras/tray.yaml" : "cameras/highspeed.yaml");
    if (touching_ && layout_ != "rows" && layout_ != "touching") throw InputError("--touching", 0, "", "expected it without --layout " + layout_);
    ro.layout = touching_ ? "touching" : layout_;
    ro.min_sieve_mm = min_sieve_mm_;
    ro.export_meshes = export_meshes_;
    if (!times_us_.empty()) ro.times_us = times_us_;
    ro.fps = fps_;
    ro.from_us = from_us_;
    ro.to_us = to_us_;
    ro.threads = threads_or_default(threads_);
    const auto res = render::render_run(ro);
    if (scene_ == "tray")
      std::fprintf(stderr, "crushlab: tray photo of %zu fragments of %s (%s look, %s); wrote %s (tray.png, tray_mask.png, tray.json)\n",
                   res["frames"][0]["fragments_in_view"].get<size_t>(), run_dir_.c_str(), ro.look.c_str(), res["gl"].get<std::string>().c_str(),
                   out_dir_.c_str());
    else
      std::fprintf(stderr, "crushlab: rendered %zu frames of %s (%s look, %s); wrote %s (contact_sheet.png, render.json)\n", res["frames"].size(),
                   run_dir_.c_str(), ro.look.c_str(), res["gl"].get<std::string>().c_str(), out_dir_.c_str());
    return 0;
  }

 private:
  bool force_ = false;
  std::string run_dir_, out_dir_, camera_file_, scene_ = "flight", look_, export_meshes_;
  bool touching_ = false;
  std::string layout_ = "rows";
  double min_sieve_mm_ = 0.0;
  std::vector<double> times_us_;
  double fps_ = 0.0, from_us_ = std::numeric_limits<double>::quiet_NaN(), to_us_ = 300.0;
  int threads_ = 0;
};

}  // namespace

std::unique_ptr<Command> make_render_command(CLI::App& app) { return std::make_unique<RenderCommand>(app); }

}  // namespace crushlab::cli
