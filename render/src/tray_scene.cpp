// The tray scene: the run's fragments settled as rigid bodies on a tray, laid out in rows or poured
// and settled together (tray_layout.cpp), under a top-down camera.
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <chrono>
#include <fstream>
#include <cmath>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>

#include "crushlab/render/rigid_settle.hpp"
#include "crushlab/render/scene_renderer.hpp"
#include "crushlab/render/scenery.hpp"
#include "crushlab/sim.hpp"
#include "run_parts.hpp"

namespace crushlab::render::run_parts {

namespace {

constexpr double kPileMaxTime_s = 3.0;                   // the pour's settle, simulated time at most
constexpr double kPileLocalDamping = 0.7;                // PFC's default local damping for static equilibrium: piles stop rocking
constexpr std::uint64_t kPourSeedSalt = 0x706f75725f747279;  // "pour_try": the pour's stream apart from the run's

}  // namespace

nlohmann::json render_tray(const RenderRunOptions& opt, const sim::Scenario& s, CameraRig rig) {
  const auto t_start = std::chrono::steady_clock::now();
  // The run's end, re-simulated (deterministic): its step count from summary.json.
  std::ifstream in(opt.run_dir / "summary.json");
  if (!in) throw InputError((opt.run_dir / "summary.json").string(), 0, "", "expected the summary.json of a finished run");
  const nlohmann::json summary = nlohmann::json::parse(in, nullptr, false);
  if (summary.is_discarded() || !summary.contains("time") || !summary["time"].contains("steps"))
    throw InputError((opt.run_dir / "summary.json").string(), 0, "time.steps", "expected the step count of the run");
  const sim::TimeStepReport ts = sim::choose_time_step(s);
  sim::Simulation sim(s, ts.step_s, opt.threads);
  sim.run_steps(summary["time"]["steps"].get<long>());
  const double sim_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  const auto t_tray = std::chrono::steady_clock::now();
  const auto frags = sim::find_fragments(s, sim);
  check_mask_capacity(frags);
  const Rock rock = make_rock(s, opt.look == "photo");
  const std::vector<Eigen::Vector3d> now = positions(s, rock, sim, 0.0);
  auto lap = [last = std::chrono::steady_clock::now()]() mutable {
    const auto t = std::chrono::steady_clock::now();
    const double d = std::chrono::duration<double>(t - last).count();
    last = t;
    return d;
  };
  nlohmann::json phase_s;
  phase_s["rock_cells"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_tray).count();

  // The collected fragments (those on the sieve, if asked), each turned as it ended the run.
  std::vector<int> kept;
  for (size_t g = 0; g < frags.size(); ++g)
    if (frags[g].sieve_size_m > 1e-3 * opt.min_sieve_mm) kept.push_back(static_cast<int>(g));  // retained: does not pass
  if (kept.empty()) throw std::runtime_error(fmt::format("render: no fragment is retained on {} mm", opt.min_sieve_mm));
  RockPose body_pose;  // identity, for the cells' outer faces in the body frame
  for (int i = 0; i < rock.count; ++i) {
    body_pose.rotation.push_back(Eigen::Matrix3f::Identity());
    body_pose.translation_m.emplace_back(0.f, 0.f, 0.f);
    body_pose.group.push_back(-1);
    body_pose.mask_id.push_back(0);
  }
  for (int g : kept)
    for (int o : frags[g].spheres) body_pose.group[o - rock.first] = g;
  std::vector<std::vector<Eigen::Vector3d>> outline(frags.size());  // body-frame points of each fragment's surface
  if (rock.photo) {
    for (const auto& m : fragment_meshes(rock.cells, body_pose))
      for (const auto& v : m.vertices_m) outline[m.group].push_back(v.cast<double>());
  } else {
    for (int g : kept)
      for (int o : frags[g].spheres) {  // points on each sub-sphere: axes and diagonals
        const double r = s.spheres[o].radius_m;
        for (int dx = -1; dx <= 1; ++dx)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dz = -1; dz <= 1; ++dz)
              if (dx || dy || dz) outline[g].push_back(rock.body[o - rock.first] + r * Eigen::Vector3d(dx, dy, dz).normalized());
      }
  }
  std::vector<Eigen::Matrix3d> turn(frags.size(), Eigen::Matrix3d::Identity());
  const std::vector<std::vector<int>> cells_of = members(rock, frags);
  std::vector<RigidBody> bodies;
  std::vector<PileBody> pile_bodies;  // scattered: the bodies with their spheres, inflated to fill the fragment
  double inflate = 1.0;
  if (rock.photo) {  // the cells fill the ball: spheres scaled to the ball's volume
    double v = 0.0;
    for (int i = 0; i < rock.count; ++i) v += std::pow(s.spheres[rock.first + i].radius_m, 3);
    inflate = std::clamp(std::cbrt(std::pow(0.5 * s.particle.spec.diameter_m, 3) / v), 1.0, 1.5);
  }
  for (int g : kept) {
    turn[g] = fragment_rotation(rock.body, now, cells_of[g]);
    std::vector<Eigen::Vector3d> c, pts;
    std::vector<double> r, m;
    const sim::State& st = sim.state();
    for (int o : frags[g].spheres) {
      c.push_back(turn[g] * rock.body[o - rock.first]);
      r.push_back(s.spheres[o].radius_m);
      m.push_back(st.mass[sim.slot_of(o)]);
    }
    RigidBody b = clump_body(c, r, m);
    std::vector<Eigen::Vector3d> unique = outline[g];  // cell corners repeat on every face they bound
    std::sort(unique.begin(), unique.end(), [](const auto& p, const auto& q) {
      return p.x() < q.x() || (p.x() == q.x() && (p.y() < q.y() || (p.y() == q.y() && p.z() < q.z())));
    });
    unique.erase(std::unique(unique.begin(), unique.end()), unique.end());
    for (const auto& q : unique) pts.push_back(turn[g] * q);
    b.points_m = extreme_points(pts);
    if (opt.layout == "scattered") {
      PileBody pb{b, c, r};
      for (double& x : pb.sphere_radius_m) x *= inflate;
      pile_bodies.push_back(std::move(pb));
    }
    bodies.push_back(std::move(b));
  }
  SettleParams sp;
  sp.gravity_m_s2 = std::max(s.gravity_m_s2.norm(), 1e-3);
  sp.friction = rig.tray_friction;
  phase_s["bodies"] = lap();
  const std::vector<SettleResult> rest = settle_on_plane(bodies, sp, opt.threads);
  phase_s["settle"] = lap();

  // Rest poses, then the layout: rows of them (apart or touching), or poured and settled together.
  std::vector<TrayPlacement> placed(kept.size());
  std::vector<Eigen::Matrix3d> turn_kept(kept.size());
  for (size_t j = 0; j < kept.size(); ++j) {
    turn_kept[j] = turn[kept[j]];
    placed[j] = placed_at(rest[j].orientation, rest[j].centre_of_mass_m, bodies[j].centre_of_mass_m, turn_kept[j], outline[kept[j]]);
    placed[j].contacts = rest[j].contacts;
    placed[j].settled = rest[j].settled;
    placed[j].settle_s = rest[j].time_s;
    placed[j].settle_steps = rest[j].steps;
  }
  nlohmann::json pile;
  if (opt.layout == "scattered") {
    std::vector<Eigen::Quaterniond> rest_q;
    std::vector<std::vector<Eigen::Vector3d>> outline_kept;
    for (size_t j = 0; j < kept.size(); ++j) {
      rest_q.push_back(rest[j].orientation);
      outline_kept.push_back(outline[kept[j]]);
    }
    SettleParams pp = sp;
    pp.max_time_s = kPileMaxTime_s;
    pp.local_damping = kPileLocalDamping;
    pile = layout_scattered(placed, pile_bodies, rest_q, turn_kept, outline_kept, pp, rig.fragment_friction, rig.pour_coverage,
                            s.seed ^ kPourSeedSalt);
  } else {
    layout_rows(placed, opt.layout == "touching" ? 0.0 : rig.tray_gap_m, opt.layout == "touching");
  }
  phase_s["layout"] = lap();
  const cv::Rect2d layout_box = layout_extent(placed);
  const double width = layout_box.width, height = layout_box.height;
  const Eigen::Vector3d centre(layout_box.x + 0.5 * width, layout_box.y + 0.5 * height, 0.0);

  // The top-down camera over the layout.
  if (rig.fit_view) {
    const double extent = std::max(width, height) * (1.0 + 2.0 * rig.fit_margin);
    const double distance = rig.camera.fx_px * extent / std::min(rig.camera.width_px, rig.camera.height_px);  // pinhole
    Camera cam = Camera::look_at(rig.camera.width_px, rig.camera.height_px, 1.0, 1.0 / rig.camera.fx_px, centre + Eigen::Vector3d(0, 0, distance),
                                 centre, Eigen::Vector3d::UnitY());
    cam.distortion = rig.camera.distortion;
    cam.far_m = std::max(cam.far_m, 2.0 * distance);
    rig.camera = cam;
  }
  auto ctx = make_osmesa_context(opt.threads);
  SceneRenderer renderer(*ctx, rig.sensor.bits > 8);
  {
    const double e = 4.0 * std::max({width, height, 0.05});
    const float z = -1e-6f;  // a micrometre below the rows' resting points (no depth fight); a poured fragment's sink, a few um, hides under it
    const Eigen::Vector3f a((centre.x() - e), (centre.y() - e), z), b((centre.x() + e), (centre.y() - e), z),
        c((centre.x() + e), (centre.y() + e), z), d((centre.x() - e), (centre.y() + e), z);
    renderer.add_mesh({a, b, c, a, c, d}, rig.tray_albedo);
  }
  RockPose pose = body_pose;
  for (size_t j = 0; j < kept.size(); ++j)
    for (int o : frags[kept[j]].spheres) {
      const int i = o - rock.first;
      pose.rotation[i] = placed[j].rot.cast<float>();
      pose.translation_m[i] = placed[j].shift.cast<float>();
      pose.mask_id[i] = static_cast<std::uint16_t>(frags[kept[j]].id);
    }
  Frame frame;
  if (rock.photo) {
    renderer.set_rock(rock.cells);
    frame = renderer.render_rock(rig.camera, pose, rig.light);
  } else {
    std::vector<Eigen::Vector3d> xr(rock.count, Eigen::Vector3d::Zero());  // only the fragments on the tray are drawn below
    for (int i = 0; i < rock.count; ++i)
      if (pose.group[i] >= 0) xr[i] = pose.rotation[i].cast<double>() * rock.body[i] + pose.translation_m[i].cast<double>();
    SphereInstances inst = dem_instances(s, rock, xr, frags, true);
    SphereInstances on_tray;
    for (int i = 0; i < rock.count; ++i)
      if (pose.group[i] >= 0) {
        on_tray.centre_m.push_back(inst.centre_m[i]);
        on_tray.radius_m.push_back(inst.radius_m[i]);
        on_tray.albedo.push_back(inst.albedo[i]);
        on_tray.id.push_back(inst.id[i]);
      }
    frame = renderer.render(rig.camera, on_tray, rig.light);
  }
  phase_s["render"] = lap();
  const DistortionMaps maps = distortion_maps(rig.camera);
  const cv::Mat light = apply_distortion(maps, average_frames({frame.color}), cv::INTER_LINEAR);
  const cv::Mat id = apply_distortion(maps, frame.id, cv::INTER_NEAREST);
  const cv::Mat depth = apply_distortion(maps, frame.depth, cv::INTER_NEAREST);
  const cv::Mat image = expose(light, rig.sensor, 0);
  std::filesystem::create_directories(opt.out_dir);
  rig.camera.save_yaml(opt.out_dir / "camera.yaml");
  write_atomic_image(opt.out_dir / "tray.png", stored(image, rig.sensor.bits));
  {
    const Frame empty = renderer.render(rig.camera, SphereInstances{}, rig.light);
    write_atomic_image(opt.out_dir / "background.png",
                       stored(expose(apply_distortion(maps, average_frames({empty.color}), cv::INTER_LINEAR), rig.sensor, kBackgroundFrame),
                              rig.sensor.bits));
  }
  write_atomic_image(opt.out_dir / "tray_mask.png", id);
  write_atomic_image(opt.out_dir / "tray_depth.tiff", depth);
  if (!opt.export_meshes.empty() && rock.photo)
    write_meshes(rock, pose, frags, opt.out_dir / ("tray_fragments" + mesh_extension(opt.export_meshes)), opt.export_meshes);
  phase_s["sensor_and_files"] = lap();
  // Truth: fragments on the tray, their rest pose, projected area, and whether they touch another.
  const std::vector<long> area_px = mask_areas(id, frags.size());
  std::vector<char> touches(frags.size() + 1, 0);
  for (int v = 0; v + 1 < id.rows; ++v)
    for (int u = 0; u + 1 < id.cols; ++u) {
      const int a = id.at<std::uint16_t>(v, u);
      for (const int b : {static_cast<int>(id.at<std::uint16_t>(v, u + 1)), static_cast<int>(id.at<std::uint16_t>(v + 1, u)),
                          static_cast<int>(id.at<std::uint16_t>(v + 1, u + 1)),
                          u > 0 ? static_cast<int>(id.at<std::uint16_t>(v + 1, u - 1)) : 0})
        if (a > 0 && b > 0 && a != b && a < static_cast<int>(touches.size()) && b < static_cast<int>(touches.size()))
          touches[a] = touches[b] = 1;
    }
  nlohmann::json list = nlohmann::json::array();
  int settled = 0;
  for (size_t j = 0; j < kept.size(); ++j) {
    const sim::Fragment& fr = frags[kept[j]];
    const Eigen::Vector3d centroid = placed[j].rot * (turn_kept[j].transpose() * bodies[j].centre_of_mass_m) + placed[j].shift;
    nlohmann::json t = fragment_truth(fr, centroid, area_px[fr.id]);
    t["touching"] = touches[fr.id] != 0;
    t["settle"] = {{"settled", placed[j].settled}, {"time_s", placed[j].settle_s}, {"steps", placed[j].settle_steps}, {"contacts", placed[j].contacts}};
    if (placed[j].bodies_touching >= 0) t["settle"]["fragments_touching"] = placed[j].bodies_touching;
    settled += placed[j].settled ? 1 : 0;
    list.push_back(t);
  }
  const double tray_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_tray).count();
  const double distance = (rig.camera.rotation.transpose() * -rig.camera.translation).z();
  const nlohmann::json truth = {{"schema", 1}, {"scene", "tray"}, {"look", opt.look}, {"camera", "camera.yaml"},
                                {"frame", "tray.png"}, {"background", "background.png"}, {"mask", "tray_mask.png"}, {"depth", "tray_depth.tiff"},
                                {"depth_unit", "m along the camera axis, 0 = nothing"},
                                {"mm_per_px_at_tray", 1e3 * distance / rig.camera.fx_px},
                                {"layout", opt.layout}, {"touching_requested", opt.layout == "touching"}, {"pile", pile}, {"min_sieve_mm", opt.min_sieve_mm},
                                {"fragments_on_tray", kept.size()}, {"fragments_settled", settled},
                                {"layout_m", {width, height}}, {"fragments", list}};
  write_json_atomic(opt.out_dir / "tray.json", truth);
  return {{"schema", 1}, {"scene", "tray"}, {"look", opt.look}, {"run", opt.run_dir.string()}, {"camera", "camera.yaml"},
          {"frames", nlohmann::json::array({{{"index", 0}, {"frame", "tray.png"}, {"fragments_in_view", kept.size()}}})},
          {"truth", "tray.json"}, {"resimulate_s", sim_s}, {"tray_s", tray_s}, {"tray_phases_s", phase_s}, {"gl", ctx->description()}};
}

}  // namespace crushlab::render::run_parts
