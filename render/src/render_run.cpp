#include "crushlab/render/render_run.hpp"

#include <fmt/format.h>

#include <cmath>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>

#include "crushlab/render/scene_renderer.hpp"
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
std::vector<int> fragment_ids(const sim::Scenario& s, const std::vector<sim::Fragment>& frags) {
  std::vector<int> id(s.spheres.size(), 0);
  for (const auto& f : frags)
    for (int o : f.spheres) id[o] = f.id;
  return id;
}

void write_atomic_image(const std::filesystem::path& path, const cv::Mat& img) {
  std::vector<unsigned char> buf;
  if (!cv::imencode(path.extension().string(), img, buf)) throw std::runtime_error("cannot encode " + path.string());
  write_file_atomic(path, std::string(buf.begin(), buf.end()));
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
  if (rig.sensor.bits != 8 && rig.sensor.bits != 10 && rig.sensor.bits != 12)
    throw InputError(file.string(), 0, "bits", "expected 8, 10 or 12");
  if (rig.blur_samples < 1) throw InputError(file.string(), 0, "blur_samples", "expected an integer >= 1");
  if (!(rig.sensor.full_well_e > 0.0)) throw InputError(file.string(), 0, "full_well_e", "expected a number > 0 (electrons)");
  if (!(rig.sensor.read_noise_e >= 0.0)) throw InputError(file.string(), 0, "read_noise_e", "expected a number >= 0 (electrons)");
  if (!(rig.sensor.vignetting >= 0.0 && rig.sensor.vignetting < 1.0)) throw InputError(file.string(), 0, "vignetting", "expected a number in [0, 1)");
  if (!(rig.exposure_s >= 0.0)) throw InputError(file.string(), 0, "exposure_s", "expected a number >= 0 (s)");
  return rig;
}

nlohmann::json render_run(const RenderRunOptions& opt) {
  const auto scenario_file = opt.run_dir / "scenario.yaml";
  const sim::Scenario s = sim::load_scenario(scenario_file);
  const CameraRig rig = load_camera_rig(opt.camera_file);
  if (!s.particle.present) throw InputError(scenario_file.string(), 0, "cohesive_particle", "expected a run of the impact experiment");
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
  for (const auto& w : s.walls) {
    if (w.type != sim::WallType::Mesh) continue;
    std::vector<Eigen::Vector3f> tv;
    for (const auto& t : w.mesh.triangles)
      for (int k = 0; k < 3; ++k) tv.push_back(w.mesh.vertices[t[k]].cast<float>());
    renderer.add_mesh(tv, Eigen::Vector3f(0.55f, 0.57f, 0.60f));  // steel
  }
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
  auto instances = [&](const At& at, const std::vector<int>& fid) {
    const sim::State& st = at.sim->state();
    SphereInstances inst;
    for (size_t o = 0; o < s.spheres.size(); ++o) {
      const int i = at.sim->slot_of(static_cast<int>(o));
      Eigen::Vector3d x(st.x[i], st.y[i], st.z[i]);
      const double b = at.ballistic;
      if (b < 0.0) x += Eigen::Vector3d(st.vx[i], st.vy[i], st.vz[i]) * b + 0.5 * s.gravity_m_s2 * b * b;
      inst.centre_m.push_back(x.cast<float>());
      inst.radius_m.push_back(static_cast<float>(st.radius[i]));
      const int type = s.spheres[o].type;
      inst.albedo.push_back(type >= 0 ? kTypeColour[type % 8] : Eigen::Vector3f(0.6f, 0.6f, 0.6f));
      if (fid[o] > 65535) throw std::runtime_error("render: more than 65,535 fragments do not fit the 16-bit mask");
      inst.id.push_back(static_cast<std::uint16_t>(fid[o]));
    }
    return inst;
  };
  for (size_t k = 0; k < times_us.size(); ++k) {
    const double t = t_contact + 1e-6 * times_us[k];
    // Motion blur: renders sampled over the exposure, averaged; truth (mask, depth) at t itself.
    std::vector<cv::Mat> exposures;
    const std::vector<double> sub = exposure_times(t, rig.exposure_s, rig.blur_samples);
    std::vector<double> before, after;
    for (double ts_ : sub) (ts_ < t ? before : after).push_back(ts_);
    const std::vector<int> no_ids(s.spheres.size(), 0);  // blur samples give colour only
    auto render_at = [&](double tt) {
      const At at = state_at(tt);
      return renderer.render(rig.camera, instances(at, no_ids), rig.light).color;
    };
    for (double tt : before) exposures.push_back(render_at(tt));
    const At at = state_at(t);
    const auto frags = sim::find_fragments(s, *at.sim);
    const double ballistic = at.ballistic;
    const Frame truth_frame = renderer.render(rig.camera, instances(at, fragment_ids(s, frags)), rig.light);
    for (double tt : after) {
      if (tt == t) {
        exposures.push_back(truth_frame.color);
        continue;
      }
      exposures.push_back(render_at(tt));
    }
    const cv::Mat light = apply_distortion(maps, average_frames(exposures), cv::INTER_LINEAR);
    Frame f;
    f.id = apply_distortion(maps, truth_frame.id, cv::INTER_NEAREST);
    f.depth = apply_distortion(maps, truth_frame.depth, cv::INTER_NEAREST);
    const cv::Mat image = expose(light, rig.sensor, k);
    const std::string stem = fmt::format("{:04d}", k);
    write_atomic_image(opt.out_dir / ("frame_" + stem + ".png"), image);
    write_atomic_image(opt.out_dir / ("mask_" + stem + ".png"), f.id);
    write_atomic_image(opt.out_dir / ("depth_" + stem + ".tiff"), f.depth);
    f.color = image;
    // Ground truth: each fragment in view with its projected area.
    std::vector<long> area(frags.size() + 1, 0);
    for (int v = 0; v < f.id.rows; ++v)
      for (int u = 0; u < f.id.cols; ++u) {
        const int id = f.id.at<std::uint16_t>(v, u);
        if (id > 0 && id < static_cast<int>(area.size())) ++area[id];
      }
    nlohmann::json in_view = nlohmann::json::array();
    for (const auto& fr : frags) {
      if (area[fr.id] == 0) continue;
      Eigen::Vector3d c = fr.centroid_m;
      if (ballistic < 0.0) c += fr.velocity_m_s * ballistic + 0.5 * s.gravity_m_s2 * ballistic * ballistic;
      in_view.push_back({{"id", fr.id}, {"mass_kg", fr.mass_kg}, {"volume_m3", fr.volume_m3}, {"sieve_size_m", fr.sieve_size_m},
                         {"equivalent_diameter_m", fr.equivalent_diameter_m}, {"centroid_m", {c.x(), c.y(), c.z()}},
                         {"velocity_m_s", {fr.velocity_m_s.x(), fr.velocity_m_s.y(), fr.velocity_m_s.z()}},
                         {"projected_area_px", area[fr.id]}, {"spheres", fr.spheres.size()}});
    }
    const nlohmann::json truth = {{"schema", 1}, {"time_after_contact_us", times_us[k]}, {"time_s", t},
                                  {"exposure_s", rig.exposure_s}, {"blur_samples", rig.blur_samples},
                                  {"camera", "camera.yaml"}, {"frame", "frame_" + stem + ".png"},
                                  {"mask", "mask_" + stem + ".png"}, {"depth", "depth_" + stem + ".tiff"},
                                  {"depth_unit", "m along the camera axis, 0 = nothing"}, {"fragments", in_view}};
    write_json_atomic(opt.out_dir / ("frame_" + stem + ".json"), truth);
    frames.push_back({{"index", k}, {"time_after_contact_us", times_us[k]}, {"fragments_in_view", in_view.size()}});
    cv::Mat view8;  // 8-bit colour view for the contact sheet and the video
    f.color.convertTo(view8, CV_8U, f.color.depth() == CV_16U ? 255.0 / (std::pow(2.0, rig.sensor.bits) - 1.0) : 1.0);
    if (view8.channels() == 1) cv::cvtColor(view8, view8, cv::COLOR_GRAY2BGR);
    images.push_back(view8);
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
  nlohmann::json summary = {{"schema", 1},
                            {"run", opt.run_dir.string()},
                            {"camera", "camera.yaml"},
                            {"first_contact_s", t_contact},
                            {"frames", frames},
                            {"contact_sheet", "contact_sheet.png"},
                            {"video", std::filesystem::exists(opt.out_dir / "impact.avi") ? "impact.avi" : ""},
                            {"gl", ctx->description()}};
  write_json_atomic(opt.out_dir / "render.json", summary);
  return summary;
}

}  // namespace crushlab::render
