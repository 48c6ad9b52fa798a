// Sizing benchmarks: frames per second of the sizing pipeline (background subtraction, threshold,
// morphology, components, watershed, descriptors) on 1024 x 1024 frames of the default impact, and of
// the velocity measurement over its free-flight footage; OpenCV on 1 or 2 threads.
#include <filesystem>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include "bench_common.hpp"
#include "crushlab/imaging.hpp"
#include "crushlab/render.hpp"
#include "crushlab/sim.hpp"

namespace crushlab::bench {

namespace {
// The default impact, its flight footage (free flight to contact) and its tray photo, made once in
// the bench's scratch folder.
const std::filesystem::path& footage(const Context& ctx) {
  static const std::filesystem::path dir = [&] {
    const std::filesystem::path d = ctx.scratch->fresh("imaging");
    const std::string a = CRUSHLAB_ASSETS_DIR;
    sim::RunOptions o;
    o.out_dir = d / "run";
    o.threads = 2;
    sim::run_scenario(sim::load_scenario(a + "/scenarios/impact.yaml"), o);
    render::RenderRunOptions f;
    f.run_dir = d / "run";
    f.out_dir = d / "flight";
    f.camera_file = a + "/cameras/highspeed.yaml";
    f.fps = 10000.0;
    f.to_us = 0.0;
    f.threads = 2;
    render::render_run(f);
    render::RenderRunOptions t = f;
    t.out_dir = d / "tray";
    t.camera_file = a + "/cameras/tray.yaml";
    t.scene = "tray";
    render::render_run(t);
    return d;
  }();
  return dir;
}
cv::Mat read(const std::filesystem::path& p) { return cv::imread(p.string(), cv::IMREAD_UNCHANGED); }

void size_frame(benchmark::State& state, const Context& ctx) {
  cv::setNumThreads(static_cast<int>(state.range(0)));
  const bool tray = state.range(1) != 0;
  const auto dir = footage(ctx) / (tray ? "tray" : "flight");
  const cv::Mat img = read(dir / (tray ? "tray.png" : "frame_0004.png")), bg = read(dir / "background.png");
  const imaging::CameraModel cam = imaging::CameraModel::load(dir / "camera.yaml");
  const imaging::PlaneScale scale = imaging::PlaneScale::facing_camera(cam, {0, 0, 0});
  imaging::SizingParams p = imaging::load_sizing_params(std::string(CRUSHLAB_ASSETS_DIR) + "/imaging/sizing.yaml");
  if (state.range(2) != 0) {  // the rule before issue 17: share-of-peak markers, every hole filled
    p.split_method = "level";
    p.fill_holes = "all";
  }
  size_t n = 0;
  for (auto _ : state) n = imaging::size_particles(img, bg, scale, p).particles.size();
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["fragments"] = static_cast<double>(n);
  cv::setNumThreads(-1);
}
// Flight frame (one particle) and the tray photo (1,116 fragments), 1 and 2 threads; the tray also
// with the splitting rule before issue 17 (third argument 1), for the before/after ratio in one run.

void velocity_from_footage(benchmark::State& state, const Context& ctx) {
  cv::setNumThreads(static_cast<int>(state.range(0)));
  const auto dir = footage(ctx) / "flight";
  std::vector<cv::Mat> frames;
  std::vector<double> t;
  for (int k = 0; k < 6; ++k) {
    frames.push_back(read(dir / cv::format("frame_%04d.png", k)));
    t.push_back(1e-4 * k);
  }
  const cv::Mat bg = read(dir / "background.png");
  const imaging::PlaneScale scale = imaging::PlaneScale::facing_camera(imaging::CameraModel::load(dir / "camera.yaml"), {0, 0, 0});
  for (auto _ : state) benchmark::DoNotOptimize(imaging::measure_velocity(frames, t, bg, scale, {}).velocity_mps);
  state.counters["frames_per_s"] = benchmark::Counter(6.0 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  cv::setNumThreads(-1);
}
}  // namespace

void register_imaging(const Context& ctx) {
  add(ctx, "BM_SizeFrame", size_frame, {{1, 0, 0}, {2, 0, 0}, {1, 0, 1}, {1, 1, 0}, {2, 1, 0}, {1, 1, 1}, {2, 1, 1}})
      ->Unit(benchmark::kMillisecond)->UseRealTime();
  add(ctx, "BM_VelocityFromFootage", velocity_from_footage, {{1}, {2}})->Unit(benchmark::kMillisecond)->UseRealTime();
}

}  // namespace crushlab::bench
