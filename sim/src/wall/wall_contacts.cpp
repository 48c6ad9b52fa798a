// Wall contacts of one particle: planes and triangle meshes (faces, edges, vertices as local distance minima), history matched to the last step's contacts.
#include "../engine/engine.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

#include "crushlab/sim/contact/rolling_friction_cdt.hpp"
#include "../engine/vector_ops.hpp"

namespace crushlab::sim {

// Contacts of particle i with all walls: fills cur_ slots, returns the count, adds to F, T, M.
int Engine::wall_contacts(int i, int slot0, const double v_end[3], const double w_end[3]) {
  struct Hit { int wall; double n[3]; double dist; };
  Hit hits[kMaxWallContacts];
  int nh = 0;
  const Eigen::Vector3d p_lab(st_.x[i], st_.y[i], st_.z[i]);
  const double r = st_.radius[i];
  int c = cand_offsets_[i];
  const int ce = cand_offsets_[i + 1];
  for (int w = 0; w < static_cast<int>(sc_.walls.size()); ++w) {
    const WallSpec& wall = sc_.walls[w];
    const Eigen::Vector3d p = p_lab - Eigen::Vector3d(woff_[3 * w], woff_[3 * w + 1], woff_[3 * w + 2]);  // in the wall's frame
    if (wall.type == WallType::Plane) {
      const double dist = (p - wall.point_m).dot(wall.normal);
      if (dist < r && dist > -r && nh < kMaxWallContacts) {
        hits[nh++] = {w, {wall.normal.x(), wall.normal.y(), wall.normal.z()}, dist};
      }
      continue;
    }
    // Mesh: closest point per candidate triangle; an edge or vertex point counts only if no
    // triangle sharing that feature is closer (it is then a local distance minimum of the mesh),
    // and coincident points (the same edge or vertex seen from several triangles) count once.
    constexpr int kMaxCand = 64;
    struct Cand { int tri; Eigen::Vector3d q; double d2; bool ok; };
    Cand cand[kMaxCand];
    int nc = 0;
    const TriangleMesh& mesh = wall.mesh;
    auto closest = [&](int tri) {
      const auto& t = mesh.triangles[tri];
      return closest_point_on_triangle(p, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]);
    };
    for (; c < ce && cand_wall_[c] == w; ++c) {
      const int tri = cand_tri_[c];
      const ClosestPoint cp = closest(tri);
      const double d2 = (p - cp.point).squaredNorm();
      if (d2 >= r * r || nc >= kMaxCand) continue;
      bool ok = true;
      const double tol = 1e-12 * r * r;
      const int reg = static_cast<int>(cp.region);
      if (reg >= 1 && reg <= 3) {
        for (int o : mesh.edge_neighbors[tri][reg - 1])
          if ((p - closest(o).point).squaredNorm() < d2 - tol) ok = false;
      } else if (reg >= 4) {
        const int v = mesh.triangles[tri][reg - 4];
        for (int q = mesh.vertex_tri_offsets[v]; q < mesh.vertex_tri_offsets[v + 1] && ok; ++q)
          if (mesh.vertex_tris[q] != tri && (p - closest(mesh.vertex_tris[q]).point).squaredNorm() < d2 - tol) ok = false;
      }
      for (int q = 0; q < nc && ok; ++q)
        if (cand[q].ok && (cand[q].q - cp.point).squaredNorm() <= 1e-18 * r * r) ok = false;
      cand[nc++] = {tri, cp.point, d2, ok};
    }
    for (int q = 0; q < nc; ++q) {
      if (!cand[q].ok) continue;
      const double dist = std::sqrt(cand[q].d2);
      if (dist <= 0.0 || nh >= kMaxWallContacts) continue;  // more than kMaxWallContacts features: the rest are dropped
      const Eigen::Vector3d nn = (p - cand[q].q) / dist;
      hits[nh++] = {w, {nn.x(), nn.y(), nn.z()}, dist};
    }
  }
  if (nh == 0) return 0;
  {
    // Match each contact with the previous step's contact on the same wall and nearest normal.
    bool used[kMaxWallContacts] = {false};
    const int base = slot0;
    const int pc = prev_.count[i];
    double F[3] = {0, 0, 0}, T[3] = {0, 0, 0}, M = 0.0;
    const double om[3] = {st_.wx[i], st_.wy[i], st_.wz[i]};
    for (int q = 0; q < nh; ++q) {
      const Hit& hit = hits[q];
      int best = -1;
      double best_dot = 0.5;
      for (int s = 0; s < pc; ++s) {
        const int ps = base + s;
        if (used[s] || prev_.wall[ps] != hit.wall) continue;
        const double dd = prev_.nx[ps] * hit.n[0] + prev_.ny[ps] * hit.n[1] + prev_.nz[ps] * hit.n[2];
        if (dd > best_dot) { best_dot = dd; best = s; }
      }
      double h[3] = {0, 0, 0};
      if (best >= 0) {
        used[best] = true;
        h[0] = prev_.hx[base + best]; h[1] = prev_.hy[base + best]; h[2] = prev_.hz[base + best];
      }
      const double ov = r - hit.dist;
      // a = particle, b = wall: normal from a to b is -n; contact point at -dist n from the centre.
      const double nab[3] = {-hit.n[0], -hit.n[1], -hit.n[2]};
      ContactKinematics kin = contact_kinematics(r, st_.mass[i], ov, nab, dt_, best < 0);
      // Velocities relative to the wall (a moving wall translates rigidly): v - v_wall - dist (w x n).
      const double* vw = &wvel_[3 * hit.wall];
      const double v_step[3] = {st_.vx[i], st_.vy[i], st_.vz[i]};
      contact_point_velocity(v_step, vw, om, hit.n, -hit.dist, kin.u_step);
      contact_point_velocity(v_end, vw, w_end, hit.n, -hit.dist, kin.u_end);
      const ContactCoefficients& cf = coeff(st_.material[i], sc_.walls[hit.wall].material);
      ContactResult res;
      contact_law_->evaluate(cf, kin, h, res);
      for (int a = 0; a < 3; ++a) F[a] += res.fn * hit.n[a] + res.ft[a];
      double nxf[3];
      cross(hit.n, res.ft.data(), nxf);
      for (int a = 0; a < 3; ++a) T[a] -= hit.dist * nxf[a];
      M += RollingFrictionCDT::magnitude(cf.mu_r, res.fn, hit.dist);
      const int s = base + q;
      cur_.wall[s] = hit.wall;
      cur_.nx[s] = hit.n[0]; cur_.ny[s] = hit.n[1]; cur_.nz[s] = hit.n[2];
      cur_.hx[s] = h[0]; cur_.hy[s] = h[1]; cur_.hz[s] = h[2];
      cur_.overlap[s] = ov;
      cur_.fn[s] = res.fn;
      cur_.ftx[s] = res.ft[0]; cur_.fty[s] = res.ft[1]; cur_.ftz[s] = res.ft[2];
      cur_.energy[s] = res.energy_n;
    }
    st_.fx[i] += F[0]; st_.fy[i] += F[1]; st_.fz[i] += F[2];
    st_.tx[i] += T[0]; st_.ty[i] += T[1]; st_.tz[i] += T[2];
    st_.rx[i] += M;  // magnitude for now; turned into a vector by the caller
  }
  return nh;
}

}  // namespace crushlab::sim
