#pragma once
// What the flight and tray scenes of `crushlab render` share (private to render/src): the rock
// (sub-spheres in the particle's body frame and their Voronoi cells), positions and instances,
// truth records, mask areas, frame storage and atomic image writes.
#include <filesystem>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "crushlab/render/pile_settle.hpp"
#include "crushlab/render/render_run.hpp"
#include "crushlab/render/rock_cells.hpp"
#include "crushlab/render/scene_renderer.hpp"
#include "crushlab/sim/analysis/fragments.hpp"
#include "crushlab/sim/engine/simulation.hpp"
#include "crushlab/sim/scenario/scenario.hpp"

namespace crushlab::render::run_parts {

constexpr std::uint64_t kBackgroundFrame = 1u << 30;  // noise stream of the empty-scene frame

// The particle's spheres in its body frame (relative to its centre at t = 0) and, for the photo
// look, their Voronoi cells.
struct Rock {
  int first = 0, count = 0;
  std::vector<Eigen::Vector3d> body;
  RockCells cells;
  bool photo = false;
};

void write_atomic_image(const std::filesystem::path& path, const cv::Mat& img);

// 10- and 12-bit frames are stored MSB-aligned in 16-bit PNGs (value x 2^(16 - bits)), as most
// high-speed cameras export them, so any reader sees the full 16-bit range.
cv::Mat stored(const cv::Mat& image, int bits);

Rock make_rock(const sim::Scenario& s, bool photo);

// Cell indices per fragment (particle spheres are cells first_sphere.. in order).
std::vector<std::vector<int>> members(const Rock& rock, const std::vector<sim::Fragment>& frags);

void check_mask_capacity(const std::vector<sim::Fragment>& frags);

nlohmann::json fragment_truth(const sim::Fragment& fr, const Eigen::Vector3d& c, long area_px);

std::vector<long> mask_areas(const cv::Mat& id, size_t max_id);

// Particle sphere positions (scenario order) of a simulation, extrapolated back by `ballistic` (< 0) in free flight.
std::vector<Eigen::Vector3d> positions(const sim::Scenario& s, const Rock& rock, const sim::Simulation& sim, double ballistic);

SphereInstances dem_instances(const sim::Scenario& s, const Rock& rock, const std::vector<Eigen::Vector3d>& x,
                              const std::vector<sim::Fragment>& frags, bool with_ids);

void write_meshes(const Rock& rock, const RockPose& pose, const std::vector<sim::Fragment>& frags,
                  const std::filesystem::path& file, const std::string& format);

// A fragment on the tray: world = rot * body + shift; outline: its surface points in the world.
struct TrayPlacement {
  Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> outline;
  bool settled = false;      // its settle (alone, or on the pile) came to rest
  double settle_s = 0.0;
  long settle_steps = 0;
  int contacts = 0;          // hull points on the tray at rest
  int bodies_touching = -1;  // scattered: other fragments it touches at rest (-1: rows, not computed)
};

// The placement of a body (frame: `turn` applied to the rock's body frame) at a settle's pose.
TrayPlacement placed_at(const Eigen::Quaterniond& orientation, const Eigen::Vector3d& com_world, const Eigen::Vector3d& com_body,
                        const Eigen::Matrix3d& turn, const std::vector<Eigen::Vector3d>& outline);

// tray_layout.cpp: rows of rest poses (shelves, tallest first, gap apart, or slid until the convex
// footprints touch), moved in place; or a pour of the bodies settled together (pile_settle.hpp),
// each starting from its rest pose turned about the vertical. Returns the pile's summary.
void layout_rows(std::vector<TrayPlacement>& placed, double gap, bool touching);
cv::Rect2d layout_extent(const std::vector<TrayPlacement>& placed);  // the outlines' box on the tray (m)
nlohmann::json layout_scattered(std::vector<TrayPlacement>& placed, const std::vector<PileBody>& bodies,
                                const std::vector<Eigen::Quaterniond>& rest, const std::vector<Eigen::Matrix3d>& turn,
                                const std::vector<std::vector<Eigen::Vector3d>>& outline, const SettleParams& sp,
                                double friction_between, double coverage, std::uint64_t seed);

// The two scenes (flight_scene.cpp, tray_scene.cpp).
nlohmann::json render_flight(const RenderRunOptions& opt, const sim::Scenario& s, const CameraRig& rig);
nlohmann::json render_tray(const RenderRunOptions& opt, const sim::Scenario& s, CameraRig rig);

}  // namespace crushlab::render::run_parts
