
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <chrono>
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

// The paper's Figure 3 colours of the particle types (large, small sub-spheres of each part).
const Eigen::Vector3f kTypeColour[8] = {{0.80f, 0.10f, 0.10f}, {0.05f, 0.35f, 0.10f}, {0.15f, 0.25f, 0.85f},
                                        {0.45f, 0.85f, 0.45f}, {0.20f, 0.65f, 0.20f}, {0.50f, 0.30f, 0.10f},
                                        {0.95f, 0.55f, 0.75f}, {0.18f, 0.18f, 0.18f}};

}  // namespace

void write_atomic_image(const std::filesystem::path& path, const cv::Mat& img) {
  std::vector<unsigned char> buf;
  if (!cv::imencode(path.extension().string(), img, buf)) throw std::runtime_error("cannot encode " + path.string());
  write_file_atomic(path, std::string(buf.begin(), buf.end()));
}

// 10- and 12-bit frames are stored MSB-aligned in 16-bit PNGs (value x 2^(16 - bits)), as most
// high-speed cameras export them, so any reader sees the full 16-bit range.
cv::Mat stored(const cv::Mat& image, int bits) {
  if (image.depth() != CV_16U || bits >= 16) return image;
  cv::Mat out;
  image.convertTo(out, CV_16U, std::pow(2.0, 16 - bits));
  return out;
}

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

void write_meshes(const Rock& rock, const RockPose& pose, const std::vector<sim::Fragment>& frags,
                  const std::filesystem::path& file, const std::string& format) {
  const auto meshes = fragment_meshes(rock.cells, pose);
  std::vector<int> ids;
  for (const auto& m : meshes) ids.push_back(frags[m.group].id);
  export_fragment_meshes(meshes, ids, file, format);
}

}  // namespace crushlab::render::run_parts
