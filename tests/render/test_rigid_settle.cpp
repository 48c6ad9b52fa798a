// The rigid settle of a fragment on the tray: mass properties against closed form, rest poses
// against statics (a box rests on a face, a toppling box falls, any body ends stable and on the plane).
#include <gtest/gtest.h>

#include <cmath>

#include "crushlab/core/random.hpp"
#include "crushlab/render/rigid_settle.hpp"

namespace crushlab::render {
namespace {

std::vector<Eigen::Vector3d> box_corners(double ax, double ay, double az) {
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < 8; ++i) v.emplace_back((i & 1 ? 0.5 : -0.5) * ax, (i & 2 ? 0.5 : -0.5) * ay, (i & 4 ? 0.5 : -0.5) * az);
  return v;
}

RigidBody box_body(double ax, double ay, double az, double density) {
  RigidBody b;
  b.points_m = box_corners(ax, ay, az);
  b.mass_kg = density * ax * ay * az;
  b.inertia_kg_m2 = b.mass_kg / 12.0 * Eigen::Vector3d(ay * ay + az * az, ax * ax + az * az, ax * ax + ay * ay).asDiagonal();
  return b;
}

// Signed area test: is p inside the convex polygon spanned by pts (xy)?
bool inside_hull(const std::vector<Eigen::Vector2d>& pts, const Eigen::Vector2d& p) {
  // Andrew's monotone chain, then the point on the inner side of every edge.
  std::vector<Eigen::Vector2d> s = pts;
  std::sort(s.begin(), s.end(), [](auto& a, auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> h(2 * s.size());
  size_t k = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], s[i]) <= 0) --k;
    h[k++] = s[i];
  }
  for (size_t i = s.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], s[i]) <= 0) --k;
    h[k++] = s[i];
  }
  h.resize(k - 1);
  if (h.size() < 3) return false;
  for (size_t i = 0; i < h.size(); ++i)
    if (cross(h[i], h[(i + 1) % h.size()], p) < 0) return false;
  return true;
}

TEST(Render_RigidSettle, ClumpInertiaMatchesParallelAxisTheorem) {
  // Two spheres of mass m, radius r, 2a apart along x: I_xx = 2 (2/5 m r^2), I_yy = I_zz = that + 2 m a^2.
  const double m = 2.0e-3, r = 1.0e-3, a = 3.0e-3;
  const RigidBody b = clump_body({{-a, 0, 0}, {a, 0, 0}}, {r, r}, {m, m});
  EXPECT_NEAR(b.mass_kg, 2 * m, 1e-15);
  EXPECT_NEAR(b.centre_of_mass_m.norm(), 0.0, 1e-15);
  EXPECT_NEAR(b.inertia_kg_m2(0, 0), 0.8 * m * r * r, 1e-18);
  EXPECT_NEAR(b.inertia_kg_m2(1, 1), 0.8 * m * r * r + 2 * m * a * a, 1e-18);
  EXPECT_NEAR(b.inertia_kg_m2(0, 1), 0.0, 1e-20);
}

TEST(Render_RigidSettle, ExtremePointsAreTheHullVertices) {
  std::vector<Eigen::Vector3d> pts = box_corners(2, 3, 4);
  pts.emplace_back(0.1, 0.2, -0.3);  // inside
  pts.emplace_back(0.5, 0.0, 0.0);   // inside
  EXPECT_EQ(extreme_points(pts).size(), 8u);
}

TEST(Render_RigidSettle, TiltedCubeComesToRestOnAFace) {
  const double side = 4e-3;
  const RigidBody b = box_body(side, side, side, 2650.0);
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
  const SettleResult r = settle_on_plane(b, q0, {});
  ASSERT_TRUE(r.settled);
  EXPECT_EQ(r.contacts, 4);
  EXPECT_NEAR(r.centre_of_mass_m.z(), 0.5 * side, 1e-3 * side);  // resting on a face, lowest point at z = 0
  const Eigen::Matrix3d rot = r.orientation.toRotationMatrix();
  EXPECT_NEAR(rot.row(2).cwiseAbs().maxCoeff(), 1.0, 1e-4);       // one body axis vertical
}

TEST(Render_RigidSettle, StandingSlabTopplesOntoALongSide) {
  // A 6 x 3 x 1.5 mm slab on its small end, tilted 0.3 rad past its thin side (critical: atan(0.75 / 3) = 0.245 rad): it falls over.
  const RigidBody b = box_body(1.5e-3, 3e-3, 6e-3, 2650.0);
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
  const SettleResult r = settle_on_plane(b, q0, {});
  ASSERT_TRUE(r.settled);
  const double h = r.centre_of_mass_m.z();
  EXPECT_TRUE(std::abs(h - 0.75e-3) < 2e-6 || std::abs(h - 1.5e-3) < 2e-6) << "centre of mass at " << h << " m";
  EXPECT_GE(r.contacts, 4);
}

TEST(Render_RigidSettle, RandomClumpsRestStablyOnThePlane) {
  core::Rng rng(7, core::RngPurpose::Packing);
  auto uni = [&](double a, double b) { return a + (b - a) * rng.uniform(); };
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<Eigen::Vector3d> c;
    std::vector<double> rad, mass;
    for (int i = 0; i < 12; ++i) {
      c.emplace_back(uni(-2e-3, 2e-3), uni(-1e-3, 1e-3), uni(-0.7e-3, 0.7e-3));
      rad.push_back(5e-4);
      mass.push_back(2650.0 * 4.0 / 3.0 * 3.14159 * 1.25e-10);
    }
    RigidBody b = clump_body(c, rad, mass);
    for (const auto& ci : c)  // contact points on each sphere's surface
      for (int k = 0; k < 6; ++k) b.points_m.push_back(ci + 5e-4 * Eigen::Vector3d::Unit(k / 2) * (k % 2 ? 1 : -1));
    b.points_m = extreme_points(b.points_m);
    const Eigen::Quaterniond q0(Eigen::AngleAxisd(uni(0, 6.28), Eigen::Vector3d(uni(-1, 1), uni(-1, 1), 1).normalized()));
    const SettleResult r = settle_on_plane(b, q0, {});
    ASSERT_TRUE(r.settled) << "trial " << trial;
    ASSERT_GE(r.contacts, 3) << "trial " << trial;
    std::vector<Eigen::Vector2d> support;
    double zmin = 1e9;
    for (const auto& p : b.points_m) {
      const Eigen::Vector3d w = r.orientation * (p - b.centre_of_mass_m) + r.centre_of_mass_m;
      zmin = std::min(zmin, w.z());
      if (w.z() < 2.0 * 4e-3 / SettleParams{}.stiffness_factor) support.push_back(w.head<2>());  // within the sink
    }
    EXPECT_NEAR(zmin, 0.0, 1e-12) << "trial " << trial;  // on the tray, not floating, not sunk
    EXPECT_TRUE(inside_hull(support, r.centre_of_mass_m.head<2>())) << "trial " << trial << ": not statically stable";
  }
}

}  // namespace
}  // namespace crushlab::render
