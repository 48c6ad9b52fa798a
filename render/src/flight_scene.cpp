// The flight scene: the high-speed camera's side view of a re-simulated run, frames at the camera times.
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

#include "crushlab/core/atomic_write.hpp"
#include "coco_annotations.hpp"
#include "crushlab/core/error.hpp"
#include "crushlab/render/rigid_settle.hpp"
#include "crushlab/render/scene_renderer.hpp"
#include "crushlab/render/scenery.hpp"
#include "crushlab/sim.hpp"
#include "run_parts.hpp"

namespace crushlab::render::run_parts {

namespace {

// Photo look in flight: each cell follows its sub-sphere and turns with its fragment.
RockPose flight_pose(const Rock& rock, const std::vector<Eigen::Vector3d>& now, const std::vector<sim::Fragment>& frags,
                     bool with_ids) {
  std::vector<std::uint16_t> ids;
  if (with_ids)
    for (const auto& f : frags) ids.push_back(static_cast<std::uint16_t>(f.id));
  return fragment_pose(rock.body, now, members(rock, frags), ids);
}

cv::Mat view8(const cv::Mat& image, int bits) {  // 8-bit colour view for sheets and video
  cv::Mat v;
  image.convertTo(v, CV_8U, image.depth() == CV_16U ? 255.0 / (std::pow(2.0, bits) - 1.0) : 1.0);
  if (v.channels() == 1) cv::cvtColor(v, v, cv::COLOR_GRAY2BGR);
  return v;
}

void add_wall_meshes(const sim::Scenario& s, SceneRenderer& renderer) {
  for (const auto& w : s.walls) {
    if (w.type != sim::WallType::Mesh) continue;
    std::vector<Eigen::Vector3f> tv;
    for (const auto& t : w.mesh.triangles)
      for (int k = 0; k < 3; ++k) tv.push_back(w.mesh.vertices[t[k]].cast<float>());
    renderer.add_mesh(tv, Eigen::Vector3f(0.55f, 0.57f, 0.60f));  // steel
  }
}

Frame draw(SceneRenderer& renderer, const CameraRig& rig, const sim::Scenario& s, const Rock& rock,
           const std::vector<Eigen::Vector3d>& x, const std::vector<sim::Fragment>& frags, bool with_ids) {
  if (rock.photo) return renderer.render_rock(rig.camera, flight_pose(rock, x, frags, with_ids), rig.light);
  return renderer.render(rig.camera, dem_instances(s, rock, x, frags, with_ids), rig.light);
}

}  // namespace

nlohmann::json render_flight(const RenderRunOptions& opt, const sim::Scenario& s, const CameraRig& rig) {
  const double t_contact = s.particle.speed_m_s > 0.0 ? s.particle.gap_m / s.particle.speed_m_s : 0.0;
  std::vector<double> times_us = opt.times_us;
  if (opt.fps > 0.0) {
    times_us.clear();
    const double from = std::isnan(opt.from_us) ? -5.0e6 / opt.fps : opt.from_us;  // five frames of free flight
    const double step = 1e6 / opt.fps;
    const double frames = std::floor((opt.to_us - from) / step + 1e-9) + 1.0;  // checked before any cast to an integer
    if (!(frames >= 1.0 && frames <= 100000.0))
      throw InputError("--fps", 0, "", fmt::format("expected 1 to 100,000 frames between --from and --to, {:g} asked for", frames));
    const long count = static_cast<long>(frames);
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
  CocoAnnotations coco("crushlab render: flight frames of " + opt.run_dir.string());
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
    coco.add_image("frame_" + stem + ".png", "mask_" + stem + ".png", id, in_view, {{"time_after_contact_us", times_us[k]}});
    frames.push_back({{"index", k}, {"time_after_contact_us", times_us[k]}, {"fragments_in_view", in_view.size()}});
    images.push_back(view8(image, rig.sensor.bits));
  }
  coco.write(opt.out_dir / "annotations.coco.json");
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
      commit_file_atomic(tmp, opt.out_dir / "impact.avi");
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
          {"coco", "annotations.coco.json"},
          {"video", std::filesystem::exists(opt.out_dir / "impact.avi") ? "impact.avi" : ""},
          {"gl", ctx->description()}};
}

}  // namespace crushlab::render::run_parts
