// Camera rig files (OpenCV FileStorage YAML) and the rig at another resolution.
#include "crushlab/render/render_run.hpp"

#include <opencv2/core.hpp>
#include <stdexcept>

#include "crushlab/core/error.hpp"
#include "crushlab/core/settings_reader.hpp"
#include "crushlab/core/storage_check.hpp"

namespace crushlab::render {

namespace {

Eigen::Vector3d vec3(const cv::FileNode& n, const Eigen::Vector3d& def) {  // checked a list of 3 (rig_keys)
  if (n.empty()) return def;
  std::vector<double> v;
  n >> v;
  return {v[0], v[1], v[2]};
}

// A camera file's keys and the rig's own.
core::StorageKeys rig_keys() {
  using core::StorageKind;
  core::StorageKeys k = core::camera_file_keys();
  for (const char* n : {"fps", "exposure_s", "full_well_e", "read_noise_e", "vignetting", "focal_length_m", "pixel_pitch_m", "lamp_intensity",
                        "ambient", "rock_variation", "scenery_scale", "fit_margin", "tray_gap_m", "tray_friction",
                        "fragment_friction", "pour_coverage"})
    k.push_back({n, StorageKind::Number});
  for (const char* n : {"blur_samples", "bits", "noise_seed", "shadow_map_px"}) k.push_back({n, StorageKind::Integer});
  for (const char* n : {"noise", "monochrome", "fit_view", "shadows"}) k.push_back({n, StorageKind::Flag});
  for (const char* n : {"background", "eye_m", "target_m", "up", "lamp_direction", "rock_albedo", "tray_albedo"}) k.push_back({n, StorageKind::Vec3});
  k.push_back({"scenery_file", StorageKind::Text});
  return k;
}

}  // namespace

CameraRig load_camera_rig(const std::filesystem::path& file) {
  core::check_storage_file(file, "camera rig file", rig_keys());  // typed, finite, each key once, with lines
  cv::FileStorage fs;
  std::string why;
  try {
    fs.open(file.string(), cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    why = ": " + e.msg;
  }
  if (!fs.isOpened()) throw InputError(file.string(), 0, "", "expected a camera rig file OpenCV FileStorage can read" + why);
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
    if (!fs["distortion_coefficients"].empty() && !fs["distortion_coefficients"].isSeq())
      throw InputError(file.string(), core::line_of_key(file, "distortion_coefficients"), "distortion_coefficients", "expected a plain list (k1, k2, p1, p2, k3) in a rig without camera_matrix");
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
  flag = rig.light.shadows ? 1 : 0;
  num("shadows", flag);
  rig.light.shadows = flag != 0;
  num("shadow_map_px", rig.light.shadow_map_px);
  if (rig.light.shadow_map_px < 256 || rig.light.shadow_map_px > 8192)
    throw InputError(file.string(), core::line_of_key(file, "shadow_map_px"), "shadow_map_px", "expected a side in [256, 8192] (texels)");
  if (!fs["scenery_file"].empty()) {
    const std::string f = core::storage_text(file, "scenery_file", "");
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
  num("fragment_friction", rig.fragment_friction);
  num("pour_coverage", rig.pour_coverage);
  if (!fs["tray_albedo"].empty()) rig.tray_albedo = vec3(fs["tray_albedo"], {0, 0, 0}).cast<float>();
  if (!(rig.fit_margin >= 0.0 && rig.fit_margin < 1.0)) throw InputError(file.string(), 0, "fit_margin", "expected a number in [0, 1)");
  if (!(rig.tray_gap_m >= 0.0)) throw InputError(file.string(), 0, "tray_gap_m", "expected a number >= 0 (m)");
  if (!(rig.tray_friction >= 0.0)) throw InputError(file.string(), 0, "tray_friction", "expected a number >= 0");
  if (!(rig.fragment_friction >= 0.0)) throw InputError(file.string(), 0, "fragment_friction", "expected a number >= 0");
  if (!(rig.pour_coverage > 0.0 && rig.pour_coverage <= 1.0)) throw InputError(file.string(), 0, "pour_coverage", "expected a number in (0, 1]");
  if (rig.sensor.bits != 8 && rig.sensor.bits != 10 && rig.sensor.bits != 12)
    throw InputError(file.string(), 0, "bits", "expected 8, 10 or 12");
  if (rig.blur_samples < 1) throw InputError(file.string(), 0, "blur_samples", "expected an integer >= 1");
  if (!(rig.sensor.full_well_e > 0.0)) throw InputError(file.string(), 0, "full_well_e", "expected a number > 0 (electrons)");
  if (!(rig.sensor.read_noise_e >= 0.0)) throw InputError(file.string(), 0, "read_noise_e", "expected a number >= 0 (electrons)");
  if (!(rig.sensor.vignetting >= 0.0 && rig.sensor.vignetting < 1.0)) throw InputError(file.string(), 0, "vignetting", "expected a number in [0, 1)");
  if (!(rig.exposure_s >= 0.0)) throw InputError(file.string(), 0, "exposure_s", "expected a number >= 0 (s)");
  if (!fs["fps"].empty() && !(rig.fps > 0.0 && rig.fps <= 1e7))
    throw InputError(file.string(), core::line_of_key(file, "fps"), "fps", "expected a frame rate in (0, 1e7] (frames/s)");
  if (rig.camera.width_px > 20000 || rig.camera.height_px > 20000)
    throw InputError(file.string(), core::line_of_key(file, "image_width"), "image_width", "expected an image of at most 20000 x 20000 pixels");
  return rig;
}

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

}  // namespace crushlab::render
