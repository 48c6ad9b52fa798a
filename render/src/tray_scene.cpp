// The tray scene: the run's fragments settled as rigid bodies on a tray, laid out in rows, top-down camera.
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

// Footprint of points on the tray (top view), as a convex polygon in mm.
std::vector<cv::Point2f> footprint(const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector2d& shift) {
  std::vector<cv::Point2f> p, hull;
  for (const auto& q : pts) p.emplace_back(static_cast<float>(1e3 * (q.x() + shift.x())), static_cast<float>(1e3 * (q.y() + shift.y())));
  cv::convexHull(p, hull);
  return hull;
}

bool overlaps(const std::vector<cv::Point2f>& a, const std::vector<cv::Point2f>& b) {
  std::vector<cv::Point2f> inter;
  return cv::intersectConvexConvex(a, b, inter, true) > 0.0f;
}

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
    bodies.push_back(std::move(b));
  }
  SettleParams sp;
  sp.gravity_m_s2 = std::max(s.gravity_m_s2.norm(), 1e-3);
  sp.friction = rig.tray_friction;
  phase_s["bodies"] = lap();
  const std::vector<SettleResult> rest = settle_on_plane(bodies, sp, opt.threads);
  phase_s["settle"] = lap();

  // Rest poses, then the layout: shelves of footprints, tallest first, gap_m apart (or touching).
  struct Placed {
    Eigen::Matrix3d rot;
    Eigen::Vector3d shift;  // world = rot * body + shift
    std::vector<Eigen::Vector3d> outline;  // world points at rest, before the layout's move
  };
  std::vector<Placed> placed(kept.size());
  const double gap = opt.touching ? 0.0 : rig.tray_gap_m;
  double area = 0.0;
  std::vector<cv::Rect2d> box(kept.size());
  for (size_t j = 0; j < kept.size(); ++j) {
    const int g = kept[j];
    const Eigen::Matrix3d q = rest[j].orientation.toRotationMatrix();
    placed[j].rot = q * turn[g];
    placed[j].shift = rest[j].centre_of_mass_m - q * bodies[j].centre_of_mass_m;
    for (const auto& p : outline[g]) placed[j].outline.push_back(placed[j].rot * p + placed[j].shift);
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    for (const auto& p : placed[j].outline) {
      x0 = std::min(x0, p.x());
      y0 = std::min(y0, p.y());
      x1 = std::max(x1, p.x());
      y1 = std::max(y1, p.y());
    }
    box[j] = cv::Rect2d(x0, y0, x1 - x0, y1 - y0);
    area += (box[j].width + gap) * (box[j].height + gap);
  }
  const double row_width = (opt.touching ? 0.85 : 1.15) * std::sqrt(area);  // about square (sliding shortens touching rows)
  std::vector<size_t> order(kept.size());
  for (size_t j = 0; j < order.size(); ++j) order[j] = j;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return box[a].height > box[b].height; });
  double x = 0.0, y = 0.0, row_h = 0.0, width = 0.0;
  std::vector<cv::Point2f> prev_hull;
  for (size_t j : order) {
    if (x > 0.0 && x + box[j].width > row_width) {
      y += row_h + gap;
      x = row_h = 0.0;
      prev_hull.clear();
    }
    Eigen::Vector2d move(x - box[j].x, -y - (box[j].y + box[j].height));  // rows downwards from the top of the image
    if (opt.touching && !prev_hull.empty()) {  // slide left until the convex footprints touch
      double lo = 0.0, hi = box[j].width;
      for (int it = 0; it < 40; ++it) {
        const double mid = 0.5 * (lo + hi);
        (overlaps(prev_hull, footprint(placed[j].outline, move - Eigen::Vector2d(mid, 0.0))) ? hi : lo) = mid;
      }
      move.x() -= lo;
    }
    placed[j].shift.head<2>() += move;
    for (auto& p : placed[j].outline) p.head<2>() += move;
    prev_hull = footprint(placed[j].outline, Eigen::Vector2d::Zero());
    x = move.x() + box[j].x + box[j].width + gap;  // right edge of the bounding box, then the gap
    row_h = std::max(row_h, box[j].height);
    width = std::max(width, x - gap);
  }
  const double height = y + row_h;
  const Eigen::Vector3d centre(0.5 * width, -0.5 * height, 0.0);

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
  phase_s["layout"] = lap();
  auto ctx = make_osmesa_context(opt.threads);
  SceneRenderer renderer(*ctx, rig.sensor.bits > 8);
  {
    const double e = 4.0 * std::max({width, height, 0.05});
    const float z = -1e-6f;  // a micrometre below the resting points: no depth fight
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
    const Eigen::Vector3d centroid = placed[j].rot * (turn[kept[j]].transpose() * bodies[j].centre_of_mass_m) + placed[j].shift;
    nlohmann::json t = fragment_truth(fr, centroid, area_px[fr.id]);
    t["touching"] = touches[fr.id] != 0;
    t["settle"] = {{"settled", rest[j].settled}, {"time_s", rest[j].time_s}, {"steps", rest[j].steps}, {"contacts", rest[j].contacts}};
    settled += rest[j].settled ? 1 : 0;
    list.push_back(t);
  }
  const double tray_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_tray).count();
  const double distance = (rig.camera.rotation.transpose() * -rig.camera.translation).z();
  const nlohmann::json truth = {{"schema", 1}, {"scene", "tray"}, {"look", opt.look}, {"camera", "camera.yaml"},
                                {"frame", "tray.png"}, {"background", "background.png"}, {"mask", "tray_mask.png"}, {"depth", "tray_depth.tiff"},
                                {"depth_unit", "m along the camera axis, 0 = nothing"},
                                {"mm_per_px_at_tray", 1e3 * distance / rig.camera.fx_px},
                                {"touching_requested", opt.touching}, {"min_sieve_mm", opt.min_sieve_mm},
                                {"fragments_on_tray", kept.size()}, {"fragments_settled", settled},
                                {"layout_m", {width, height}}, {"fragments", list}};
  write_json_atomic(opt.out_dir / "tray.json", truth);
  return {{"schema", 1}, {"scene", "tray"}, {"look", opt.look}, {"run", opt.run_dir.string()}, {"camera", "camera.yaml"},
          {"frames", nlohmann::json::array({{{"index", 0}, {"frame", "tray.png"}, {"fragments_in_view", kept.size()}}})},
          {"truth", "tray.json"}, {"resimulate_s", sim_s}, {"tray_s", tray_s}, {"tray_phases_s", phase_s}, {"gl", ctx->description()}};
}

}  // namespace crushlab::render::run_parts
