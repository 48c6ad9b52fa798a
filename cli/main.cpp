// crushlab: the one executable. It parses arguments and calls one library function per subcommand.
#include <malloc.h>
#include <omp.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <limits>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fmt/format.h>

#include "crushlab/imaging.hpp"
#include "crushlab/loop.hpp"
#include "crushlab/render.hpp"
#include "crushlab/sim.hpp"
#include "mpi_gather.hpp"

namespace {

std::atomic<bool> g_stop{false};  // set by SIGINT/SIGTERM; the run stops and is marked interrupted
extern "C" void on_signal(int) { g_stop = true; }

// A progress bar on a terminal, plain lines every 10 % otherwise.
class Progress {
 public:
  explicit Progress(bool quiet) : quiet_(quiet), tty_(::isatty(STDERR_FILENO) != 0), start_(std::chrono::steady_clock::now()) {}
  bool operator()(const crushlab::sim::RunProgress& p) {
    if (quiet_) return !g_stop;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (p.fraction < 1.0 && el - last_draw_ < 0.1) return !g_stop;  // at most 10 redraws a second
    last_draw_ = el;
    const double eta = p.fraction > 0 ? el * (1.0 - p.fraction) / p.fraction : 0.0;
    if (tty_) {
      const int w = 40, fill = static_cast<int>(p.fraction * w);
      std::fprintf(stderr, "\r[%s%s] %5.1f%%  t=%.4g s  steps=%ld  eta %.1f s ", std::string(fill, '#').c_str(),
                   std::string(w - fill, ' ').c_str(), 100.0 * p.fraction, p.time_s, p.steps, eta);
      if (p.fraction >= 1.0) std::fprintf(stderr, "\n");
    } else if (static_cast<int>(p.fraction * 10) > last_decile_) {
      last_decile_ = static_cast<int>(p.fraction * 10);
      std::fprintf(stderr, "progress %3.0f%%  t=%.4g s  steps=%ld  elapsed %.1f s\n", 100.0 * p.fraction, p.time_s, p.steps, el);
    }
    return !g_stop;
  }

 private:
  bool quiet_, tty_;
  int last_decile_ = -1;
  double last_draw_ = -1.0;
  std::chrono::steady_clock::time_point start_;
};

int threads_or_default(int t) { return t > 0 ? t : omp_get_max_threads(); }

}  // namespace

int main(int argc, char** argv) {
  // Frames and pair lists are large and short-lived: keep them in the heap instead of mapping and
  // unmapping them each time (page faults cost a 4x slower render loop on this VM).
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  CLI::App app{"crushlab: a rock-crushing lab in software (DEM impact, high-speed camera, image sizing, model-data loop)"};
  app.set_version_flag("--version", std::string(CRUSHLAB_VERSION));
  app.require_subcommand(1);

  std::string scenario_file, out_dir;
  std::vector<std::string> overrides;
  std::optional<std::uint64_t> seed;
  int threads = 0;
  bool quiet = false;
  CLI::App* run = app.add_subcommand("run", "Run a scenario and write its run directory (summary.json, CSVs)");
  run->add_option("scenario", scenario_file, "Scenario file (YAML, keys in assets/README.md)")->required();
  run->add_option("--out", out_dir, "Output directory (created)")->required();
  run->add_option("--seed", seed, "Seed (replaces the scenario's)");
  run->add_option("--set", overrides, "Override a key: dotted.key=value (value in YAML syntax; lists index by number)")
      ->take_all();
  run->add_option("--threads", threads, "Threads (default: OMP_NUM_THREADS or all cores); results do not depend on it");
  run->add_flag("--quiet", quiet, "No progress output");

  std::string campaign_file;
  std::optional<int> repeats;
  CLI::App* campaign = app.add_subcommand("campaign", "Run a campaign (conditions x repeats) over threads, and MPI ranks under mpirun");
  campaign->add_option("campaign", campaign_file, "Campaign file (YAML), e.g. assets/campaigns/paper.yaml")->required();
  campaign->add_option("--out", out_dir, "Output directory (campaign.json, campaign.csv, plots/, runs/)")->required();
  campaign->add_option("--repeats", repeats, "Repeats per condition (replaces the file's)");
  campaign->add_option("--threads", threads, "Threads (runs in parallel, one thread each)");
  campaign->add_flag("--quiet", quiet, "No progress output");

  std::string run_dir, camera_file;
  std::string scene = "flight", look, export_meshes;
  bool touching = false;
  double min_sieve_mm = 0.0;
  std::vector<double> times_us;
  double fps = 0.0, from_us = std::numeric_limits<double>::quiet_NaN(), to_us = 300.0;
  CLI::App* render = app.add_subcommand("render", "High-speed-camera frames of a run, with masks, depth and truth per frame");
  render->add_option("run_dir", run_dir, "A run directory written by 'crushlab run' (its scenario.yaml is re-simulated)")->required();
  render->add_option("--out", out_dir, "Output directory (flight: frame_NNNN.png, mask_NNNN.png, depth_NNNN.tiff, frame_NNNN.json, contact_sheet.png, impact.avi; tray: tray.png, tray_mask.png, tray_depth.tiff, tray.json)")->required();
  render->add_option("--scene", scene, "flight: the high-speed camera's side view of the impact; tray: the collected fragments, settled and laid out apart under a top-down camera")
      ->check(CLI::IsMember({"flight", "tray"}))->capture_default_str();
  render->add_option("--look", look, "dem: sub-spheres coloured by type (paper Fig. 3); photo: rock pieces from Voronoi cells, limestone material (default: photo)")
      ->check(CLI::IsMember({"dem", "photo"}));
  render->add_option("--camera", camera_file, "Camera file (OpenCV FileStorage YAML; default assets/cameras/highspeed.yaml, or tray.yaml for --scene tray)");
  render->add_flag("--touching", touching, "Tray: lay fragments with touching footprints (to test splitting)");
  render->add_option("--min-sieve-mm", min_sieve_mm, "Tray: only fragments retained on this sieve (the lab sizes > 4.75 mm optically)")->capture_default_str();
  render->add_option("--export-meshes", export_meshes, "Photo look: also write the fragment meshes of each frame (obj, ply or gltf)")
      ->check(CLI::IsMember({"obj", "ply", "gltf"}));
  render->add_option("--times", times_us, "Frame times in us after first contact (default 0,78,152,295: the paper's Figure 7)")->delimiter(',');
  render->add_option("--fps", fps, "Frames at this rate instead of --times")->check(CLI::PositiveNumber);
  render->add_option("--from", from_us, "With --fps: first frame in us after contact (default: five frames of free flight)");
  render->add_option("--to", to_us, "With --fps: last frame (us after contact)")->capture_default_str();
  render->add_option("--threads", threads, "Threads (simulation and llvmpipe)");

  std::vector<std::string> calib_images;
  std::string board = "9x6", calib_out;
  double square_mm = 25.0;
  CLI::App* calibrate = app.add_subcommand("calibrate", "Camera calibration from chessboard photos (OpenCV), written as a camera file");
  calibrate->add_option("images", calib_images, "Chessboard images")->required();
  calibrate->add_option("--board", board, "Inner corners, columns x rows")->capture_default_str();
  calibrate->add_option("--square", square_mm, "Square side (mm)")->capture_default_str()->check(CLI::PositiveNumber);
  calibrate->add_option("--out", calib_out, "Camera file to write (OpenCV FileStorage YAML)")->required();

  crushlab::imaging::SizeOptions so;
  std::string size_input, size_calib, size_background, sizing_file, plane_point, plane_normal;
  double size_fps = 0.0, scale_mm = 0.0;
  CLI::App* size = app.add_subcommand("size", "Video size-detection: fragment sizes, PSD and impact velocity from frames, a video or a photo");
  size->add_option("input", size_input, "A folder of frames (frame_NNNN.png with frame_NNNN.json, as render writes), a video or one image")->required();
  size->add_option("--calib", size_calib, "Camera file (OpenCV FileStorage YAML: camera_matrix, distortion_coefficients, pose)");
  size->add_option("--out", out_dir, "Output directory (sizes.csv, psd.csv, velocity.json, overlay_NNNN.png, size.json)")->required();
  size->add_option("--background", size_background, "The empty scene (default: background.png in the frames' folder)");
  size->add_option("--sizing", sizing_file, "Sizing parameters (FileStorage YAML; default assets/imaging/sizing.yaml)");
  size->add_option("--fps", size_fps, "Frame rate, when the frames carry no times")->check(CLI::PositiveNumber);
  size->add_option("--scale-mm-per-px", scale_mm, "A uniform scale (scale bar) instead of the camera's pose")->check(CLI::PositiveNumber);
  size->add_option("--plane-point", plane_point, "x,y,z (m): a point of the measuring plane (default 0,0,0: the plate's centre, the tray)");
  size->add_option("--plane-normal", plane_normal, "x,y,z: the plane's normal (default: facing the camera)");
  size->add_option("--feed-mass-kg", so.feed_mass_kg, "Feed mass: what the images miss is reported as undetected");
  size->add_option("--psd-frame", so.psd_frame, "Frame index for psd.csv (default: the last)");
  size->add_option("--frame-a", so.velocity.frame_a, "Two-point velocity: frame index of point A (default: the first free-flight frame)");
  size->add_option("--frame-b", so.velocity.frame_b, "Two-point velocity: frame index of point B (default: the last free-flight frame)");
  size->add_option("--gate-a", so.velocity.gate_a_px, "Light gate A: image row (px) the particle's centroid crosses");
  size->add_option("--gate-b", so.velocity.gate_b_px, "Light gate B: image row (px)");
  bool not_sphere = false;
  size->add_flag("--not-sphere", not_sphere, "The flying body is not a sphere: no silhouette perspective correction of the velocity");
  size->add_option("--threads", threads, "Threads (OpenCV)");

  crushlab::loop::ValidateOptions vo;
  std::string v_run, sweep_file;
  bool sweep = false;
  CLI::App* validate = app.add_subcommand("validate-sizing", "Render a run's flight footage and tray photo, measure them with imaging/, score against the exact truth");
  validate->add_option("run_dir", v_run, "A run directory written by 'crushlab run'")->required();
  validate->add_option("--out", out_dir, "Output directory (validation.json, report.md, matches.csv, flight/, tray/, *_size/)")->required();
  validate->add_option("--look", vo.look, "photo or dem")->check(CLI::IsMember({"dem", "photo"}))->capture_default_str();
  validate->add_flag("--touching", vo.touching, "Lay the tray's fragments touching (tests the watershed split)");
  validate->add_flag("--sweep", sweep, "Repeat over a grid of exposure, noise and resolution (assets/imaging/sweep.yaml): sweep.csv, sweep.png");
  validate->add_option("--sweep-file", sweep_file, "The sweep's grid (FileStorage YAML: exposure_s, read_noise_e, resolution_px)");
  validate->add_option("--sizing", sizing_file, "Sizing parameters (default assets/imaging/sizing.yaml)");
  validate->add_option("--threads", threads, "Threads");

  crushlab::imaging::CompareOptions co;
  std::string c_render, c_photo, c_rcal, c_pcal, c_rbg, c_pbg;
  double c_scale = 0.0, c_rscale = 0.0, c_pscale = 0.0;
  CLI::App* compare = app.add_subcommand("compare", "Size a rendered frame and a lab photo with the same pipeline; compare PSDs and shape descriptors");
  compare->add_option("--render", c_render, "Rendered frame (e.g. a tray.png)")->required();
  compare->add_option("--photo", c_photo, "Lab photo")->required();
  compare->add_option("--out", out_dir, "Output directory (compare.json, descriptors.csv, compare.png)")->required();
  compare->add_option("--scale-mm-per-px", c_scale, "One scale for both images")->check(CLI::PositiveNumber);
  compare->add_option("--render-scale-mm-per-px", c_rscale, "Scale of the rendered frame")->check(CLI::PositiveNumber);
  compare->add_option("--photo-scale-mm-per-px", c_pscale, "Scale of the photo")->check(CLI::PositiveNumber);
  compare->add_option("--render-calib", c_rcal, "Camera file of the rendered frame (instead of a scale)");
  compare->add_option("--photo-calib", c_pcal, "Camera file of the photo (instead of a scale)");
  compare->add_option("--render-background", c_rbg, "Empty scene of the rendered frame");
  compare->add_option("--photo-background", c_pbg, "Empty scene of the photo");
  compare->add_option("--sizing", sizing_file, "Sizing parameters (default assets/imaging/sizing.yaml)");

  crushlab::loop::LoopOptions lo;
  std::string loop_measured, loop_model, loop_settings, loop_cache;
  bool loop_quick = false;
  CLI::App* loop = app.add_subcommand("loop", "Model against measurements: residuals, the candidate effect that explains them (or none, or unexplained), error before and after");
  loop->add_option("--measured", loop_measured, "Measured data (schema 2, assets/measured/README.md)")->required();
  loop->add_option("--out", out_dir, "Output directory (loop.json, report.md, residuals.csv, plots/*.png, cache/, runs/)")->required();
  loop->add_option("--model", loop_model, "The model's scenario (default assets/scenarios/impact.yaml)");
  loop->add_option("--settings", loop_settings, "Loop settings: modes, noise floors, decision rule, candidates (default assets/loop/loop.yaml)");
  loop->add_option("--cache", loop_cache, "Run cache shared between loops of one build (default OUT/cache)");
  loop->add_flag("--quick", loop_quick, "Coarser model, fewer repeats (modes.quick in the settings; for CI)");
  loop->add_option("--threads", threads, "Threads (runs in parallel, one thread each); results do not depend on it");
  loop->add_flag("--quiet", quiet, "No progress output");

  crushlab::loop::SynthOptions syo;
  std::string synth_out;
  bool list_effects = false;
  CLI::App* synth = app.add_subcommand("synth-lab", "Measured data with a hidden effect, made through the whole chain (simulation, rendering, image sizing, sieving)");
  synth->add_option("--effect", syo.effect, "The hidden effect: none, or one of --list-effects")->capture_default_str();
  synth->add_option("--seed", syo.seed, "Seed (the effect's parameter, the shots' seeds and speeds, the noise)")->capture_default_str();
  synth->add_option("--out", synth_out, "Measured file to write (schema 2; the truth goes to <stem>.truth.json, the shots to <stem>_lab/)");
  synth->add_option("--model", loop_model, "The scenario behind the shots (default assets/scenarios/impact.yaml)");
  synth->add_option("--settings", loop_settings, "Loop settings (the lab's modes; default assets/loop/loop.yaml)");
  synth->add_flag("--quick", syo.quick, "Four conditions at a coarser resolution (modes.lab_quick; for CI)");
  synth->add_flag("--list-effects", list_effects, "Print the effects that can be hidden, one per line, and exit");
  synth->add_option("--threads", threads, "Threads");
  synth->add_flag("--quiet", quiet, "No progress output");

  CLI::App* effects = app.add_subcommand("effects", "List the candidate effects the base model lacks (off by default; scenario key effects.NAME)");

  CLI11_PARSE(app, argc, argv);
  crushlab::cli::Mpi mpi(&argc, &argv);

  try {
    if (run->parsed()) {
      const auto s = crushlab::sim::load_scenario(scenario_file, overrides, seed);
      std::signal(SIGINT, on_signal);
      std::signal(SIGTERM, on_signal);
      Progress progress(quiet);
      crushlab::sim::RunOptions opt;
      opt.out_dir = out_dir;
      opt.threads = threads_or_default(threads);
      opt.progress = [&](const crushlab::sim::RunProgress& p) { return progress(p); };
      const auto res = crushlab::sim::run_scenario(s, opt);
      const auto& perf = res.summary["performance"];
      std::fprintf(stderr, "crushlab: %s: %ld steps of %.4g s, %zu spheres, %.3g particle-steps/s on %d thread(s); wrote %s/summary.json\n",
                   res.complete ? "complete" : "INTERRUPTED (partial result, marked in summary.json and run.status)",
                   res.summary["time"]["steps"].get<long>(), res.summary["time"]["step_s"].get<double>(),
                   s.spheres.size(), perf["particle_steps_per_s"].get<double>(), perf["threads"].get<int>(), out_dir.c_str());
      return res.complete ? 0 : 130;
    }
    if (render->parsed()) {
      crushlab::render::RenderRunOptions ro;
      ro.run_dir = run_dir;
      ro.out_dir = out_dir;
      ro.scene = scene;
      ro.look = look.empty() ? "photo" : look;
      ro.camera_file = !camera_file.empty() ? camera_file
                                            : std::string(CRUSHLAB_ASSETS_DIR) + (scene == "tray" ? "/cameras/tray.yaml" : "/cameras/highspeed.yaml");
      ro.touching = touching;
      ro.min_sieve_mm = min_sieve_mm;
      ro.export_meshes = export_meshes;
      if (!times_us.empty()) ro.times_us = times_us;
      ro.fps = fps;
      ro.from_us = from_us;
      ro.to_us = to_us;
      ro.threads = threads_or_default(threads);
      const auto res = crushlab::render::render_run(ro);
      if (scene == "tray")
        std::fprintf(stderr, "crushlab: tray photo of %zu fragments of %s (%s look, %s); wrote %s (tray.png, tray_mask.png, tray.json)\n",
                     res["frames"][0]["fragments_in_view"].get<size_t>(), run_dir.c_str(), ro.look.c_str(),
                     res["gl"].get<std::string>().c_str(), out_dir.c_str());
      else
        std::fprintf(stderr, "crushlab: rendered %zu frames of %s (%s look, %s); wrote %s (contact_sheet.png, render.json)\n",
                     res["frames"].size(), run_dir.c_str(), ro.look.c_str(), res["gl"].get<std::string>().c_str(), out_dir.c_str());
      return 0;
    }
    if (synth->parsed()) {
      if (list_effects) {
        for (const auto& e : crushlab::loop::synth_effect_names()) std::printf("%s\n", e.c_str());
        return 0;
      }
      if (synth_out.empty()) throw crushlab::InputError("--out", 0, "", "expected the measured file to write (--out M.yaml)");
      const std::string assets = CRUSHLAB_ASSETS_DIR;
      syo.out_file = synth_out;
      syo.model = !loop_model.empty() ? loop_model : assets + "/scenarios/impact.yaml";
      syo.settings = !loop_settings.empty() ? loop_settings : assets + "/loop/loop.yaml";
      syo.flight_camera = assets + "/cameras/highspeed.yaml";
      syo.tray_camera = assets + "/cameras/tray.yaml";
      syo.sizing_file = assets + "/imaging/sizing.yaml";
      syo.threads = threads_or_default(threads);
      const auto t0 = std::chrono::steady_clock::now();
      syo.progress = [&](const std::string& stage, int done, int total) {
        if (!quiet)
          std::fprintf(stderr, "%ssynth-lab: %s %d of %d, %.1f s%s", ::isatty(STDERR_FILENO) ? "\r" : "", stage.c_str(), done, total,
                       std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), ::isatty(STDERR_FILENO) ? "  " : "\n");
        return !g_stop;
      };
      std::signal(SIGINT, on_signal);
      std::signal(SIGTERM, on_signal);
      const auto truth = crushlab::loop::synth_lab(syo);
      std::fprintf(stderr, "%scrushlab: synth-lab: %zu shots measured; wrote %s (the hidden effect in its .truth.json)\n",
                   !quiet && ::isatty(STDERR_FILENO) ? "\n" : "", truth["shots"].size(), synth_out.c_str());
      return 0;
    }
    if (loop->parsed()) {
      const std::string assets = CRUSHLAB_ASSETS_DIR;
      lo.measured = loop_measured;
      lo.out_dir = out_dir;
      lo.model = !loop_model.empty() ? loop_model : assets + "/scenarios/impact.yaml";
      lo.settings = !loop_settings.empty() ? loop_settings : assets + "/loop/loop.yaml";
      lo.cache_dir = loop_cache;
      lo.sizing_file = assets + "/imaging/sizing.yaml";
      lo.quick = loop_quick;
      lo.threads = threads_or_default(threads);
      lo.mpi_rank = mpi.rank();
      lo.mpi_size = mpi.size();
      if (mpi.size() > 1) lo.allgather = [&](const auto& local) { return mpi.gather(local, true); };
      const bool show = !quiet && mpi.rank() == 0;
      const auto t0 = std::chrono::steady_clock::now();
      lo.progress = [&](const std::string& stage, int done, int total) {
        if (show)
          std::fprintf(stderr, "%sloop: %s: %d of %d runs on this rank, %.1f s%s", ::isatty(STDERR_FILENO) ? "\r" : "", stage.c_str(), done, total,
                       std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), ::isatty(STDERR_FILENO) ? "  " : "\n");
        return !g_stop;
      };
      std::signal(SIGINT, on_signal);
      std::signal(SIGTERM, on_signal);
      const auto res = crushlab::loop::run_loop(lo);
      if (mpi.rank() == 0)
        std::fprintf(stderr, "%scrushlab: loop: %s; error %.3f -> %.3f (held out %.3f); %.1f s; wrote %s (loop.json, report.md, plots/)\n",
                     show && ::isatty(STDERR_FILENO) ? "\n" : "", res["effect"].get<std::string>().c_str(), res["error_before"].get<double>(),
                     res["error_after"].get<double>(), res["error_after_held_out"].get<double>(), res["performance"]["wall_s"].get<double>(), out_dir.c_str());
      return 0;
    }
    if (effects->parsed()) {
      for (const auto& e : crushlab::sim::effect_library()) {
        std::printf("%s  [%s]\n  model:  %s\n  source: %s\n", e.name.c_str(), e.where.c_str(), e.model.c_str(), e.source.c_str());
        for (const auto& p : e.parameters)
          std::printf("  effects.%s.%s = %g %s  (%s)\n", e.name.c_str(), p.key.c_str(), p.default_value, p.unit.c_str(), p.meaning.c_str());
        std::printf("\n");
      }
      for (const auto& e : crushlab::loop::measurement_effect_library())
        std::printf("%s  [measurement chain]\n  model:  %s\n  source: %s\n  parameter: %s (%s)\n\n", e.name.c_str(), e.model.c_str(),
                    e.source.c_str(), e.parameter.c_str(), e.unit.c_str());
      return 0;
    }
    if (calibrate->parsed()) {
      int bw = 0, bh = 0;
      if (std::sscanf(board.c_str(), "%dx%d", &bw, &bh) != 2) throw crushlab::InputError("--board", 0, "", "expected columns x rows, like 9x6");
      std::vector<std::filesystem::path> files(calib_images.begin(), calib_images.end());
      const auto res = crushlab::imaging::calibrate_chessboard(files, {bw, bh}, 1e-3 * square_mm);
      res.camera.save(calib_out);
      std::fprintf(stderr, "crushlab: calibrated from %zu of %zu images: RMS reprojection error %.3f px, fx %.1f px, fy %.1f px; wrote %s\n",
                   res.used.size(), files.size(), res.rms_px, res.camera.K(0, 0), res.camera.K(1, 1), calib_out.c_str());
      for (const auto& r : res.rejected) std::fprintf(stderr, "crushlab: no %s board found in %s\n", board.c_str(), r.c_str());
      return 0;
    }
    if (size->parsed()) {
      auto vec3 = [](const std::string& text, const char* key) {
        cv::Vec3d v;
        if (std::sscanf(text.c_str(), "%lf,%lf,%lf", &v[0], &v[1], &v[2]) != 3) throw crushlab::InputError(key, 0, "", "expected x,y,z");
        return v;
      };
      so.input = size_input;
      so.calib = size_calib;
      so.out_dir = out_dir;
      so.background = size_background;
      so.sizing_file = !sizing_file.empty() ? sizing_file : std::string(CRUSHLAB_ASSETS_DIR) + "/imaging/sizing.yaml";
      so.fps = size_fps;
      if (scale_mm > 0.0) so.mm_per_px = scale_mm;
      if (!plane_point.empty()) so.plane_point = vec3(plane_point, "--plane-point");
      if (!plane_normal.empty()) so.plane_normal = vec3(plane_normal, "--plane-normal");
      so.threads = threads_or_default(threads);
      so.sphere = !not_sphere;
      const auto res = crushlab::imaging::size_command(so);
      const auto& v = res["velocity"];
      std::fprintf(stderr, "crushlab: sized %zu frame(s): %zu fragments in %s; velocity %s; wrote %s (sizes.csv, psd.csv, velocity.json, overlays)\n",
                   res["frames"].size(), res["frames"].back()["fragments"].get<size_t>(), res["psd_frame"].get<std::string>().c_str(),
                   v["measured"].get<bool>() ? fmt::format("{:.4f} +- {:.4f} m/s", v["velocity_mps"].get<double>(), v["uncertainty_mps"].get<double>()).c_str()
                                             : v["reason"].get<std::string>().c_str(),
                   out_dir.c_str());
      return 0;
    }
    if (validate->parsed()) {
      const std::string assets = CRUSHLAB_ASSETS_DIR;
      vo.run_dir = v_run;
      vo.out_dir = out_dir;
      vo.flight_camera = assets + "/cameras/highspeed.yaml";
      vo.tray_camera = assets + "/cameras/tray.yaml";
      vo.sizing_file = !sizing_file.empty() ? sizing_file : assets + "/imaging/sizing.yaml";
      vo.threads = threads_or_default(threads);
      if (sweep) {
        const auto grid = crushlab::loop::load_sweep_grid(!sweep_file.empty() ? sweep_file : assets + "/imaging/sweep.yaml");
        const auto res = crushlab::loop::sweep_sizing(vo, grid);
        std::fprintf(stderr, "crushlab: sizing sweep of %zu cases; wrote %s (sweep.csv, sweep.png, sweep.json)\n", res["rows"].size(), out_dir.c_str());
        return 0;
      }
      const auto v = crushlab::loop::validate_sizing(vo);
      std::fprintf(stderr, "crushlab: validation: velocity rel. error %.2e, recall %.3f, precision %.3f, median size error %.3f, psd_agreement %.4f (image only %.4f); wrote %s (validation.json, report.md)\n",
                   v["velocity_rel_error"].get<double>(), v["count_recall"].get<double>(), v["count_precision"].get<double>(),
                   v["median_size_rel_error"].get<double>(), v["psd_agreement"].get<double>(), v["psd_agreement_image_only"].get<double>(),
                   out_dir.c_str());
      return 0;
    }
    if (compare->parsed()) {
      co.render_frame = c_render;
      co.photo = c_photo;
      co.out_dir = out_dir;
      co.sizing_file = !sizing_file.empty() ? sizing_file : std::string(CRUSHLAB_ASSETS_DIR) + "/imaging/sizing.yaml";
      co.render_calib = c_rcal;
      co.photo_calib = c_pcal;
      co.render_background = c_rbg;
      co.photo_background = c_pbg;
      if (c_scale > 0.0) co.mm_per_px = c_scale;
      if (c_rscale > 0.0) co.render_mm_per_px = c_rscale;
      if (c_pscale > 0.0) co.photo_mm_per_px = c_pscale;
      const auto res = crushlab::imaging::compare_command(co);
      std::fprintf(stderr, "crushlab: compared %zu rendered with %zu photographed fragments: PSD agreement %.3f; wrote %s (compare.json, compare.png)\n",
                   res["render"]["fragments"].get<size_t>(), res["photo"]["fragments"].get<size_t>(), res["psd_agreement"].get<double>(), out_dir.c_str());
      return 0;
    }
    if (campaign->parsed()) {
      const auto c = crushlab::sim::load_campaign(campaign_file, repeats);
      std::signal(SIGINT, on_signal);
      std::signal(SIGTERM, on_signal);
      crushlab::sim::CampaignOptions opt;
      opt.out_dir = out_dir;
      opt.threads = threads_or_default(threads);
      opt.mpi_rank = mpi.rank();
      opt.mpi_size = mpi.size();
      if (mpi.size() > 1) opt.gather = [&](const auto& local) { return mpi.gather(local); };
      const bool show = !quiet && mpi.rank() == 0;
      const auto t0 = std::chrono::steady_clock::now();
      opt.progress = [&](int done, int total) {
        if (show)
          std::fprintf(stderr, "%scampaign: %d of %d runs on this rank, %.1f s%s", ::isatty(STDERR_FILENO) ? "\r" : "", done,
                       total, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                       ::isatty(STDERR_FILENO) ? "  " : "\n");
        return !g_stop;
      };
      const auto res = crushlab::sim::run_campaign(c, opt);
      if (mpi.rank() == 0) {
        std::fprintf(stderr, "%scrushlab: campaign %s: %zu runs in %.1f s on %d thread(s) x %d rank(s); wrote %s/campaign.json%s\n",
                     show && ::isatty(STDERR_FILENO) ? "\n" : "", res["status"].get<std::string>().c_str(), res["runs"].size(),
                     res["performance"]["wall_s"].get<double>(), opt.threads, mpi.size(), out_dir.c_str(),
                     res.contains("comparison") ? (", paper_comparison.md: " + std::to_string(res["comparison"]["met"].get<int>()) +
                                                   " of " + std::to_string(res["comparison"]["checks"].get<size_t>()) + " checks met").c_str()
                                                : "");
        return res["status"] == "complete" ? 0 : 130;
      }
      return 0;
    }
  } catch (const crushlab::InputError& e) {
    std::fprintf(stderr, "crushlab: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "crushlab: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
