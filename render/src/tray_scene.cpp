// The tray scene: the run's fragments (its end read from the run directory) settled as rigid bodies on
// a tray, laid out in rows or poured and settled together (tray_layout.cpp), under a top-down camera.
// Stages: tray_bodies, lay_out, draw_tray, tray_fragments_truth; render_tray writes the files.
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
#include "coco_annotations.hpp"
#include "run_parts.hpp"

namespace crushlab::render::run_parts {

namespace {

constexpr double kPileMaxTime_s = 3.0;                   // the pour's settle, simulated time at most
constexpr double kPileLocalDamping = 0.7;                // PFC's default local damping for static equilibrium: piles stop rocking
constexpr std::uint64_t kPourSeedSalt = 0x706f75725f747279;  // "pour_try": the pour's stream apart from the run's


// The lap timer of the tray's phases (tray_phases_s in render.json).
struct Lap {
  std::chrono::steady_clock::time_point last = std::chrono::steady_clock::now();
  double operator()() {
    const auto t = std::chrono::steady_clock::now();
    const double d = std::chrono::duration<double>(t - last).count();
    last = t;
    return d;
  }
};

// The collected fragments as rigid bodies in their end-of-run orientation.
struct TrayBodies {
  std::vector<sim::Fragment> frags;
  std::vector<int> kept;                                 // fragments on the tray (retained on min_sieve_mm)
  RockPose body_pose;                                    // identity pose, kept fragments' groups set
  std::vector<std::vector<Eigen::Vector3d>> outline;     // body-frame points of each fragment's surface
  std::vector<Eigen::Matrix3d> turn;                     // each fragment's turn at the run's end
  std::vector<RigidBody> bodies;                         // per kept fragment
  std::vector<PileBody> pile_bodies;                     // scattered: the bodies with their spheres, inflated to fill the fragment
};

// The particle's sphere positions (relative to nothing: world, scenario order) at the run's end.
std::vector<Eigen::Vector3d> end_positions(const Rock& rock, const sim::EndState& e) {
  std::vector<Eigen::Vector3d> x(rock.count);
  for (int k = 0; k < rock.count; ++k) {
    const int o = rock.first + k;
    x[k] = Eigen::Vector3d(e.x_m[o], e.y_m[o], e.z_m[o]);
  }
  return x;
}

// Stage 1: fragments, their surfaces and rigid bodies (the clumps of their sub-spheres).
TrayBodies tray_bodies(const RenderRunOptions& opt, const sim::Scenario& s, const Rock& rock, const sim::EndState& end) {
  TrayBodies t;
  t.frags = sim::find_fragments(s, end);
  check_mask_capacity(t.frags);
  const std::vector<Eigen::Vector3d> now = end_positions(rock, end);
  const std::vector<sim::Fragment>& frags = t.frags;
  for (size_t g = 0; g < frags.size(); ++g)
    if (frags[g].sieve_size_m > 1e-3 * opt.min_sieve_mm) t.kept.push_back(static_cast<int>(g));  // retained: does not pass
  if (t.kept.empty()) throw std::runtime_error(fmt::format("render: no fragment is retained on {} mm", opt.min_sieve_mm));
  for (int i = 0; i < rock.count; ++i) {
    t.body_pose.rotation.push_back(Eigen::Matrix3f::Identity());
    t.body_pose.translation_m.emplace_back(0.f, 0.f, 0.f);
    t.body_pose.group.push_back(-1);
    t.body_pose.mask_id.push_back(0);
  }
  for (int g : t.kept)
    for (int o : frags[g].spheres) t.body_pose.group[o - rock.first] = g;
  t.outline.resize(frags.size());
  if (rock.photo) {
    for (const auto& m : fragment_meshes(rock.cells, t.body_pose))
      for (const auto& v : m.vertices_m) t.outline[m.group].push_back(v.cast<double>());
  } else {
    for (int g : t.kept)
      for (int o : frags[g].spheres) {  // points on each sub-sphere: axes and diagonals
        const double r = s.spheres[o].radius_m;
        for (int dx = -1; dx <= 1; ++dx)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dz = -1; dz <= 1; ++dz)
              if (dx || dy || dz) t.outline[g].push_back(rock.body[o - rock.first] + r * Eigen::Vector3d(dx, dy, dz).normalized());
      }
  }
  t.turn.assign(frags.size(), Eigen::Matrix3d::Identity());
  const std::vector<std::vector<int>> cells_of = members(rock, frags);
  double inflate = 1.0;
  if (rock.photo) {  // the cells fill the ball: spheres scaled to the ball's volume
    double v = 0.0;
    for (int i = 0; i < rock.count; ++i) v += std::pow(s.spheres[rock.first + i].radius_m, 3);
    inflate = std::clamp(std::cbrt(std::pow(0.5 * s.particle.spec.diameter_m, 3) / v), 1.0, 1.5);
  }
  for (int g : t.kept) {
    t.turn[g] = fragment_rotation(rock.body, now, cells_of[g]);
    std::vector<Eigen::Vector3d> c, pts;
    std::vector<double> r, m;
    for (int o : frags[g].spheres) {
      c.push_back(t.turn[g] * rock.body[o - rock.first]);
      r.push_back(s.spheres[o].radius_m);
      m.push_back(end.mass_kg[o]);
    }
    RigidBody b = clump_body(c, r, m);
    std::vector<Eigen::Vector3d> unique = t.outline[g];  // cell corners repeat on every face they bound
    std::sort(unique.begin(), unique.end(), [](const auto& p, const auto& q) {
      return p.x() < q.x() || (p.x() == q.x() && (p.y() < q.y() || (p.y() == q.y() && p.z() < q.z())));
    });
    unique.erase(std::unique(unique.begin(), unique.end()), unique.end());
    for (const auto& q : unique) pts.push_back(t.turn[g] * q);
    b.points_m = extreme_points(pts);
    if (opt.layout == "scattered") {
      PileBody pb{b, c, r};
      for (double& x : pb.sphere_radius_m) x *= inflate;
      t.pile_bodies.push_back(std::move(pb));
    }
    t.bodies.push_back(std::move(b));
  }
  return t;
}

struct TrayLayout {
  std::vector<TrayPlacement> placed;       // per kept fragment
  std::vector<Eigen::Matrix3d> turn_kept;  // per kept fragment
  nlohmann::json pile;                     // scattered: the pour's record
};

// Stage 2: each body settled alone on the tray, then the layout: rows of them (apart or touching), or
// poured and settled together.
TrayLayout lay_out(const RenderRunOptions& opt, const sim::Scenario& s, const CameraRig& rig, const TrayBodies& t, nlohmann::json& phase_s,
                   Lap& lap) {
  SettleParams sp;
  sp.gravity_m_s2 = std::max(s.gravity_m_s2.norm(), 1e-3);
  sp.friction = rig.tray_friction;
  phase_s["bodies"] = lap();
  const std::vector<SettleResult> rest = settle_on_plane(t.bodies, sp, opt.threads);
  phase_s["settle"] = lap();
  TrayLayout l;
  const size_t nk = t.kept.size();
  l.placed.resize(nk);
  l.turn_kept.resize(nk);
  for (size_t j = 0; j < nk; ++j) {
    l.turn_kept[j] = t.turn[t.kept[j]];
    l.placed[j] = placed_at(rest[j].orientation, rest[j].centre_of_mass_m, t.bodies[j].centre_of_mass_m, l.turn_kept[j], t.outline[t.kept[j]]);
    l.placed[j].contacts = rest[j].contacts;
    l.placed[j].settled = rest[j].settled;
    l.placed[j].settle_s = rest[j].time_s;
    l.placed[j].settle_steps = rest[j].steps;
  }
  if (opt.layout == "scattered") {
    std::vector<Eigen::Quaterniond> rest_q;
    std::vector<std::vector<Eigen::Vector3d>> outline_kept;
    for (size_t j = 0; j < nk; ++j) {
      rest_q.push_back(rest[j].orientation);
      outline_kept.push_back(t.outline[t.kept[j]]);
    }
    SettleParams pp = sp;
    pp.max_time_s = kPileMaxTime_s;
    pp.local_damping = kPileLocalDamping;
    l.pile = layout_scattered(l.placed, t.pile_bodies, rest_q, l.turn_kept, outline_kept, pp, rig.fragment_friction, rig.pour_coverage,
                              s.seed ^ kPourSeedSalt);
  } else {
    layout_rows(l.placed, opt.layout == "touching" ? 0.0 : rig.tray_gap_m, opt.layout == "touching");
  }
  phase_s["layout"] = lap();
  return l;
}

// The top-down camera over the layout (the rig's own unless it fits the view).
void fit_camera(CameraRig& rig, const cv::Rect2d& box) {
  if (!rig.fit_view) return;
  const Eigen::Vector3d centre(box.x + 0.5 * box.width, box.y + 0.5 * box.height, 0.0);
  const double extent = std::max(box.width, box.height) * (1.0 + 2.0 * rig.fit_margin);
  const double distance = rig.camera.fx_px * extent / std::min(rig.camera.width_px, rig.camera.height_px);  // pinhole
  Camera cam = Camera::look_at(rig.camera.width_px, rig.camera.height_px, 1.0, 1.0 / rig.camera.fx_px, centre + Eigen::Vector3d(0, 0, distance),
                               centre, Eigen::Vector3d::UnitY());
  cam.distortion = rig.camera.distortion;
  cam.far_m = std::max(cam.far_m, 2.0 * distance);
  rig.camera = cam;
}

// Stage 3: the tray and the fragments in their layout, drawn: the frame, the id mask and the depth.
Frame draw_tray(SceneRenderer& renderer, const sim::Scenario& s, const Rock& rock, const CameraRig& rig, const TrayBodies& t,
                const TrayLayout& l, const cv::Rect2d& box, RockPose& pose) {
  const Eigen::Vector3d centre(box.x + 0.5 * box.width, box.y + 0.5 * box.height, 0.0);
  {
    const double e = 4.0 * std::max({box.width, box.height, 0.05});
    const float z = -1e-6f;  // a micrometre below the rows' resting points (no depth fight); a poured fragment's sink, a few um, hides under it
    const Eigen::Vector3f a((centre.x() - e), (centre.y() - e), z), b((centre.x() + e), (centre.y() - e), z),
        c((centre.x() + e), (centre.y() + e), z), d((centre.x() - e), (centre.y() + e), z);
    renderer.add_mesh({a, b, c, a, c, d}, rig.tray_albedo);
  }
  pose = t.body_pose;
  for (size_t j = 0; j < t.kept.size(); ++j)
    for (int o : t.frags[t.kept[j]].spheres) {
      const int i = o - rock.first;
      pose.rotation[i] = l.placed[j].rot.cast<float>();
      pose.translation_m[i] = l.placed[j].shift.cast<float>();
      pose.mask_id[i] = static_cast<std::uint16_t>(t.frags[t.kept[j]].id);
    }
  if (rock.photo) {
    renderer.set_rock(rock.cells);
    return renderer.render_rock(rig.camera, pose, rig.light);
  }
  std::vector<Eigen::Vector3d> xr(rock.count, Eigen::Vector3d::Zero());  // only the fragments on the tray are drawn below
  for (int i = 0; i < rock.count; ++i)
    if (pose.group[i] >= 0) xr[i] = pose.rotation[i].cast<double>() * rock.body[i] + pose.translation_m[i].cast<double>();
  SphereInstances inst = dem_instances(s, rock, xr, t.frags, true);
  SphereInstances on_tray;
  for (int i = 0; i < rock.count; ++i)
    if (pose.group[i] >= 0) {
      on_tray.centre_m.push_back(inst.centre_m[i]);
      on_tray.radius_m.push_back(inst.radius_m[i]);
      on_tray.albedo.push_back(inst.albedo[i]);
      on_tray.id.push_back(inst.id[i]);
    }
  return renderer.render(rig.camera, on_tray, rig.light);
}

// Stage 4, the truth: fragments on the tray, their rest pose, projected area, and whether they touch another.
nlohmann::json tray_fragments_truth(const TrayBodies& t, const TrayLayout& l, const cv::Mat& id, int& settled) {
  const std::vector<sim::Fragment>& frags = t.frags;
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
  settled = 0;
  for (size_t j = 0; j < t.kept.size(); ++j) {
    const sim::Fragment& fr = frags[t.kept[j]];
    const TrayPlacement& p = l.placed[j];
    const Eigen::Vector3d centroid = p.rot * (l.turn_kept[j].transpose() * t.bodies[j].centre_of_mass_m) + p.shift;
    nlohmann::json f = fragment_truth(fr, centroid, area_px[fr.id]);
    f["touching"] = touches[fr.id] != 0;
    f["settle"] = {{"settled", p.settled}, {"time_s", p.settle_s}, {"steps", p.settle_steps}, {"contacts", p.contacts}};
    if (p.bodies_touching >= 0) f["settle"]["fragments_touching"] = p.bodies_touching;
    settled += p.settled ? 1 : 0;
    list.push_back(f);
  }
  return list;
}

}  // namespace

// The run's end is read from its directory (final_state.csv, bonds_broken.csv: sim/analysis/end_state.hpp),
// not simulated again; then the stages above, the sensor and the files.
nlohmann::json render_tray(const RenderRunOptions& opt, const sim::Scenario& s, CameraRig rig) {
  const auto t_start = std::chrono::steady_clock::now();
  const sim::EndState end = sim::read_end_state(s, opt.run_dir);
  const double read_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  const auto t_tray = std::chrono::steady_clock::now();
  const Rock rock = make_rock(s, opt.look == "photo");
  Lap lap;
  nlohmann::json phase_s;
  const TrayBodies t = tray_bodies(opt, s, rock, end);
  phase_s["rock_cells"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_tray).count();
  const TrayLayout l = lay_out(opt, s, rig, t, phase_s, lap);
  const cv::Rect2d layout_box = layout_extent(l.placed);
  fit_camera(rig, layout_box);
  auto ctx = make_osmesa_context(opt.threads);
  SceneRenderer renderer(*ctx, rig.sensor.bits > 8);
  RockPose pose;
  const Frame frame = draw_tray(renderer, s, rock, rig, t, l, layout_box, pose);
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
    write_meshes(rock, pose, t.frags, opt.out_dir / ("tray_fragments" + mesh_extension(opt.export_meshes)), opt.export_meshes);
  phase_s["sensor_and_files"] = lap();
  int settled = 0;
  const nlohmann::json list = tray_fragments_truth(t, l, id, settled);
  const double tray_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_tray).count();
  const double distance = (rig.camera.rotation.transpose() * -rig.camera.translation).z();
  const nlohmann::json truth = {{"schema", 1}, {"scene", "tray"}, {"look", opt.look}, {"camera", "camera.yaml"},
                                {"frame", "tray.png"}, {"background", "background.png"}, {"mask", "tray_mask.png"}, {"depth", "tray_depth.tiff"},
                                {"depth_unit", "m along the camera axis, 0 = nothing"},
                                {"mm_per_px_at_tray", 1e3 * distance / rig.camera.fx_px},
                                {"layout", opt.layout}, {"touching_requested", opt.layout == "touching"}, {"pile", l.pile}, {"min_sieve_mm", opt.min_sieve_mm},
                                {"fragments_on_tray", t.kept.size()}, {"fragments_settled", settled},
                                {"layout_m", {layout_box.width, layout_box.height}}, {"fragments", list}};
  write_json_atomic(opt.out_dir / "tray.json", truth);
  CocoAnnotations coco("crushlab render: tray photo of " + opt.run_dir.string());
  coco.add_image("tray.png", "tray_mask.png", id, list, {{"crushlab_mm_per_px", truth["mm_per_px_at_tray"]}});
  coco.write(opt.out_dir / "annotations.coco.json");
  return {{"schema", 1}, {"scene", "tray"}, {"look", opt.look}, {"run", opt.run_dir.string()}, {"camera", "camera.yaml"},
          {"frames", nlohmann::json::array({{{"index", 0}, {"frame", "tray.png"}, {"fragments_in_view", t.kept.size()}}})},
          {"truth", "tray.json"}, {"coco", "annotations.coco.json"}, {"read_run_s", read_s}, {"tray_s", tray_s}, {"tray_phases_s", phase_s}, {"gl", ctx->description()}};
}

}  // namespace crushlab::render::run_parts
