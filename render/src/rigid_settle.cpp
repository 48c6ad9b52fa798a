#include "crushlab/render/rigid_settle.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <stdexcept>

namespace crushlab::render {

RigidBody clump_body(const std::vector<Eigen::Vector3d>& c, const std::vector<double>& r, const std::vector<double>& m) {
  if (c.empty() || c.size() != r.size() || c.size() != m.size()) throw std::invalid_argument("clump_body: mismatched sphere lists");
  RigidBody b;
  for (size_t i = 0; i < c.size(); ++i) {
    b.mass_kg += m[i];
    b.centre_of_mass_m += m[i] * c[i];
  }
  b.centre_of_mass_m /= b.mass_kg;
  for (size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3d d = c[i] - b.centre_of_mass_m;
    // Solid sphere 2/5 m r^2 plus the parallel-axis term m (|d|^2 I - d d^T).
    b.inertia_kg_m2 += 0.4 * m[i] * r[i] * r[i] * Eigen::Matrix3d::Identity() +
                       m[i] * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  return b;
}

std::vector<Eigen::Vector3d> extreme_points(const std::vector<Eigen::Vector3d>& pts, int directions) {
  std::set<size_t> keep;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < directions; ++k) {  // Fibonacci sphere
    const double z = 1.0 - (2.0 * k + 1.0) / directions, s = std::sqrt(std::max(0.0, 1.0 - z * z));
    const Eigen::Vector3d n(s * std::cos(golden * k), s * std::sin(golden * k), z);
    size_t best = 0;
    for (size_t i = 1; i < pts.size(); ++i)
      if (pts[i].dot(n) > pts[best].dot(n)) best = i;
    if (!pts.empty()) keep.insert(best);
  }
  std::vector<Eigen::Vector3d> out;
  for (size_t i : keep) out.push_back(pts[i]);
  return out;
}

SettleResult settle_on_plane(const RigidBody& body, const Eigen::Quaterniond& q0, const SettleParams& p) {
  if (body.points_m.empty() || !(body.mass_kg > 0.0)) throw std::invalid_argument("settle_on_plane: a body needs mass and contact points");
  std::vector<Eigen::Vector3d> arm;  // body frame, from the centre of mass
  double reach = 0.0;
  for (const auto& q : body.points_m) {
    arm.push_back(q - body.centre_of_mass_m);
    reach = std::max(reach, arm.back().norm());
  }
  const double size = std::max(2.0 * reach, 1e-9), m = body.mass_kg;
  const double k = p.stiffness_factor * m * p.gravity_m_s2 / size;  // N/m per contact point
  const Eigen::Matrix3d inv_i_body = body.inertia_kg_m2.inverse();
  const double i_min = body.inertia_kg_m2.eigenvalues().real().minCoeff();
  // Step: from the fastest mode, kMaxContacts points in contact turning the body about its weakest
  // axis; their dashpots stay stable too (kMaxContacts zeta omega_0 dt < 1). A curved skin face within
  // the sink holds up to about twenty points (0.3 mm facets); with ten, some rocked without end.
  constexpr double kMaxContacts = 24.0;
  // Dashpots: damping_ratio of the critical damping of kMaxContacts springs in parallel, shared among
  // them (each dashpot alone as strong would make the explicit step unstable: a period-2 cycle).
  const double c = 2.0 * p.damping_ratio * std::sqrt(k * m / kMaxContacts);  // N s/m per contact
  const double omega = std::sqrt(kMaxContacts * k / m * (1.0 + m * reach * reach / std::max(i_min, 1e-30)));
  const double dt = 0.1 * std::numbers::pi / omega;  // omega dt = 0.31, well inside symplectic Euler's bound of 2
  Eigen::Quaterniond q = q0.normalized();
  auto lowest = [&](const Eigen::Quaterniond& qq) {
    double zmin = 1e300;
    for (const auto& a : arm) zmin = std::min(zmin, (qq * a).z());
    return zmin;
  };
  Eigen::Vector3d x(0.0, 0.0, -lowest(q) + 1e-3 * size / p.stiffness_factor);
  Eigen::Vector3d v = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
  SettleResult res;
  double quiet = 0.0;
  const long max_steps = static_cast<long>(p.max_time_s / dt) + 1;
  for (long step = 0; step < max_steps; ++step) {
    const Eigen::Matrix3d rot = q.toRotationMatrix();
    Eigen::Vector3d force(0.0, 0.0, -m * p.gravity_m_s2), torque = Eigen::Vector3d::Zero();
    double vmax = 0.0;
    for (const auto& a : arm) {
      const Eigen::Vector3d r = rot * a;
      const Eigen::Vector3d vp = v + w.cross(r);
      vmax = std::max(vmax, vp.norm());
      const double z = x.z() + r.z();
      if (z >= 0.0) continue;
      const double fn = std::max(0.0, -k * z - c * vp.z());  // spring–dashpot, never pulling
      Eigen::Vector3d vt(vp.x(), vp.y(), 0.0);
      const double vt_norm = vt.norm();
      Eigen::Vector3d f(0.0, 0.0, fn);
      if (vt_norm > 0.0) f -= std::min(p.friction * fn, c * vt_norm) * vt / vt_norm;  // Coulomb, regularised
      force += f;
      torque += r.cross(f);
    }
    // Local non-viscous damping (Cundall 1987): each component of force and torque loses the share
    // local_damping of its magnitude against its velocity; it stops rocking on curved skin faces.
    for (int d = 0; d < 3; ++d) {
      force[d] -= p.local_damping * std::abs(force[d]) * (v[d] > 0.0 ? 1.0 : v[d] < 0.0 ? -1.0 : 0.0);
      torque[d] -= p.local_damping * std::abs(torque[d]) * (w[d] > 0.0 ? 1.0 : w[d] < 0.0 ? -1.0 : 0.0);
    }
    const Eigen::Matrix3d inv_i_world = rot * inv_i_body * rot.transpose();
    const Eigen::Matrix3d i_world = rot * body.inertia_kg_m2 * rot.transpose();
    v += force / m * dt;
    w += inv_i_world * (torque - w.cross(i_world * w)) * dt;  // Euler's equations, world frame
    x += v * dt;
    const Eigen::Vector3d half = 0.5 * dt * w;  // dq/dt = 1/2 (0, w) q
    q.coeffs() += (Eigen::Quaterniond(0.0, half.x(), half.y(), half.z()) * q).coeffs();
    q.normalize();
    res.steps = step + 1;
    res.time_s += dt;
    quiet = vmax < p.rest_speed_m_s ? quiet + dt : 0.0;
    if (quiet >= p.rest_time_s && res.time_s > 2.0 * p.rest_time_s) {
      res.settled = true;
      break;
    }
  }
  const double sink = 2.0 * size / p.stiffness_factor;
  const double zmin = lowest(q) + x.z();
  for (const auto& a : arm)
    if ((q * a).z() + x.z() - zmin < sink) ++res.contacts;
  x.z() -= zmin;  // lowest point exactly on the tray
  res.orientation = q;
  res.centre_of_mass_m = x;
  return res;
}

std::vector<SettleResult> settle_on_plane(const std::vector<RigidBody>& bodies, const SettleParams& p, int threads) {
  for (const auto& b : bodies)  // checked here: an exception must not leave the OpenMP region
    if (b.points_m.empty() || !(b.mass_kg > 0.0)) throw std::invalid_argument("settle_on_plane: a body needs mass and contact points");
  std::vector<SettleResult> out(bodies.size());
  const long n = static_cast<long>(bodies.size());
#pragma omp parallel for schedule(dynamic, 4) num_threads(std::max(1, threads))
  for (long i = 0; i < n; ++i) out[i] = settle_on_plane(bodies[i], Eigen::Quaterniond::Identity(), p);
  return out;
}

}  // namespace crushlab::render
