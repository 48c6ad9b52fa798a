// Probes: per-step contact history of a probed sphere against a sphere or a wall, and its summary (contact times, rebound).
#include "engine.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "vector_ops.hpp"

namespace crushlab::sim {

double Engine::probe_overlap(const ProbeRecord& p) const {
  const int a = p.a;
  const Eigen::Vector3d x(st_.x[a], st_.y[a], st_.z[a]);
  const double r = st_.radius[a];
  if (p.b >= 0) {
    const int b = p.b;
    return r + st_.radius[b] - (x - Eigen::Vector3d(st_.x[b], st_.y[b], st_.z[b])).norm();
  }
  const WallSpec& w = sc_.walls[p.spec.wall];
  if (w.type == WallType::Plane) return r - (x - w.point_m).dot(w.normal);
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : w.mesh.triangles)
    best = std::min(best, (x - closest_point_on_triangle(x, w.mesh.vertices[t[0]], w.mesh.vertices[t[1]], w.mesh.vertices[t[2]]).point).squaredNorm());
  return r - std::sqrt(best);
}

// The probes' state at t = 0: the incident velocity and spin are those of the initial state (a
// contact that starts within the first step still has them), and the first overlap test has a
// predecessor.
void Engine::init_probes() {
  for (auto& p : probes_) {
    const int a = p.a;
    const double v[3] = {st_.vx[a], st_.vy[a], st_.vz[a]}, w[3] = {st_.wx[a], st_.wy[a], st_.wz[a]};
    std::copy(v, v + 3, p.summary.incident_velocity);
    std::copy(w, w + 3, p.summary.incident_angular_velocity);
    p.prev_t = 0.0;
    p.prev_overlap = probe_overlap(p);
  }
}

namespace {
// Tangential part of f with respect to the unit normal n.
void tangential(const double f[3], const double n[3], double out[3]) {
  const double fn = f[0] * n[0] + f[1] * n[1] + f[2] * n[2];
  for (int q = 0; q < 3; ++q) out[q] = f[q] - fn * n[q];
}
double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
}  // namespace

void Engine::update_probes() {
  for (auto& p : probes_) {
    const int a = p.a;
    ProbeSample smp{};
    smp.t_s = t_;
    smp.v[0] = st_.vx[a]; smp.v[1] = st_.vy[a]; smp.v[2] = st_.vz[a];
    smp.w[0] = st_.wx[a]; smp.w[1] = st_.wy[a]; smp.w[2] = st_.wz[a];
    // The velocity of a's contact point relative to the other body's, for a normal n towards a and
    // lever arms arm_a, arm_b: u = v_a - v_b - (arm_a w_a + arm_b w_b) x n.
    auto contact_velocity = [&](const double n[3], double arm_a, double arm_b, const double vb[3], const double wb[3], double u[3]) {
      const double s[3] = {arm_a * smp.w[0] + arm_b * wb[0], arm_a * smp.w[1] + arm_b * wb[1], arm_a * smp.w[2] + arm_b * wb[2]};
      double sxn[3];
      cross(s, n, sxn);
      for (int q = 0; q < 3; ++q) u[q] = smp.v[q] - vb[q] - sxn[q];
    };
    double n[3] = {0, 0, 0};  // towards the probed sphere
    double u[3] = {0, 0, 0};  // a's contact point relative to the other body's
    bool contact = false;
    if (p.b >= 0) {
      const int b = p.b;
      const int k = pairs_.find(a, b);
      contact = k >= 0 && pactive_[k];
      if (contact) {
        const PairOut& o = pout_[k];
        smp.overlap_m = o.overlap;
        smp.normal_force_n = o.fn;
        smp.contact_points = 1;
        const double dx = st_.x[a] - st_.x[b], dy = st_.y[a] - st_.y[b], dz = st_.z[a] - st_.z[b];
        const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
        n[0] = dx / d; n[1] = dy / d; n[2] = dz / d;
        const double vb[3] = {st_.vx[b], st_.vy[b], st_.vz[b]}, wb[3] = {st_.wx[b], st_.wy[b], st_.wz[b]};
        contact_velocity(n, st_.radius[a] - 0.5 * o.overlap, st_.radius[b] - 0.5 * o.overlap, vb, wb, u);
        const double sign = pairs_.first[k] == a ? 1.0 : -1.0;  // o.f is the force on the pair's first sphere
        const double fa[3] = {sign * o.f[0], sign * o.f[1], sign * o.f[2]};
        double ft[3], ut[3];
        tangential(fa, n, ft);
        tangential(u, n, ut);
        smp.tangential_force_n = std::sqrt(dot3(ft, ft));
        smp.friction_power_w = dot3(ft, ut);
      }
    } else {
      const int base = a * kMaxWallContacts;
      const double zero[3] = {0, 0, 0};
      for (int s = 0; s < cur_.count[a]; ++s) {
        if (cur_.wall[base + s] != p.spec.wall) continue;
        contact = true;
        ++smp.contact_points;
        const int q = base + s;
        const double ns[3] = {cur_.nx[q], cur_.ny[q], cur_.nz[q]}, ft[3] = {cur_.ftx[q], cur_.fty[q], cur_.ftz[q]};
        double us[3], ut[3];
        contact_velocity(ns, st_.radius[a] - cur_.overlap[q], 0.0, zero, zero, us);
        tangential(us, ns, ut);
        smp.friction_power_w += dot3(ft, ut);
        smp.tangential_force_n += std::sqrt(dot3(ft, ft));
        smp.normal_force_n += cur_.fn[q];
        if (cur_.overlap[q] > smp.overlap_m) {
          smp.overlap_m = cur_.overlap[q];
          std::copy(ns, ns + 3, n);
          std::copy(us, us + 3, u);
        }
      }
    }
    const double overlap = contact ? smp.overlap_m : probe_overlap(p);
    if (contact) {
      const double un = u[0] * n[0] + u[1] * n[1] + u[2] * n[2];
      smp.normal_velocity_m_s = un;
      const double ut[3] = {u[0] - un * n[0], u[1] - un * n[1], u[2] - un * n[2]};
      smp.tangential_velocity_m_s = std::sqrt(dot3(ut, ut));
      ProbeSummary& sm = p.summary;
      if (!p.in_contact) {
        ++sm.contacts;
        if (sm.contacts == 1) {
          const double f = p.prev_overlap < 0.0 ? -p.prev_overlap / (overlap - p.prev_overlap) : 0.0;
          sm.contact_start_s = p.prev_t + f * (t_ - p.prev_t);
        }
      }
      if (sm.contacts == 1) {
        sm.friction_work_j += smp.friction_power_w * dt_;  // F_t . u_t at the step's end, times the step
        sm.max_friction_work_j = std::max(sm.max_friction_work_j, sm.friction_work_j);
        sm.max_overlap_m = std::max(sm.max_overlap_m, smp.overlap_m);
        sm.max_normal_force_n = std::max(sm.max_normal_force_n, smp.normal_force_n);
        sm.max_contact_points = std::max(sm.max_contact_points, smp.contact_points);
        std::copy(n, n + 3, sm.normal);
      }
      p.samples.push_back(smp);
    } else if (p.in_contact && p.summary.contacts == 1) {
      ProbeSummary& sm = p.summary;
      const double f = p.prev_overlap / (p.prev_overlap - overlap);
      sm.contact_end_s = p.prev_t + f * (t_ - p.prev_t);
      sm.contact_duration_s = sm.contact_end_s - sm.contact_start_s;
      double vr[3];
      for (int q = 0; q < 3; ++q) {
        sm.rebound_velocity[q] = smp.v[q];
        sm.rebound_angular_velocity[q] = smp.w[q];
        vr[q] = smp.v[q];
      }
      if (p.b >= 0) {
        vr[0] -= st_.vx[p.b]; vr[1] -= st_.vy[p.b]; vr[2] -= st_.vz[p.b];
      }
      const double vn = vr[0] * sm.normal[0] + vr[1] * sm.normal[1] + vr[2] * sm.normal[2];
      const double vt = std::sqrt(std::max(0.0, vr[0] * vr[0] + vr[1] * vr[1] + vr[2] * vr[2] - vn * vn));
      sm.rebound_angle_deg = std::atan2(vt, vn) * 180.0 / std::numbers::pi;
      sm.rebounded = true;
    }
    if (!contact && p.summary.contacts == 0) {
      for (int q = 0; q < 3; ++q) {
        p.summary.incident_velocity[q] = smp.v[q];
        p.summary.incident_angular_velocity[q] = smp.w[q];
      }
    }
    p.in_contact = contact;
    p.prev_t = t_;
    p.prev_overlap = overlap;
  }
}

}  // namespace crushlab::sim
