// Fragments poured onto a pile (pile_settle.hpp): a stacked body's sink against statics, a large body
// leaning on a small one held by friction, and a pour that ends at rest without overlap, with bodies
// leaning on others, and repeats bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <cstdlib>
#include <random>

#include "crushlab/render/pile_settle.hpp"

namespace crushlab::render {
namespace {

constexpr double kDensity = 2700.0;

// A clump of n x n x n touching spheres of radius r (spacing 2r) centred on `at`; hull points are the
// spheres' points along the axes and diagonals (as the tray scene's dem look).
PileBody cube(int n, double r, const Eigen::Vector3d& at = Eigen::Vector3d::Zero()) {
  std::vector<Eigen::Vector3d> c, pts;
  std::vector<double> rad, m;
  const double h = 0.5 * (n - 1);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        c.push_back(at + 2.0 * r * Eigen::Vector3d(i - h, j - h, k - h));
        rad.push_back(r);
        m.push_back(kDensity * 4.0 / 3.0 * std::numbers::pi * r * r * r);
      }
  for (const auto& q : c)
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz)
          if (dx || dy || dz) pts.push_back(q + r * Eigen::Vector3d(dx, dy, dz).normalized());
  PileBody b{clump_body(c, rad, m), c, rad};
  b.body.points_m = extreme_points(pts);
  return b;
}

double lowest(const PileBody& b, const SettleResult& r) {
  double z = 1e300;
  for (const auto& p : b.body.points_m) z = std::min(z, (r.orientation * (p - b.body.centre_of_mass_m) + r.centre_of_mass_m).z());
  return z;
}

// Deepest overlap of any two spheres of different bodies at rest.
double deepest_overlap(const std::vector<PileBody>& bodies, const std::vector<SettleResult>& rest) {
  std::vector<Eigen::Vector3d> c;
  std::vector<double> r;
  std::vector<size_t> owner;
  for (size_t i = 0; i < bodies.size(); ++i)
    for (size_t s = 0; s < bodies[i].sphere_centre_m.size(); ++s) {
      c.push_back(rest[i].orientation * (bodies[i].sphere_centre_m[s] - bodies[i].body.centre_of_mass_m) + rest[i].centre_of_mass_m);
      r.push_back(bodies[i].sphere_radius_m[s]);
      owner.push_back(i);
    }
  double worst = 0.0;
  for (size_t a = 0; a < c.size(); ++a)
    for (size_t b = a + 1; b < c.size(); ++b)
      if (owner[a] != owner[b]) worst = std::max(worst, r[a] + r[b] - (c[a] - c[b]).norm());
  return worst;
}

TEST(Render_PileSettle, StackedCubeSinksByItsWeightOverNineContacts) {
  // A 3 x 3 x 3 clump settles on the tray, a second one is dropped square onto it: its nine bottom
  // spheres rest on the lower one's nine top spheres. Statics: each of the nine springs carries M g / 9,
  // so the centres end 6r - M g / (9 k) apart, k = stiffness_factor M g / size.
  const double r = 1e-3;
  const PileBody a = cube(3, r), b = cube(3, r);
  SettleParams p;
  PileSpheres pile(2.0 * r);
  const PileSettle low = settle_on_pile(a, {Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 3.0 * r)}, pile, p, 0.6);
  ASSERT_TRUE(low.rest.settled);
  EXPECT_TRUE(low.touching.empty());
  pile.add(a, {low.rest.orientation, low.rest.centre_of_mass_m}, 0);
  const PileSettle top = settle_on_pile(b, {Eigen::Quaterniond::Identity(), low.rest.centre_of_mass_m + Eigen::Vector3d(0, 0, 6.0 * r)}, pile, p, 0.6);
  ASSERT_TRUE(top.rest.settled);
  const double size = 2.0 * r * (2.0 * std::sqrt(3.0) + 1.0);  // 2 x the corner sphere's diagonal point
  const double mg = b.body.mass_kg * p.gravity_m_s2, k = p.stiffness_factor * mg / size;
  const double gap = top.rest.centre_of_mass_m.z() - low.rest.centre_of_mass_m.z();
  EXPECT_NEAR(gap, 6.0 * r - mg / (9.0 * k), 0.1 * mg / (9.0 * k)) << "sink " << 6.0 * r - gap << " m, statics " << mg / (9.0 * k) << " m";
  EXPECT_LT((top.rest.centre_of_mass_m - low.rest.centre_of_mass_m).head<2>().norm(), 0.01 * r);
  ASSERT_EQ(top.touching.size(), 1u);
  EXPECT_EQ(top.touching[0], 0);
  EXPECT_GT(low.rest.contacts, 0);
  EXPECT_EQ(top.rest.contacts, 0);  // on the lower cube, not on the tray
}

TEST(Render_PileSettle, LargeBodyLeansOnASmallOneHeldByFriction) {
  // A 1 mm cube (2 x 2 x 2 spheres) at rest on the tray, a 6 mm one dropped half over it: the large one
  // ends tilted, one edge on the tray, leaning on the small one. Friction holds it: the tangential
  // springs keep the edge from creeping (a viscous stand-in for friction lets it slide flat).
  const double r = 1e-3, small = 1e-3;
  const PileBody a = cube(2, 0.25 * small), b = cube(3, r);
  PileSpheres pile(2.0 * r);
  const PileSettle low = settle_on_pile(a, {Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 0.5 * small)}, pile, SettleParams{}, 0.6);
  pile.add(a, {low.rest.orientation, low.rest.centre_of_mass_m}, 0);
  const PileSettle top = settle_on_pile(b, {Eigen::Quaterniond::Identity(), Eigen::Vector3d(2.5 * r, 0, small + 3.0 * r)}, pile, SettleParams{}, 0.6);
  ASSERT_TRUE(top.rest.settled);
  EXPECT_NEAR(lowest(b, top.rest), 0.0, 0.01 * r);  // an edge on the tray
  const Eigen::Vector3d up = top.rest.orientation * Eigen::Vector3d::UnitZ();
  const double tilt = std::acos(std::min(1.0, up.z()));
  EXPECT_GT(tilt, 0.1);  // about asin(1 mm / 6 mm) = 0.17 rad, less what it slid
  EXPECT_LT(tilt, 0.25);
  ASSERT_EQ(top.touching.size(), 1u);
  EXPECT_GT(top.rest.contacts, 0);
  std::vector<SettleResult> both = {low.rest, top.rest};
  EXPECT_LT(deepest_overlap({a, b}, both), 0.02 * small);
}

TEST(Render_PileSettle, PourEndsAtRestWithoutOverlapAndRepeats) {
  // Forty clumps of random shape and size poured on a disc at coverage 0.6.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<PileBody> bodies;
  std::vector<double> area;
  for (int i = 0; i < 40; ++i) {
    const double r = 0.4e-3 * (1.0 + 0.5 * (1.0 + u(rng)));
    std::vector<Eigen::Vector3d> c, pts;
    std::vector<double> rad, m;
    const int n = 1 + static_cast<int>(8.0 * (0.5 + 0.5 * u(rng)));
    for (int k = 0; k < n; ++k) {
      c.emplace_back(2.0 * r * u(rng), 2.0 * r * u(rng), 1.0 * r * u(rng));
      rad.push_back(r);
      m.push_back(kDensity * 4.0 / 3.0 * std::numbers::pi * r * r * r);
      for (int d = 0; d < 3; ++d)
        for (double s : {-1.0, 1.0}) pts.push_back(c.back() + s * r * Eigen::Vector3d::Unit(d));
    }
    PileBody b{clump_body(c, rad, m), c, rad};
    b.body.points_m = extreme_points(pts);
    bodies.push_back(b);
    area.push_back(std::numbers::pi * 4.0 * r * r);
  }
  const std::vector<Eigen::Quaterniond> rest(bodies.size(), Eigen::Quaterniond::Identity());
  const PileResult a = pour_pile(bodies, rest, area, 0.6, 11, SettleParams{}, 0.6);
  ASSERT_TRUE(a.settled) << a.time_s << " s";
  EXPECT_LT(deepest_overlap(bodies, a.bodies), 0.05 * 0.4e-3);
  int leaning = 0;
  for (size_t i = 0; i < bodies.size(); ++i) {
    EXPECT_GT(lowest(bodies[i], a.bodies[i]), -0.05 * 0.4e-3) << "body " << i;
    leaning += a.bodies_touching[i] > 0 ? 1 : 0;
  }
  EXPECT_GT(leaning, 4);  // a pour, not a spread: some lean on others
  // The sanitizer stage (scripts/test.sh) checks the pour's memory, not its repeatability: the Release
  // stage pours again (the same seed, then another); under ASan each pour takes ~19 s.
  if (std::getenv("CRUSHLAB_SANITIZER_STAGE")) return;
  const PileResult b = pour_pile(bodies, rest, area, 0.6, 11, SettleParams{}, 0.6);
  ASSERT_EQ(a.steps, b.steps);
  for (size_t i = 0; i < bodies.size(); ++i) {
    EXPECT_EQ(a.bodies[i].centre_of_mass_m, b.bodies[i].centre_of_mass_m);
    EXPECT_EQ(a.bodies[i].orientation.coeffs(), b.bodies[i].orientation.coeffs());
  }
  const PileResult other = pour_pile(bodies, rest, area, 0.6, 12, SettleParams{}, 0.6);
  EXPECT_NE(other.start[0].centre_of_mass_m, a.start[0].centre_of_mass_m);  // another seed, another pour
}

}  // namespace
}  // namespace crushlab::render
