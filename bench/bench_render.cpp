// Renderer benchmarks: ms per 1024 x 1024 frame of the default impact (1,484 sub-spheres and the plate),
// dem look, with 1 or 8 exposure samples, 1 or 2 llvmpipe threads.
#include <benchmark/benchmark.h>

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

BENCHMARK(BM_RenderImpactFrame)->Args({1, 1})->Args({2, 1})->Args({1, 8})->Args({2, 8})->Unit(benchmark::kMillisecond)->UseRealTime();
