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
