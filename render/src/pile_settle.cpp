#include "crushlab/render/pile_settle.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <set>
#include <stdexcept>

namespace crushlab::render {

namespace {

constexpr double kMaxContacts = 24.0;     // as in settle_on_plane: the step stays stable with this many springs on a body
constexpr double kKtOverKn = 2.0 / 7.0;   // tangential over normal stiffness (a sphere's two modes oscillate alike)

double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1p-53; }  // exact on every platform

double sign(double v) { return v > 0.0 ? 1.0 : v < 0.0 ? -1.0 : 0.0; }

// The tangential force of a contact: a spring of stretch `shear` (kept in the contact plane of `nrm`,
// grown by the sliding velocity vt over dt) and a dashpot, capped by Coulomb's limit; on sliding the
// spring is cut back to the cap (Cundall & Strack 1979, eqs. 6–8). The force on the moving side.
Eigen::Vector3d tangential(Eigen::Vector3d& shear, const Eigen::Vector3d& nrm, const Eigen::Vector3d& vt, double kt, double c, double cap,
                           double dt) {
  shear -= shear.dot(nrm) * nrm;  // the contact plane turns with the body
  shear += vt * dt;
  Eigen::Vector3d f = -kt * shear - c * vt;
  const double f_norm = f.norm();
  if (f_norm > cap) {
    f *= cap / f_norm;
    shear = -f / kt;
  }
  return f;
}

struct Candidate {
  int s = 0, t = 0;  // the body's sphere, the pile's sphere
  Eigen::Vector3d shear = Eigen::Vector3d::Zero();
};

}  // namespace

PileSpheres::PileSpheres(double cell_m) : cell_m_(cell_m) {
  if (!(cell_m > 0.0)) throw std::invalid_argument("PileSpheres: the cell must be > 0");
}

void PileSpheres::add(const PileBody& body, const PilePose& pose, int id) {
  if (!pose.centre_of_mass_m.allFinite() || !pose.orientation.coeffs().allFinite()) throw std::invalid_argument("PileSpheres: a pose that is not finite");
  const Eigen::Matrix3d rot = pose.orientation.toRotationMatrix();
  for (size_t s = 0; s < body.sphere_centre_m.size(); ++s) {
    const Eigen::Vector3d c = pose.centre_of_mass_m + rot * (body.sphere_centre_m[s] - body.body.centre_of_mass_m);
    if (2.0 * body.sphere_radius_m[s] > cell_m_) throw std::invalid_argument("PileSpheres: a sphere wider than the cell");
    columns_[key(static_cast<long long>(std::floor(c.x() / cell_m_)), static_cast<long long>(std::floor(c.y() / cell_m_)))].push_back(
        static_cast<int>(centre_m.size()));
    centre_m.push_back(c);
    radius_m.push_back(body.sphere_radius_m[s]);
    owner.push_back(id);
    max_radius_m = std::max(max_radius_m, body.sphere_radius_m[s]);
  }
}

void PileSpheres::near(const Eigen::Vector2d& xy, double reach_m, std::vector<int>& out) const {
  if (!xy.allFinite() || !std::isfinite(reach_m)) throw std::invalid_argument("PileSpheres: a query that is not finite");
  const long long x0 = static_cast<long long>(std::floor((xy.x() - reach_m) / cell_m_)), x1 = static_cast<long long>(std::floor((xy.x() + reach_m) / cell_m_));
  const long long y0 = static_cast<long long>(std::floor((xy.y() - reach_m) / cell_m_)), y1 = static_cast<long long>(std::floor((xy.y() + reach_m) / cell_m_));
  const size_t first = out.size();
  for (long long ix = x0; ix <= x1; ++ix)
    for (long long iy = y0; iy <= y1; ++iy) {
      const auto it = columns_.find(key(ix, iy));
      if (it == columns_.end()) continue;
      for (int t : it->second)
        if ((centre_m[t].head<2>() - xy).squaredNorm() < reach_m * reach_m) out.push_back(t);
    }
  std::sort(out.begin() + static_cast<long>(first), out.end());  // the order of addition, whatever the grid
}

PileSettle settle_on_pile(const PileBody& body, const PilePose& start, const PileSpheres& pile, const SettleParams& p, double friction_between) {
  const RigidBody& b = body.body;
  if (b.points_m.empty() || !(b.mass_kg > 0.0) || body.sphere_centre_m.size() != body.sphere_radius_m.size())
    throw std::invalid_argument("settle_on_pile: a body needs mass, hull points and one radius per sphere");
  if (!(friction_between >= 0.0) || !(p.friction >= 0.0)) throw std::invalid_argument("settle_on_pile: friction must be >= 0");
  std::vector<Eigen::Vector3d> hull, arm;  // from the centre of mass, body frame
  double reach = 0.0;
  for (const auto& q : b.points_m) {
    hull.push_back(q - b.centre_of_mass_m);
    reach = std::max(reach, hull.back().norm());
  }
  for (const auto& c : body.sphere_centre_m) arm.push_back(c - b.centre_of_mass_m);
  // Spring, dashpot and step as settle_on_plane's (rigid_settle.cpp).
  const double size = std::max(2.0 * reach, 1e-9), m = b.mass_kg, g = p.gravity_m_s2;
  const double k = p.stiffness_factor * m * g / size, kt = kKtOverKn * k;
  const double c = 2.0 * p.damping_ratio * std::sqrt(k * m / kMaxContacts);
  const double i_min = b.inertia_kg_m2.eigenvalues().real().minCoeff();
  const double omega = std::sqrt(kMaxContacts * k / m * (1.0 + m * reach * reach / std::max(i_min, 1e-30)));
  const double dt = 0.1 * std::numbers::pi / omega;
  const Eigen::Matrix3d inv_i_body = b.inertia_kg_m2.inverse();

  Eigen::Quaterniond q = start.orientation.normalized();
  Eigen::Vector3d x = start.centre_of_mass_m, v = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> tray_shear(hull.size(), Eigen::Vector3d::Zero());
  // Candidate sphere pairs, rebuilt once a sphere may have moved half the skin.
  double r_max = 0.0;
  for (double r : body.sphere_radius_m) r_max = std::max(r_max, r);
  const double skin = 0.5 * std::max(r_max, pile.max_radius_m);
  std::vector<Candidate> cand;
  Eigen::Vector3d x_built = x;
  Eigen::Quaterniond q_built = q;
  std::vector<int> near;
  // Candidates come in (s, t) order: spheres in turn, the pile's neighbours of each sorted (near()).
  const auto before = [](const Candidate& lhs, const Candidate& rhs) { return lhs.s != rhs.s ? lhs.s < rhs.s : lhs.t < rhs.t; };
  auto build = [&]() {
    std::vector<Candidate> next;
    for (size_t s = 0; s < arm.size(); ++s) {
      const Eigen::Vector3d ps = x + q * arm[s];
      near.clear();
      pile.near(ps.head<2>(), body.sphere_radius_m[s] + pile.max_radius_m + skin, near);
      for (int t : near) {
        const double r = body.sphere_radius_m[s] + pile.radius_m[t] + skin;
        if ((pile.centre_m[t] - ps).squaredNorm() >= r * r) continue;
        Candidate cd{static_cast<int>(s), t, Eigen::Vector3d::Zero()};
        const auto old = std::lower_bound(cand.begin(), cand.end(), cd, before);  // a contact that goes on keeps its stretch
        if (old != cand.end() && old->s == cd.s && old->t == cd.t) cd.shear = old->shear;
        next.push_back(cd);
      }
    }
    cand = std::move(next);
    x_built = x;
    q_built = q;
  };
  build();

  PileSettle out;
  SettleResult& res = out.rest;
  double quiet = 0.0;
  const long max_steps = static_cast<long>(p.max_time_s / dt) + 1;
  for (long step = 0; step < max_steps; ++step) {
    const Eigen::Matrix3d rot = q.toRotationMatrix();
    Eigen::Vector3d force(0.0, 0.0, -m * g), torque = Eigen::Vector3d::Zero();
    double vmax = 0.0;
    bool touched = false;
    for (size_t h = 0; h < hull.size(); ++h) {  // the tray
      const Eigen::Vector3d r = rot * hull[h], vp = v + w.cross(r);
      vmax = std::max(vmax, vp.norm());
      const double z = x.z() + r.z();
      if (z > 0.0) {
        tray_shear[h].setZero();  // out of contact: the tangential spring lets go
        continue;
      }
      touched = true;
      const double fn = std::max(0.0, -k * z - c * vp.z());
      const Eigen::Vector3d f =
          Eigen::Vector3d(0.0, 0.0, fn) + tangential(tray_shear[h], Eigen::Vector3d::UnitZ(), Eigen::Vector3d(vp.x(), vp.y(), 0.0), kt, c, p.friction * fn, dt);
      force += f;
      torque += r.cross(f);
    }
    for (Candidate& cd : cand) {  // the pile, at rest
      const Eigen::Vector3d ps = x + rot * arm[cd.s], d = ps - pile.centre_m[cd.t];
      const double dist = d.norm(), overlap = body.sphere_radius_m[cd.s] + pile.radius_m[cd.t] - dist;
      if (overlap < 0.0 || dist <= 0.0) {
        cd.shear.setZero();
        continue;
      }
      touched = true;
      const Eigen::Vector3d nrm = d / dist;  // from the pile's sphere to the body's
      const Eigen::Vector3d r = pile.centre_m[cd.t] + (pile.radius_m[cd.t] - 0.5 * overlap) * nrm - x;
      const Eigen::Vector3d vp = v + w.cross(r);
      const double vn = vp.dot(nrm);
      const double fn = std::max(0.0, k * overlap - c * vn);
      const Eigen::Vector3d f = fn * nrm + tangential(cd.shear, nrm, vp - vn * nrm, kt, c, friction_between * fn, dt);
      force += f;
      torque += r.cross(f);
    }
    for (int d = 0; d < 3; ++d) {  // Cundall's local damping (Cundall 1987)
      force[d] -= p.local_damping * std::abs(force[d]) * sign(v[d]);
      torque[d] -= p.local_damping * std::abs(torque[d]) * sign(w[d]);
    }
    const Eigen::Matrix3d inv_i_world = rot * inv_i_body * rot.transpose(), i_world = rot * b.inertia_kg_m2 * rot.transpose();
    v += force / m * dt;
    w += inv_i_world * (torque - w.cross(i_world * w)) * dt;  // Euler's equations, world frame
    x += v * dt;
    const Eigen::Vector3d half = 0.5 * dt * w;
    q.coeffs() += (Eigen::Quaterniond(0.0, half.x(), half.y(), half.z()) * q).coeffs();
    q.normalize();
    if ((x - x_built).norm() + q.angularDistance(q_built) * reach > 0.5 * skin) build();
    res.steps = step + 1;
    res.time_s += dt;
    quiet = vmax < p.rest_speed_m_s && touched ? quiet + dt : 0.0;
    if (quiet >= p.rest_time_s && res.time_s > 2.0 * p.rest_time_s) {
      res.settled = true;
      break;
    }
  }
  res.orientation = q;
  res.centre_of_mass_m = x;
  const double sink = 2.0 * size / p.stiffness_factor;
  for (const auto& a : hull)
    if (x.z() + (q * a).z() < sink) ++res.contacts;
  std::set<int> on;
  for (const auto& cd : cand)
    if ((x + q * arm[cd.s] - pile.centre_m[cd.t]).norm() < body.sphere_radius_m[cd.s] + pile.radius_m[cd.t] + 1e-3 * size / p.stiffness_factor)
      on.insert(pile.owner[cd.t]);
  out.touching.assign(on.begin(), on.end());
  return out;
}

PileResult pour_pile(const std::vector<PileBody>& bodies, const std::vector<Eigen::Quaterniond>& rest,
                     const std::vector<double>& footprint_area_m2, double coverage, std::uint64_t seed, const SettleParams& p,
                     double friction_between) {
  const size_t n = bodies.size();
  if (rest.size() != n || footprint_area_m2.size() != n) throw std::invalid_argument("pour_pile: one rest pose and footprint per body");
  if (!(coverage > 0.0 && coverage <= 1.0)) throw std::invalid_argument("pour_pile: coverage must lie in (0, 1]");
  PileResult res;
  res.bodies.resize(n);
  res.start.resize(n);
  res.settled = true;
  if (n == 0) return res;
  std::mt19937_64 rng(seed);
  std::vector<size_t> order(n);
  for (size_t j = 0; j < n; ++j) order[j] = j;
  for (size_t j = n; j > 1; --j) std::swap(order[j - 1], order[static_cast<size_t>(uniform01(rng) * static_cast<double>(j))]);  // Fisher–Yates
  double area = 0.0, r_max = 0.0;
  for (double a : footprint_area_m2) area += a;
  for (const auto& b : bodies)
    for (double r : b.sphere_radius_m) r_max = std::max(r_max, r);
  const double disc_r = std::sqrt(area / (std::numbers::pi * coverage));
  PileSpheres pile(2.0 * std::max(r_max, 1e-9));
  std::vector<std::set<int>> touching(n);
  std::vector<int> near;
  for (size_t j : order) {
    const PileBody& b = bodies[j];
    const double yaw = 2.0 * std::numbers::pi * uniform01(rng);
    const double rho = disc_r * std::sqrt(uniform01(rng)), phi = 2.0 * std::numbers::pi * uniform01(rng);
    const Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())) * rest[j].normalized();
    double zmin = 1e300;
    for (const auto& h : b.body.points_m) zmin = std::min(zmin, (q * (h - b.body.centre_of_mass_m)).z());
    Eigen::Vector3d x(rho * std::cos(phi), rho * std::sin(phi), -zmin);  // lowest point on the tray
    double lift = 0.0;  // ... or up to where its spheres rest on the pile's
    for (size_t s = 0; s < b.sphere_centre_m.size(); ++s) {
      const Eigen::Vector3d c = x + q * (b.sphere_centre_m[s] - b.body.centre_of_mass_m);
      near.clear();
      pile.near(c.head<2>(), b.sphere_radius_m[s] + pile.max_radius_m, near);
      for (int t : near) {
        const double reach = b.sphere_radius_m[s] + pile.radius_m[t];
        const double dxy2 = (c.head<2>() - pile.centre_m[t].head<2>()).squaredNorm();
        if (dxy2 < reach * reach) lift = std::max(lift, pile.centre_m[t].z() + std::sqrt(reach * reach - dxy2) - c.z());
      }
    }
    x.z() += lift;
    res.start[j] = {q, x};
    const PileSettle ps = settle_on_pile(b, res.start[j], pile, p, friction_between);
    res.bodies[j] = ps.rest;
    res.time_s += ps.rest.time_s;
    res.steps += ps.rest.steps;
    res.settled = res.settled && ps.rest.settled;
    for (int other : ps.touching) {
      touching[j].insert(other);
      touching[static_cast<size_t>(other)].insert(static_cast<int>(j));
    }
    pile.add(b, {ps.rest.orientation, ps.rest.centre_of_mass_m}, static_cast<int>(j));
  }
  for (size_t j = 0; j < n; ++j) res.bodies_touching.push_back(static_cast<int>(touching[j].size()));
  return res;
}

}  // namespace crushlab::render
