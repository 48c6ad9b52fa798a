#pragma once
// The lab's measurement chain (the paper, sec. 2.4), one meaning for every user (validate-sizing,
// synth-lab, the loop's raw data):
//   flight footage -> velocity: the free-flight frames sized, the ball's centroid tracked (velocity.hpp);
//   tray photo     -> the coarse fraction: the fragments retained on the lab sieve (4.75 mm) are weighed
//                     together and photographed on a tray; the photo's fragments (their sieve sizes and
//                     masses) split the weighed mass over the coarse classes;
//   sieves         -> the finer classes, weighed.
// A camera file `camera.yaml` lies beside the frames and the photo (as `crushlab render` writes it), and
// `background.png` (the empty scene) where there is one.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "crushlab/imaging/lab_psd.hpp"
#include "crushlab/imaging/sizing.hpp"

namespace crushlab::imaging {

struct FlightVelocity {
  bool measured = false;
  double velocity_mps = 0.0, uncertainty_mps = 0.0;
  std::string reason;        // why not measured
  nlohmann::json track;      // the frames used (size_command's velocity.track)
};

// The velocity from free-flight frames (a folder of frames or a video, camera.yaml beside them).
// plane_point: a point of the flight axis (the rig's known geometry; default the plate's centre).
FlightVelocity measure_flight(const std::filesystem::path& frames, const std::filesystem::path& out_dir,
                              const std::filesystem::path& sizing_file, int threads, std::optional<cv::Vec3d> plane_point = std::nullopt);

// A tray photo sized on the tray plane z = 0 (camera.yaml and background.png beside it): its
// fragments with sizes and masses (and labels). feed_mass_kg > 0: mass not seen is reported as undetected.
SizingResult size_tray_photo(const std::filesystem::path& photo, const std::filesystem::path& out_dir,
                             const std::filesystem::path& sizing_file, int threads, double feed_mass_kg = 0.0);

// The PSD the chain's pieces make: lab_psd.hpp.

}  // namespace crushlab::imaging
