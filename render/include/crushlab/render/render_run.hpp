#pragma once
// `crushlab render`: high-speed-camera frames of a run with exact ground truth. The run directory's
// scenario.yaml is re-simulated (runs are deterministic) and stepped exactly onto each camera time
// (a copy of the simulation takes one shorter step; nothing is interpolated). t = 0 is the first
// contact with the plate (gap / speed after the start); negative times show the free flight.
#include <filesystem>
#include <limits>
#include <vector>

#include <nlohmann/json.hpp>

#include "crushlab/render/camera.hpp"
#include "crushlab/render/sensor.hpp"
#include "crushlab/render/scene_renderer.hpp"

namespace crushlab::render {

// A camera rig file (OpenCV FileStorage YAML): either a camera_matrix, or the physical lens
// (focal_length_m, pixel_pitch_m), with the pose (eye_m, target_m, up) and frame rate.
struct CameraRig {
  Camera camera;
  double fps = 10000.0;
  double exposure_s = 1e-5;
  int blur_samples = 8;     // renders per exposure (1 = no motion blur)
  SensorModel sensor;
  Lighting light;           // the lamp (the lab's 1000 W carbon lamp)
};
CameraRig load_camera_rig(const std::filesystem::path& file);

struct RenderRunOptions {
  std::filesystem::path run_dir, out_dir, camera_file;
  std::vector<double> times_us{0.0, 78.0, 152.0, 295.0};  // after first contact
  double fps = 0.0;                  // > 0: frames at this rate over [from_us, to_us] instead of times_us
  double from_us = std::numeric_limits<double>::quiet_NaN();  // default: five frames of free flight
  double to_us = 300.0;
  int threads = 1;
};

nlohmann::json render_run(const RenderRunOptions& opt);

}  // namespace crushlab::render
