// Renderer benchmarks: ms per 1024 x 1024 frame of the default impact (1,484 sub-spheres and the plate),
// dem and photo looks, with 1 or 8 exposure samples, 1 or 2 llvmpipe threads; and the tray photo.
#include <filesystem>
#include <string>

#include "bench_common.hpp"
#include "crushlab/render.hpp"
#include "crushlab/sim.hpp"

namespace crushlab::bench {

namespace {
// The default impact's sub-spheres at t = 0, as renderer instances.
crushlab::render::SphereInstances impact_spheres(const crushlab::sim::Scenario& s) {
  crushlab::render::SphereInstances inst;
  for (const auto& sp : s.spheres) {
    inst.centre_m.push_back(sp.position_m.cast<float>());
    inst.radius_m.push_back(static_cast<float>(sp.radius_m));
    inst.albedo.emplace_back(0.7f, 0.7f, 0.7f);
    inst.id.push_back(1);
  }
  return inst;
}

void render_impact_frame(benchmark::State& state, const Context&) {
  const int threads = static_cast<int>(state.range(0)), samples = static_cast<int>(state.range(1));
  const crushlab::sim::Scenario s = crushlab::sim::load_scenario(std::string(CRUSHLAB_ASSETS_DIR) + "/scenarios/impact.yaml");
  const crushlab::render::CameraRig rig = crushlab::render::load_camera_rig(std::string(CRUSHLAB_ASSETS_DIR) + "/cameras/highspeed.yaml");
  auto ctx = crushlab::render::make_osmesa_context(threads);
  crushlab::render::SceneRenderer r(*ctx);
  std::vector<Eigen::Vector3f> tv;
  for (const auto& t : s.walls[0].mesh.triangles)
    for (int k = 0; k < 3; ++k) tv.push_back(s.walls[0].mesh.vertices[t[k]].cast<float>());
  r.add_mesh(tv, Eigen::Vector3f(0.55f, 0.57f, 0.6f));
  const crushlab::render::SphereInstances inst = impact_spheres(s);
  for (auto _ : state) {
    std::vector<cv::Mat> frames;
    for (int k = 0; k < samples; ++k) frames.push_back(r.render(rig.camera, inst, rig.light).color);
    const cv::Mat img = crushlab::render::expose(crushlab::render::average_frames(frames), rig.sensor, 0);
    benchmark::DoNotOptimize(img.data);
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
// The render alone (colour, mask, depth read back), without exposure and sensor.
void render_only(benchmark::State& state, const Context&) {
  const crushlab::sim::Scenario s = crushlab::sim::load_scenario(std::string(CRUSHLAB_ASSETS_DIR) + "/scenarios/impact.yaml");
  const crushlab::render::CameraRig rig = crushlab::render::load_camera_rig(std::string(CRUSHLAB_ASSETS_DIR) + "/cameras/highspeed.yaml");
  auto ctx = crushlab::render::make_osmesa_context(static_cast<int>(state.range(0)));
  crushlab::render::SceneRenderer r(*ctx);
  const crushlab::render::SphereInstances inst = impact_spheres(s);
  for (auto _ : state) benchmark::DoNotOptimize(r.render(rig.camera, inst, rig.light).color.data);
}

// Photo look at 295 us after contact (the particle in ~1,100 fragments: the most faces to draw).
// Per frame: fragments found, cell poses, the render, exposure and sensor.
struct ImpactAt295 {
  crushlab::sim::Scenario s;
  std::unique_ptr<crushlab::sim::Simulation> sim;
  std::vector<Eigen::Vector3d> body;
  crushlab::render::RockCells cells;
};
const ImpactAt295& impact_at_295() {
  static const ImpactAt295 at = [] {
    ImpactAt295 a;
    a.s = crushlab::sim::load_scenario(std::string(CRUSHLAB_ASSETS_DIR) + "/scenarios/impact.yaml");
    const auto ts = crushlab::sim::choose_time_step(a.s);
    a.sim = std::make_unique<crushlab::sim::Simulation>(a.s, ts.step_s, 2);
    a.sim->run_steps(static_cast<long>((a.s.particle.gap_m / a.s.particle.speed_m_s + 295e-6) / ts.step_s));
    std::vector<double> r;
    for (const auto& sp : a.s.spheres) {
      a.body.push_back(sp.position_m - a.s.particle.centre_m);
      r.push_back(sp.radius_m);
    }
    a.cells = crushlab::render::build_rock_cells(a.body, r, 0.5 * a.s.particle.spec.diameter_m);
    return a;
  }();
  return at;
}

void render_photo_frame(benchmark::State& state, const Context&) {
  const int threads = static_cast<int>(state.range(0)), samples = static_cast<int>(state.range(1));
  const ImpactAt295& at = impact_at_295();
  const crushlab::render::CameraRig rig = crushlab::render::load_camera_rig(std::string(CRUSHLAB_ASSETS_DIR) + "/cameras/highspeed.yaml");
  auto ctx = crushlab::render::make_osmesa_context(threads);
  crushlab::render::SceneRenderer r(*ctx);
  std::vector<Eigen::Vector3f> tv;
  for (const auto& t : at.s.walls[0].mesh.triangles)
    for (int k = 0; k < 3; ++k) tv.push_back(at.s.walls[0].mesh.vertices[t[k]].cast<float>());
  r.add_mesh(tv, Eigen::Vector3f(0.55f, 0.57f, 0.6f));
  r.set_rock(at.cells);
  std::vector<Eigen::Vector3d> now;
  const crushlab::sim::State& st = at.sim->state();
  for (size_t o = 0; o < at.s.spheres.size(); ++o) {
    const int i = at.sim->slot_of(static_cast<int>(o));
    now.emplace_back(st.x[i], st.y[i], st.z[i]);
  }
  size_t fragments = 0;
  for (auto _ : state) {
    std::vector<cv::Mat> frames;
    for (int k = 0; k < samples; ++k) {
      const auto frags = crushlab::sim::find_fragments(at.s, *at.sim);
      std::vector<std::vector<int>> members;
      for (const auto& f : frags) members.push_back(f.spheres);
      fragments = frags.size();
      frames.push_back(r.render_rock(rig.camera, crushlab::render::fragment_pose(at.body, now, members, {}), rig.light).color);
    }
    const cv::Mat img = crushlab::render::expose(crushlab::render::average_frames(frames), rig.sensor, 0);
    benchmark::DoNotOptimize(img.data);
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["fragments"] = static_cast<double>(fragments);
}

// The tray photo of the default impact (1,151 fragments): rock cells, settle of every fragment,
// layout, render, sensor and files; counters also give the reading of the run's end (final_state.csv), not part of the target.
void tray_photo(benchmark::State& state, const Context& ctx) {
  static const std::filesystem::path run = [&] {  // the impact, run once for every argument set
    crushlab::sim::RunOptions o;
    o.out_dir = ctx.scratch->fresh("tray_run");
    o.threads = 2;
    crushlab::sim::run_scenario(crushlab::sim::load_scenario(std::string(CRUSHLAB_ASSETS_DIR) + "/scenarios/impact.yaml"), o);
    return o.out_dir;
  }();
  crushlab::render::RenderRunOptions opt;
  opt.run_dir = run;
  opt.camera_file = std::string(CRUSHLAB_ASSETS_DIR) + "/cameras/tray.yaml";
  opt.scene = "tray";
  opt.look = state.range(1) ? "photo" : "dem";
  opt.threads = static_cast<int>(state.range(0));
  double tray = 0.0, read = 0.0;
  for (auto _ : state) {
    opt.out_dir = ctx.scratch->fresh("tray");
    const auto j = crushlab::render::render_run(opt);
    tray += j["tray_s"].get<double>();
    read += j["read_run_s"].get<double>();
  }
  state.counters["tray_s"] = tray / static_cast<double>(state.iterations());
  state.counters["read_run_s"] = read / static_cast<double>(state.iterations());
}
}  // namespace

void register_render(const Context& ctx) {
  add(ctx, "BM_RenderOnly", render_only, {{1}, {2}})->Unit(benchmark::kMillisecond)->UseRealTime();
  add(ctx, "BM_RenderPhotoFrame", render_photo_frame, {{1, 1}, {2, 1}, {1, 8}, {2, 8}})->Unit(benchmark::kMillisecond)->UseRealTime();
  add(ctx, "BM_TrayPhoto", tray_photo, {{1, 1}, {2, 1}, {2, 0}}, {.iterations = 2})->Unit(benchmark::kMillisecond)->UseRealTime();
  add(ctx, "BM_RenderImpactFrame", render_impact_frame, {{1, 1}, {2, 1}, {1, 8}, {2, 8}})->Unit(benchmark::kMillisecond)->UseRealTime();
}

}  // namespace crushlab::bench
