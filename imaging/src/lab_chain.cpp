#include "crushlab/imaging/lab_chain.hpp"

#include <algorithm>
#include <cmath>

#include "crushlab/imaging/size_command.hpp"

namespace crushlab::imaging {

namespace fs = std::filesystem;

FlightVelocity measure_flight(const fs::path& frames, const fs::path& out_dir, const fs::path& sizing_file, int threads,
                              std::optional<cv::Vec3d> plane_point) {
  SizeOptions so;
  so.input = frames;
  so.calib = (fs::is_directory(frames) ? frames : frames.parent_path()) / "camera.yaml";
  so.out_dir = out_dir;
  so.sizing_file = sizing_file;
  if (plane_point) so.plane_point = *plane_point;
  so.threads = threads;
  so.replace_outputs = true;  // the lab chain owns its folders
  const nlohmann::json r = size_command(so);
  const nlohmann::json& v = r["velocity"];
  FlightVelocity f;
  f.measured = v["measured"].get<bool>();
  if (f.measured) {
    f.velocity_mps = v["velocity_mps"].get<double>();
    f.uncertainty_mps = v["uncertainty_mps"].get<double>();
    f.track = v["track"];
  } else {
    f.reason = v.value("reason", std::string());
  }
  return f;
}

SizingResult size_tray_photo(const fs::path& photo, const fs::path& out_dir, const fs::path& sizing_file, int threads,
                             double feed_mass_kg) {
  SizeOptions so;
  so.input = photo;
  so.calib = photo.parent_path() / "camera.yaml";
  if (fs::exists(photo.parent_path() / "background.png")) so.background = photo.parent_path() / "background.png";
  so.out_dir = out_dir;
  so.sizing_file = sizing_file;
  so.plane_normal = cv::Vec3d(0, 0, 1);  // the tray, z = 0
  so.feed_mass_kg = feed_mass_kg;
  so.threads = threads;
  so.replace_outputs = true;  // the lab chain owns its folders
  SizingResult det;
  size_command(so, &det);
  return det;
}

}  // namespace crushlab::imaging
