// Renderer benchmarks: ms per 1024 x 1024 frame of the default impact (1,484 sub-spheres and the plate),
// dem and photo looks, with 1 or 8 exposure samples, 1 or 2 llvmpipe threads; and the tray photo.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

#include "crushlab/render.hpp"
#include "crushlab/sim.hpp"

using namespace crushlab;

namespace {
// The default impact's sub-spheres at t = 0, as renderer instances.
render::SphereInstances impact_spheres(const sim::Scenario& s) {
  render::SphereInstances inst;
  for (const auto& sp : s.spheres) {
    inst.centre_m.push_back(sp.position_m.cast<float>());
    inst.radius_m.push_back(static_cast<float>(sp.radius_m));
    inst.albedo.emplace_back(0.7f, 0.7f, 0.7f);
    inst.id.push_back(1);
  }
  return inst;
}
}  // namespace

static void BM_RenderImpactFrame(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0)), samples = static_cast<int>(state.range(1));
  const sim::Scenario s = sim::load_scenario(std::string(CRUSHLAB_ASSETS_DIR) + "/scenarios/impact.yaml");
  const render::CameraRig rig = render::load_camera_rig(std::string(CRUSHLAB_ASSETS_DIR) + "/cameras/highspeed.yaml");
  auto ctx = render::make_osmesa_context(threads);
  render::SceneRenderer r(*ctx);
  std::vector<Eigen::Vector3f> tv;
  for (const auto& t : s.walls[0].mesh.triangles)
    for (int k = 0; k < 3; ++k) tv.push_back(s.walls[0].mesh.vertices[t[k]].cast<float>());
  r.add_mesh(tv, Eigen::Vector3f(0.55f, 0.57f, 0.6f));
  const render::SphereInstances inst = impact_spheres(s);
  for (auto _ : state) {
    std::vector<cv::Mat> frames;
    for (int k = 0; k < samples; ++k) frames.push_back(r.render(rig.camera, inst, rig.light).color);
    const cv::Mat img = render::expose(render::average_frames(frames), rig.sensor, 0);
    benchmark::DoNotOptimize(img.data);
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
// The render alone (colour, mask, depth read back), without exposure and sensor.
static void BM_RenderOnly(benchmark::State& state) {
  const sim::Scenario s = sim::load_scenario(std::string(CRUSHLAB_ASSETS_DIR) + "/scenarios/impact.yaml");
  const render::CameraRig rig = render::load_camera_rig(std::string(CRUSHLAB_ASSETS_DIR) + "/cameras/highspeed.yaml");
  auto ctx = render::make_osmesa_context(static_cast<int>(state.range(0)));
  render::SceneRenderer r(*ctx);
  const render::SphereInstances inst = impact_spheres(s);
  for (auto _ : state) benchmark::DoNotOptimize(r.render(rig.camera, inst, rig.light).color.data);
}
BENCHMARK(BM_RenderOnly)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Photo look at 295 us after contact (the particle in ~1,100 fragments: the most faces to draw).
// Per frame: fragments found, cell poses, the render, exposure and sensor.
namespace {
struct ImpactAt295 {
  sim::Scenario s;
  std::unique_ptr<sim::Simulation> sim;
  std::vector<Eigen::Vector3d> body;
  render::RockCells cells;
};
const ImpactAt295& impact_at_295() {
  static const ImpactAt295 at = [] {
    ImpactAt295 a;
    a.s = sim::load_scenario(std::string(CRUSHLAB_ASSETS_DIR) + "/scenarios/impact.yaml");
    const auto ts = sim::choose_time_step(a.s);
    a.sim = std::make_unique<sim::Simulation>(a.s, ts.step_s, 2);
    a.sim->run_steps(static_cast<long>((a.s.particle.gap_m / a.s.particle.speed_m_s + 295e-6) / ts.step_s));
    std::vector<double> r;
    for (const auto& sp : a.s.spheres) {
      a.body.push_back(sp.position_m - a.s.particle.centre_m);
      r.push_back(sp.radius_m);
    }
    a.cells = render::build_rock_cells(a.body, r, 0.5 * a.s.particle.spec.diameter_m);
    return a;
  }();
  return at;
}
}  // namespace

static void BM_RenderPhotoFrame(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0)), samples = static_cast<int>(state.range(1));
  const ImpactAt295& at = impact_at_295();
  const render::CameraRig rig = render::load_camera_rig(std::string(CRUSHLAB_ASSETS_DIR) + "/cameras/highspeed.yaml");
  auto ctx = render::make_osmesa_context(threads);
  render::SceneRenderer r(*ctx);
  std::vector<Eigen::Vector3f> tv;
  for (const auto& t : at.s.walls[0].mesh.triangles)
    for (int k = 0; k < 3; ++k) tv.push_back(at.s.walls[0].mesh.vertices[t[k]].cast<float>());
  r.add_mesh(tv, Eigen::Vector3f(0.55f, 0.57f, 0.6f));
  r.set_rock(at.cells);
  std::vector<Eigen::Vector3d> now;
  const sim::State& st = at.sim->state();
  for (size_t o = 0; o < at.s.spheres.size(); ++o) {
    const int i = at.sim->slot_of(static_cast<int>(o));
    now.emplace_back(st.x[i], st.y[i], st.z[i]);
  }
  size_t fragments = 0;
  for (auto _ : state) {
    std::vector<cv::Mat> frames;
    for (int k = 0; k < samples; ++k) {
      const auto frags = sim::find_fragments(at.s, *at.sim);
      std::vector<std::vector<int>> members;
      for (const auto& f : frags) members.push_back(f.spheres);
      fragments = frags.size();
      frames.push_back(r.render_rock(rig.camera, render::fragment_pose(at.body, now, members, {}), rig.light).color);
    }
    const cv::Mat img = render::expose(render::average_frames(frames), rig.sensor, 0);
    benchmark::DoNotOptimize(img.data);
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["fragments"] = static_cast<double>(fragments);
}
BENCHMARK(BM_RenderPhotoFrame)->Args({1, 1})->Args({2, 1})->Args({1, 8})->Args({2, 8})->Unit(benchmark::kMillisecond)->UseRealTime();

// The tray photo of the default impact (1,151 fragments): rock cells, settle of every fragment,
// layout, render, sensor and files; counters also give the run's re-simulation, not part of the target.
static void BM_TrayPhoto(benchmark::State& state) {
  const auto dir = std::filesystem::temp_directory_path() / "crushlab_bench_tray";
  static const bool ran = [&] {
    sim::RunOptions o;
    o.out_dir = dir / "run";
    o.threads = 2;
    sim::run_scenario(sim::load_scenario(std::string(CRUSHLAB_ASSETS_DIR) + "/scenarios/impact.yaml"), o);
    return true;
  }();
  (void)ran;
  render::RenderRunOptions opt;
  opt.run_dir = dir / "run";
  opt.out_dir = dir / "tray";
  opt.camera_file = std::string(CRUSHLAB_ASSETS_DIR) + "/cameras/tray.yaml";
  opt.scene = "tray";
  opt.look = state.range(1) ? "photo" : "dem";
  opt.threads = static_cast<int>(state.range(0));
  double tray = 0.0, resim = 0.0;
  for (auto _ : state) {
    const auto j = render::render_run(opt);
    tray += j["tray_s"].get<double>();
    resim += j["resimulate_s"].get<double>();
  }
  state.counters["tray_s"] = tray / static_cast<double>(state.iterations());
  state.counters["resimulate_s"] = resim / static_cast<double>(state.iterations());
}
BENCHMARK(BM_TrayPhoto)->Args({1, 1})->Args({2, 1})->Args({2, 0})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

BENCHMARK(BM_RenderImpactFrame)->Args({1, 1})->Args({2, 1})->Args({1, 8})->Args({2, 8})->Unit(benchmark::kMillisecond)->UseRealTime();
