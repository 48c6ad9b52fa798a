#pragma once
// `crushlab validate-sizing RUN_DIR --out DIR [--sweep]`: renders the run's flight footage (for the
// velocity) and its tray photo (for the sizes), measures both with imaging/ through the camera files
// the renderer wrote, and compares with the simulation's truth:
//   velocity_rel_error   |v_measured - v_true| / v_true over the free-flight frames
//   count_recall         truth fragments matched by a detection (IoU >= 0.5 against the truth mask)
//   count_precision      detections matched to a truth fragment
//   median_size_rel_error  median |sieve_measured - sieve_true| / sieve_true over matches
//   psd_agreement        1 - 1/2 sum |dw| over the sieve classes against the DEM truth, with the
//                        classes >= 4.75 mm from the tray photo and the finer ones weighed from the
//                        truth, as the lab sieves them
//   psd_agreement_image_only  the same with every class from the photo (undetected mass counted)
//   photo_mass_fraction  the photo's mass estimate (shape model) over the weighed feed: below 1 where
//                        pieces are missed or the shape model makes them too light
//   psd_agreement_image_relative  the photo's classes as shares of its own estimated mass against the
//                        truth: the PSD's shape alone, a diagnostic (the photo's total bias set aside)
//   scattered            recall, precision, size errors and the photo-only PSD of a second tray of the
//                        same fragments poured and settled as a pile (truth: each fragment's visible part)
// The sweep repeats this over a grid of exposure blur, sensor noise and resolution and writes a table
// and a plot of where the algorithm breaks down.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace crushlab::lab {

struct ValidateOptions {
  std::filesystem::path run_dir, out_dir;  // run_dir: a complete run (run.status)
  // The output directory must be new or empty; true: an earlier crushlab output there is removed first
  // (core/run_dir.hpp). Internal callers that own the directory (campaign jobs, the loop) set it.
  bool replace_outputs = false;
  std::filesystem::path flight_camera, tray_camera, sizing_file;  // rig files and sizing parameters
  std::string look = "photo";
  std::string layout = "rows";  // the tray scored in full: rows | touching | scattered (render_run.hpp)
  bool score_scattered = true;   // also a scattered tray of the same fragments: recall, precision, sizes ("scattered")
  int threads = 1;
  // Overrides of the rigs (sweep): < 0 keeps the file's value.
  double exposure_s = -1.0, read_noise_e = -1.0;
  int resolution_px = -1;
  bool write_images = true;  // overlays of the flight and tray measurements
};

nlohmann::json validate_sizing(const ValidateOptions& opt);

struct SweepGrid {
  std::vector<double> exposure_s{0.0, 1e-5, 3e-5, 1e-4};
  std::vector<double> read_noise_e{0.0, 10.0, 100.0, 400.0};
  std::vector<int> resolution_px{256, 512, 1024};
};
SweepGrid load_sweep_grid(const std::filesystem::path& file);  // FileStorage YAML: the three lists

// Writes sweep.csv, sweep.json and sweep.png (gnuplot) in opt.out_dir.
nlohmann::json sweep_sizing(const ValidateOptions& base, const SweepGrid& grid);

}  // namespace crushlab::lab
