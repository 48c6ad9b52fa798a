#include "crushlab/render/render_run.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <Eigen/Geometry>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>

#include "crushlab/render/scene_renderer.hpp"
#include "crushlab/render/rigid_settle.hpp"
#include "crushlab/render/scenery.hpp"
#include "crushlab/sim.hpp"

namespace crushlab::render {

namespace {

// The paper's Figure 3 colours of the particle types (large, small sub-spheres of each part).
const Eigen::Vector3f kTypeColour[8] = {{0.80f, 0.10f, 0.10f}, {0.05f, 0.35f, 0.10f}, {0.15f, 0.25f, 0.85f},
                                        {0.45f, 0.85f, 0.45f}, {0.20f, 0.65f, 0.20f}, {0.50f, 0.30f, 0.10f},
                                        {0.95f, 0.55f, 0.75f}, {0.18f, 0.18f, 0.18f}};

Eigen::Vector3d vec3(const cv::FileNode& n, const Eigen::Vector3d& def) {
  if (n.empty()) return def;
  std::vector<double> v;
  n >> v;
  if (v.size() != 3) throw std::runtime_error("camera file: expected a list of 3 numbers");
  return {v[0], v[1], v[2]};
}

// Fragment ids per scenario sphere.
void write_atomic_image(const std::filesystem::path& path, const cv::Mat& img) {
  std::vector<unsigned char> buf;
  if (!cv::imencode(path.extension().string(), img, buf)) throw std::runtime_error("cannot encode " + path.string());
  write_file_atomic(path, std::string(buf.begin(), buf.end()));
}

constexpr std::uint64_t kBackgroundFrame = 1u << 30;  // noise stream of the empty-scene frame

// 10- and 12-bit frames are stored MSB-aligned in 16-bit PNGs (value x 2^(16 - bits)), as most
// high-speed cameras export them, so any reader sees the full 16-bit range.
cv::Mat stored(const cv::Mat& image, int bits) {
  if (image.depth() != CV_16U || bits >= 16) return image;
  cv::Mat out;
  image.convertTo(out, CV_16U, std::pow(2.0, 16 - bits));
  return out;
}

// The particle's spheres in its body frame (relative to its centre at t = 0) and, for the photo
// look, their Voronoi cells.
struct Rock {
  int first = 0, count = 0;
  std::vector<Eigen::Vector3d> body;
  RockCells cells;
  bool photo = false;
};

Rock make_rock(const sim::Scenario& s, bool photo) {
  Rock r;
  r.first = s.particle.first_sphere;
  r.count = s.particle.sphere_count;
  r.photo = photo;
  std::vector<double> radius;
  for (int i = 0; i < r.count; ++i) {
    r.body.push_back(s.spheres[r.first + i].position_m - s.particle.centre_m);
    radius.push_back(s.spheres[r.first + i].radius_m);
  }
  if (photo) r.cells = build_rock_cells(r.body, radius, 0.5 * s.particle.spec.diameter_m);
  return r;
}

// Cell indices per fragment (particle spheres are cells first_sphere.. in order).
std::vector<std::vector<int>> members(const Rock& rock, const std::vector<sim::Fragment>& frags) {
  std::vector<std::vector<int>> m(frags.size());
  for (size_t g = 0; g < frags.size(); ++g)
    for (int o : frags[g].spheres) m[g].push_back(o - rock.first);
  return m;
}

// Photo look in flight: each cell follows its sub-sphere and turns with its fragment.
RockPose flight_pose(const Rock& rock, const std::vector<Eigen::Vector3d>& now, const std::vector<sim::Fragment>& frags,
                     bool with_ids) {
  std::vector<std::uint16_t> ids;
  if (with_ids)
    for (const auto& f : frags) ids.push_back(static_cast<std::uint16_t>(f.id));
  return fragment_pose(rock.body, now, members(rock, frags), ids);
}

void check_mask_capacity(const std::vector<sim::Fragment>& frags) {
  for (const auto& f : frags)
    if (f.id > 65535) throw std::runtime_error("render: more than 65,535 fragments do not fit the 16-bit mask");
}

nlohmann::json fragment_truth(const sim::Fragment& fr, const Eigen::Vector3d& c, long area_px) {
  return {{"id", fr.id}, {"mass_kg", fr.mass_kg}, {"volume_m3", fr.volume_m3}, {"sieve_size_m", fr.sieve_size_m},
          {"equivalent_diameter_m", fr.equivalent_diameter_m}, {"principal_dimensions_m", {fr.a_m, fr.b_m, fr.c_m}},
          {"centroid_m", {c.x(), c.y(), c.z()}}, {"projected_area_px", area_px}, {"spheres", fr.spheres.size()}};
}

std::vector<long> mask_areas(const cv::Mat& id, size_t max_id) {
  std::vector<long> area(max_id + 1, 0);
  for (int v = 0; v < id.rows; ++v)
    for (int u = 0; u < id.cols; ++u) {
      const int k = id.at<std::uint16_t>(v, u);
      if (k > 0 && k < static_cast<int>(area.size())) ++area[k];
    }
  return area;
}

cv::Mat view8(const cv::Mat& image, int bits) {  // 8-bit colour view for sheets and video
  cv::Mat v;
  image.convertTo(v, CV_8U, image.depth() == CV_16U ? 255.0 / (std::pow(2.0, bits) - 1.0) : 1.0);
  if (v.channels() == 1) cv::cvtColor(v, v, cv::COLOR_GRAY2BGR);
  return v;
}

}  // namespace

CameraRig load_camera_rig(const std::filesystem::path& file) {
  cv::FileStorage fs(file.string(), cv::FileStorage::READ);
  if (!fs.isOpened()) throw InputError(file.string(), 0, "", "expected a readable camera file (OpenCV FileStorage YAML)");
  CameraRig rig;
  if (!fs["camera_matrix"].empty()) {
    rig.camera = Camera::load_yaml(file);
  } else {
    int w = 0, h = 0;
    double f = 0, pitch = 0;
    fs["image_width"] >> w;
    fs["image_height"] >> h;
    fs["focal_length_m"] >> f;
    fs["pixel_pitch_m"] >> pitch;
    if (w <= 0 || h <= 0) throw InputError(file.string(), 0, "image_width", "expected image_width and image_height > 0");
    const Eigen::Vector3d eye = vec3(fs["eye_m"], {0, -0.3, 0.02}), target = vec3(fs["target_m"], {0, 0, 0.02}),
                          up = vec3(fs["up"], {0, 0, 1});
    if ((target - eye).norm() <= 0.0) throw InputError(file.string(), 0, "target_m", "expected a target away from eye_m");
    if ((target - eye).normalized().cross(up).norm() < 1e-6)
      throw InputError(file.string(), 0, "up", "expected an up direction not along the line of sight");
    if (!(f > 0) || !(pitch > 0)) throw InputError(file.string(), 0, "focal_length_m", "expected focal_length_m and pixel_pitch_m > 0");
    rig.camera = Camera::look_at(w, h, f, pitch, vec3(fs["eye_m"], {0, -0.3, 0.02}), vec3(fs["target_m"], {0, 0, 0.02}),
                                 vec3(fs["up"], {0, 0, 1}));
    std::vector<double> d;  // a plain list (k1, k2, p1, p2, k3)
    if (!fs["distortion_coefficients"].empty()) fs["distortion_coefficients"] >> d;
    for (size_t i = 0; i < 5 && i < d.size(); ++i) rig.camera.distortion[i] = d[i];
  }
  auto num = [&](const char* key, auto& value) {
    if (!fs[key].empty()) fs[key] >> value;
  };
  num("fps", rig.fps);
  num("exposure_s", rig.exposure_s);
  num("blur_samples", rig.blur_samples);
  int flag = rig.sensor.monochrome ? 1 : 0;
  num("monochrome", flag);
  rig.sensor.monochrome = flag != 0;
  flag = rig.sensor.noise ? 1 : 0;
  num("noise", flag);
  rig.sensor.noise = flag != 0;
  num("full_well_e", rig.sensor.full_well_e);
  num("read_noise_e", rig.sensor.read_noise_e);
  num("bits", rig.sensor.bits);
  num("vignetting", rig.sensor.vignetting);
  int seed = 1;
  num("noise_seed", seed);
  rig.sensor.seed = static_cast<std::uint64_t>(seed);
  if (!fs["lamp_direction"].empty()) rig.light.direction_to_lamp = vec3(fs["lamp_direction"], {0, -1, 1}).normalized().cast<float>();
  num("lamp_intensity", rig.light.intensity);
  num("ambient", rig.light.ambient);
  if (!fs["background"].empty()) rig.light.background = vec3(fs["background"], {0, 0, 0}).cast<float>();
  if (!fs["rock_albedo"].empty()) rig.light.rock_albedo = vec3(fs["rock_albedo"], {0, 0, 0}).cast<float>();
  num("rock_variation", rig.light.rock_variation);
  if (!fs["scenery_file"].empty()) {
    std::string f;
    fs["scenery_file"] >> f;
    rig.scenery_file = std::filesystem::path(f).is_absolute() ? std::filesystem::path(f) : file.parent_path() / f;
    if (!std::filesystem::is_regular_file(rig.scenery_file))
      throw InputError(file.string(), 0, "scenery_file", "expected an existing mesh file, not " + rig.scenery_file.string());
  }
  num("scenery_scale", rig.scenery_scale);
  if (!(rig.scenery_scale > 0.0)) throw InputError(file.string(), 0, "scenery_scale", "expected a scale > 0");
  flag = rig.fit_view ? 1 : 0;
  num("fit_view", flag);
  rig.fit_view = flag != 0;
  num("fit_margin", rig.fit_margin);
  num("tray_gap_m", rig.tray_gap_m);
  num("tray_friction", rig.tray_friction);
  if (!fs["tray_albedo"].empty()) rig.tray_albedo = vec3(fs["tray_albedo"], {0, 0, 0}).cast<float>();
  if (!(rig.fit_margin >= 0.0 && rig.fit_margin < 1.0)) throw InputError(file.string(), 0, "fit_margin", "expected a number in [0, 1)");
  if (!(rig.tray_gap_m >= 0.0)) throw InputError(file.string(), 0, "tray_gap_m", "expected a number >= 0 (m)");
  if (!(rig.tray_friction >= 0.0)) throw InputError(file.string(), 0, "tray_friction", "expected a number >= 0");
  if (rig.sensor.bits != 8 && rig.sensor.bits != 10 && rig.sensor.bits != 12)
    throw InputError(file.string(), 0, "bits", "expected 8, 10 or 12");
  if (rig.blur_samples < 1) throw InputError(file.string(), 0, "blur_samples", "expected an integer >= 1");
  if (!(rig.sensor.full_well_e > 0.0)) throw InputError(file.string(), 0, "full_well_e", "expected a number > 0 (electrons)");
  if (!(rig.sensor.read_noise_e >= 0.0)) throw InputError(file.string(), 0, "read_noise_e", "expected a number >= 0 (electrons)");
  if (!(rig.sensor.vignetting >= 0.0 && rig.sensor.vignetting < 1.0)) throw InputError(file.string(), 0, "vignetting", "expected a number in [0, 1)");
  if (!(rig.exposure_s >= 0.0)) throw InputError(file.string(), 0, "exposure_s", "expected a number >= 0 (s)");
  return rig;
}

namespace {

void add_wall_meshes(const sim::Scenario& s, SceneRenderer& renderer) {
  for (const auto& w : s.walls) {
    if (w.type != sim::WallType::Mesh) continue;
    std::vector<Eigen::Vector3f> tv;
    for (const auto& t : w.mesh.triangles)
      for (int k = 0; k < 3; ++k) tv.push_back(w.mesh.vertices[t[k]].cast<float>());
    renderer.add_mesh(tv, Eigen::Vector3f(0.55f, 0.57f, 0.60f));  // steel
  }
}

// Particle sphere positions (scenario order) of a simulation, extrapolated back by `ballistic` (< 0) in free flight.
std::vector<Eigen::Vector3d> positions(const sim::Scenario& s, const Rock& rock, const sim::Simulation& sim, double ballistic) {
  const sim::State& st = sim.state();
  std::vector<Eigen::Vector3d> x(rock.count);
  for (int k = 0; k < rock.count; ++k) {
    const int i = sim.slot_of(rock.first + k);
    x[k] = Eigen::Vector3d(st.x[i], st.y[i], st.z[i]);
    if (ballistic < 0.0) x[k] += Eigen::Vector3d(st.vx[i], st.vy[i], st.vz[i]) * ballistic + 0.5 * s.gravity_m_s2 * ballistic * ballistic;
  }
  return x;
}

SphereInstances dem_instances(const sim::Scenario& s, const Rock& rock, const std::vector<Eigen::Vector3d>& x,
                              const std::vector<sim::Fragment>& frags, bool with_ids) {
  SphereInstances inst;
  std::vector<std::uint16_t> id(rock.count, 0);
  if (with_ids)
    for (const auto& f : frags)
      for (int o : f.spheres) id[o - rock.first] = static_cast<std::uint16_t>(f.id);
  for (int k = 0; k < rock.count; ++k) {
    inst.centre_m.push_back(x[k].cast<float>());
    inst.radius_m.push_back(static_cast<float>(s.spheres[rock.first + k].radius_m));
    const int type = s.spheres[rock.first + k].type;
    inst.albedo.push_back(type >= 0 ? kTypeColour[type % 8] : Eigen::Vector3f(0.6f, 0.6f, 0.6f));
    inst.id.push_back(id[k]);
  }
  return inst;
}

Frame draw(SceneRenderer& renderer, const CameraRig& rig, const sim::Scenario& s, const Rock& rock,
           const std::vector<Eigen::Vector3d>& x, const std::vector<sim::Fragment>& frags, bool with_ids) {
  if (rock.photo) return renderer.render_rock(rig.camera, flight_pose(rock, x, frags, with_ids), rig.light);
  return renderer.render(rig.camera, dem_instances(s, rock, x, frags, with_ids), rig.light);
}

void write_meshes(const Rock& rock, const RockPose& pose, const std::vector<sim::Fragment>& frags,
                  const std::filesystem::path& file, const std::string& format) {
  const auto meshes = fragment_meshes(rock.cells, pose);
  std::vector<int> ids;
  for (const auto& m : meshes) ids.push_back(frags[m.group].id);
  export_fragment_meshes(meshes, ids, file, format);
}

nlohmann::json render_flight(const RenderRunOptions& opt, const sim::Scenario& s, const CameraRig& rig) {
  const double t_contact = s.particle.speed_m_s > 0.0 ? s.particle.gap_m / s.particle.speed_m_s : 0.0;
  std::vector<double> times_us = opt.times_us;
  if (opt.fps > 0.0) {
    times_us.clear();
    const double from = std::isnan(opt.from_us) ? -5.0e6 / opt.fps : opt.from_us;  // five frames of free flight
    const double step = 1e6 / opt.fps;
    const long count = static_cast<long>(std::floor((opt.to_us - from) / step + 1e-9)) + 1;
    if (count < 1 || count > 100000) throw std::runtime_error(fmt::format("render: {} frames asked for; expected 1 to 100,000", count));
    for (long i = 0; i < count; ++i) times_us.push_back(from + static_cast<double>(i) * step);
  }
  std::sort(times_us.begin(), times_us.end());

  auto ctx = make_osmesa_context(opt.threads);
  SceneRenderer renderer(*ctx, rig.sensor.bits > 8);
  add_wall_meshes(s, renderer);
  if (!rig.scenery_file.empty())
    for (const auto& m : load_scenery(rig.scenery_file, rig.scenery_scale, "scenery_file")) renderer.add_mesh(m.triangles_m, m.albedo);
  const Rock rock = make_rock(s, opt.look == "photo");
  if (rock.photo) renderer.set_rock(rock.cells);
  std::filesystem::create_directories(opt.out_dir);
  rig.camera.save_yaml(opt.out_dir / "camera.yaml");

  const sim::TimeStepReport ts = sim::choose_time_step(s);
  sim::Simulation sim(s, ts.step_s, opt.threads);
  nlohmann::json frames = nlohmann::json::array();
  std::vector<cv::Mat> images;
  const DistortionMaps maps = distortion_maps(rig.camera);
  // The state at exactly t (s after the start): free flight before the start, else full steps of the
  // run, then one shorter step on a copy. Times must not decrease from call to call.
  struct At {
    const sim::Simulation* sim;
    std::unique_ptr<sim::Simulation> copy;
    double ballistic;  // < 0: free-flight extrapolation back from the start by this time
  };
  auto state_at = [&](double t) {
    At at{&sim, nullptr, 0.0};
    if (t < 0.0) {
      if (sim.steps() > 0) throw std::runtime_error("render: frame times overlap (exposure longer than the frame interval)");
      at.ballistic = t;
      return at;
    }
    if (t < sim.time_s() - 1e-12)
      throw std::runtime_error("render: frame times overlap (exposure longer than the frame interval)");
    const long whole = static_cast<long>(std::floor(t / ts.step_s + 1e-9));
    if (whole > sim.steps()) sim.run_steps(whole - sim.steps());
    const double rest = t - sim.time_s();
    if (rest > 1e-15) {
      at.copy = std::make_unique<sim::Simulation>(sim);
      at.copy->step_with(rest);
      at.sim = at.copy.get();
    }
    return at;
  };
  for (size_t k = 0; k < times_us.size(); ++k) {
    const double t = t_contact + 1e-6 * times_us[k];
    // Motion blur: renders sampled over the exposure, averaged; truth (mask, depth) at t itself.
    std::vector<cv::Mat> exposures;
    const std::vector<double> sub = exposure_times(t, rig.exposure_s, rig.blur_samples);
    std::vector<double> before, after;
    for (double ts_ : sub) (ts_ < t ? before : after).push_back(ts_);
    auto render_at = [&](double tt) {  // blur samples give colour only
      const At at = state_at(tt);
      const auto frags = rock.photo ? sim::find_fragments(s, *at.sim) : std::vector<sim::Fragment>{};
      return draw(renderer, rig, s, rock, positions(s, rock, *at.sim, at.ballistic), frags, false).color;
    };
    for (double tt : before) exposures.push_back(render_at(tt));
    const At at = state_at(t);
    const auto frags = sim::find_fragments(s, *at.sim);
    check_mask_capacity(frags);
    const double ballistic = at.ballistic;
    const std::vector<Eigen::Vector3d> x = positions(s, rock, *at.sim, ballistic);
    const Frame truth_frame = draw(renderer, rig, s, rock, x, frags, true);
    for (double tt : after) exposures.push_back(tt == t ? truth_frame.color : render_at(tt));
    const cv::Mat light = apply_distortion(maps, average_frames(exposures), cv::INTER_LINEAR);
    const cv::Mat id = apply_distortion(maps, truth_frame.id, cv::INTER_NEAREST);
    const cv::Mat depth = apply_distortion(maps, truth_frame.depth, cv::INTER_NEAREST);
    const cv::Mat image = expose(light, rig.sensor, k);
    const std::string stem = fmt::format("{:04d}", k);
    write_atomic_image(opt.out_dir / ("frame_" + stem + ".png"), stored(image, rig.sensor.bits));
    write_atomic_image(opt.out_dir / ("mask_" + stem + ".png"), id);
    write_atomic_image(opt.out_dir / ("depth_" + stem + ".tiff"), depth);
    if (!opt.export_meshes.empty())
      write_meshes(rock, flight_pose(rock, x, frags, true), frags, opt.out_dir / ("fragments_" + stem + mesh_extension(opt.export_meshes)),
                   opt.export_meshes);
    // Ground truth: each fragment in view with its projected area.
    const std::vector<long> area = mask_areas(id, frags.size());
    nlohmann::json in_view = nlohmann::json::array();
    for (const auto& fr : frags) {
      if (area[fr.id] == 0) continue;
      Eigen::Vector3d c = fr.centroid_m;
      if (ballistic < 0.0) c += fr.velocity_m_s * ballistic + 0.5 * s.gravity_m_s2 * ballistic * ballistic;
      nlohmann::json j = fragment_truth(fr, c, area[fr.id]);
      const Eigen::Vector3d u = fr.velocity_m_s + (ballistic < 0.0 ? Eigen::Vector3d(s.gravity_m_s2 * ballistic) : Eigen::Vector3d::Zero());
      j["velocity_m_s"] = {u.x(), u.y(), u.z()};
      in_view.push_back(j);
    }
    const nlohmann::json truth = {{"schema", 1}, {"scene", "flight"}, {"look", opt.look}, {"time_after_contact_us", times_us[k]},
                                  {"time_s", t}, {"exposure_s", rig.exposure_s}, {"blur_samples", rig.blur_samples},
                                  {"camera", "camera.yaml"}, {"frame", "frame_" + stem + ".png"},
                                  {"mask", "mask_" + stem + ".png"}, {"depth", "depth_" + stem + ".tiff"},
                                  {"depth_unit", "m along the camera axis, 0 = nothing"}, {"fragments", in_view}};
    write_json_atomic(opt.out_dir / ("frame_" + stem + ".json"), truth);
    frames.push_back({{"index", k}, {"time_after_contact_us", times_us[k]}, {"fragments_in_view", in_view.size()}});
    images.push_back(view8(image, rig.sensor.bits));
  }
  // The empty scene (as a lab records before the shot), for background subtraction; its own noise.
  {
    const Frame empty = renderer.render(rig.camera, SphereInstances{}, rig.light);
    const cv::Mat light = apply_distortion(maps, average_frames({empty.color}), cv::INTER_LINEAR);
    write_atomic_image(opt.out_dir / "background.png", stored(expose(light, rig.sensor, kBackgroundFrame), rig.sensor.bits));
  }
  // Contact sheet: the first four frames labelled with their times, like the paper's Figure 7.
  if (!images.empty()) {
    const int cell = 512;
    cv::Mat sheet(2 * cell, 2 * cell, CV_8UC3, cv::Scalar(0, 0, 0));
    for (size_t k = 0; k < std::min<size_t>(4, images.size()); ++k) {
      cv::Mat small;
      cv::resize(images[k], small, cv::Size(cell, cell), 0, 0, cv::INTER_AREA);
      const char label[4] = {'a', 'b', 'c', 'd'};
      cv::putText(small, fmt::format("({}) {:g} us", label[k], times_us[k]), cv::Point(12, 36), cv::FONT_HERSHEY_SIMPLEX, 1.0,
                  cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
      small.copyTo(sheet(cv::Rect(static_cast<int>(k % 2) * cell, static_cast<int>(k / 2) * cell, cell, cell)));
    }
    write_atomic_image(opt.out_dir / "contact_sheet.png", sheet);
    // Video (Motion-JPEG AVI, 10 frames/s playback) through OpenCV's VideoWriter.
    const auto tmp = opt.out_dir / "impact.avi.tmp.avi";
    cv::VideoWriter video(tmp.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, images[0].size());
    if (video.isOpened()) {
      for (const auto& im : images) video.write(im);
      video.release();
      std::filesystem::rename(tmp, opt.out_dir / "impact.avi");
    }
  }
  return {{"schema", 1},
          {"scene", "flight"},
          {"look", opt.look},
          {"run", opt.run_dir.string()},
          {"camera", "camera.yaml"},
          {"first_contact_s", t_contact},
          {"frames", frames},
          {"contact_sheet", "contact_sheet.png"},
          {"background", "background.png"},
          {"video", std::filesystem::exists(opt.out_dir / "impact.avi") ? "impact.avi" : ""},
          {"gl", ctx->description()}};
}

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

}  // namespace

CameraRig with_resolution(CameraRig rig, int w, int h) {
  if (w <= 0 || h <= 0) throw std::invalid_argument("with_resolution: expected a size > 0");
  Camera& c = rig.camera;
  const double sx = static_cast<double>(w) / c.width_px, sy = static_cast<double>(h) / c.height_px;
  c.fx_px *= sx;
  c.fy_px *= sy;
  c.cx_px = (c.cx_px + 0.5) * sx - 0.5;
  c.cy_px = (c.cy_px + 0.5) * sy - 0.5;
  c.width_px = w;
  c.height_px = h;
  return rig;
}

nlohmann::json render_run(const RenderRunOptions& opt) {
  const auto scenario_file = opt.run_dir / "scenario.yaml";
  const sim::Scenario s = sim::load_scenario(scenario_file);
  const CameraRig rig = opt.rig ? *opt.rig : load_camera_rig(opt.camera_file);
  if (!s.particle.present) throw InputError(scenario_file.string(), 0, "cohesive_particle", "expected a run of the impact experiment");
  if (opt.look != "dem" && opt.look != "photo") throw InputError("--look", 0, "", "expected dem or photo, got '" + opt.look + "'");
  if (opt.scene != "flight" && opt.scene != "tray") throw InputError("--scene", 0, "", "expected flight or tray, got '" + opt.scene + "'");
  if (!opt.export_meshes.empty()) {
    mesh_extension(opt.export_meshes);  // refuses an unknown format
    if (opt.look != "photo") throw InputError("--export-meshes", 0, "", "expected --look photo (meshes are the photo look's rock pieces)");
  }
  nlohmann::json summary = opt.scene == "tray" ? render_tray(opt, s, rig) : render_flight(opt, s, rig);
  write_json_atomic(opt.out_dir / "render.json", summary);
  return summary;
}

}  // namespace crushlab::render
