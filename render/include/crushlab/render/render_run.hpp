#pragma once
// `crushlab render`: high-speed-camera frames of a run with exact ground truth. The run directory's
// scenario.yaml is re-simulated (runs are deterministic) and stepped exactly onto each camera time
// (a copy of the simulation takes one shorter step; nothing is interpolated). t = 0 is the first
// contact with the plate (gap / speed after the start); negative times show the free flight.
// Two scenes: flight (the high-speed camera's side view, frames at the camera times) and tray (the
// collected fragments at the run's end, each settled as a rigid body on a flat tray, laid out apart
// under a top-down camera, or poured and settled together as a pile). Two looks: dem (the sub-spheres, coloured by type as in the paper's
// Figure 3) and photo (rock pieces: each fragment the union of its sub-spheres' Voronoi cells).
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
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
  std::filesystem::path scenery_file;  // chamber scenery (flight), relative paths resolved against the rig file
  double scenery_scale = 1e-3;         // scenery file units to m
  // Tray scene only.
  bool fit_view = false;    // raise the camera above the layout's centre until the layout fills the view
  double fit_margin = 0.05; // empty border, a fraction of the layout's extent on each side
  double tray_gap_m = 1e-3; // between neighbouring fragments' footprints
  Eigen::Vector3f tray_albedo = Eigen::Vector3f(0.05f, 0.06f, 0.08f);
  double tray_friction = 0.6;
  double fragment_friction = 0.6;  // scattered layout: Coulomb coefficient, fragment on fragment
  double pour_coverage = 0.5;      // scattered layout: footprint areas / the area of the disc they are poured on
};
CameraRig load_camera_rig(const std::filesystem::path& file);

struct RenderRunOptions {
  std::filesystem::path run_dir, out_dir, camera_file;  // run_dir: a complete run (run.status)
  // The output directory must be new or empty; true: an earlier crushlab output there is removed first
  // (core/run_dir.hpp). Internal callers that own the directory (campaign jobs, the loop) set it.
  bool replace_outputs = false;
  std::vector<double> times_us{0.0, 78.0, 152.0, 295.0};  // after first contact
  double fps = 0.0;                  // > 0: frames at this rate over [from_us, to_us] instead of times_us
  double from_us = std::numeric_limits<double>::quiet_NaN();  // default: five frames of free flight
  double to_us = 300.0;
  int threads = 1;
  std::string scene = "flight";      // flight | tray
  std::string look = "photo";        // photo | dem
  std::string layout = "rows";       // tray: rows (apart), touching (rows, neighbours' footprints touch) or scattered (poured, settled together)
  double min_sieve_mm = 0.0;         // tray: only fragments retained on this sieve (the lab sieves first)
  std::string export_meshes;         // "", obj, ply or gltf: fragment meshes per frame (photo look)
  std::optional<CameraRig> rig;      // instead of camera_file (sweeps change a loaded rig)
};

// The rig at another resolution, the same field of view (pixel pitch scaled).
CameraRig with_resolution(CameraRig rig, int width_px, int height_px);

nlohmann::json render_run(const RenderRunOptions& opt);

}  // namespace crushlab::render
