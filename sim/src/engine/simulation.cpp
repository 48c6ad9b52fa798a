#include "crushlab/sim/engine/simulation.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "crushlab/sim/contact/rolling_friction_cdt.hpp"

namespace crushlab::sim {

namespace {

inline void cross(const double a[3], const double b[3], double out[3]) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}
}  // namespace

std::vector<int> morton_order(const std::vector<SphereSpec>& spheres) {
  const size_t n = spheres.size();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  double rmax = 0.0;
  for (const auto& sp : spheres) {
    lo = lo.cwiseMin(sp.position_m);
    hi = hi.cwiseMax(sp.position_m);
    rmax = std::max(rmax, sp.radius_m);
  }
  const double cell = std::max(2.0 * rmax, (hi - lo).maxCoeff() / 2.0e6);  // 21 bits per axis
  auto spread = [](std::uint64_t v) {  // interleave the low 21 bits with two zero bits each
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffULL;
    v = (v | v << 16) & 0x1f0000ff0000ffULL;
    v = (v | v << 8) & 0x100f00f00f00f00fULL;
    v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
    v = (v | v << 2) & 0x1249249249249249ULL;
    return v;
  };
  std::vector<std::pair<std::uint64_t, int>> keys(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d c = (spheres[i].position_m - lo) / cell;
    keys[i] = {spread(static_cast<std::uint64_t>(c.x())) | spread(static_cast<std::uint64_t>(c.y())) << 1 |
                   spread(static_cast<std::uint64_t>(c.z())) << 2,
               static_cast<int>(i)};
  }
  std::sort(keys.begin(), keys.end());
  std::vector<int> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = keys[i].second;
  return order;
}

void Simulation::init_bonds_and_loads() {
  const Scenario& s = sc_;
  const size_t n = s.spheres.size();
  ext_x_.assign(n, 0.0); ext_y_.assign(n, 0.0); ext_z_.assign(n, 0.0); ext_ramp_.assign(n, 0.0);
  for (size_t o = 0; o < n; ++o) {
    const SphereSpec& sp = s.spheres[o];
    if (sp.force_n.squaredNorm() == 0.0) continue;
    const int i = slot_of_[o];
    ext_x_[i] = sp.force_n.x(); ext_y_[i] = sp.force_n.y(); ext_z_[i] = sp.force_n.z();
    ext_ramp_[i] = sp.force_ramp_s;
    has_external_ = true;
  }
  for (const auto& c : s.bond_classes) {
    barea_.push_back(ParallelBond::area(c));
    bpolar_.push_back(ParallelBond::polar(c));
  }
  // Bonds in storage order: (first slot, second slot) ascending.
  const size_t nb = s.bonds.size();
  std::vector<std::pair<std::pair<int, int>, int>> keyed(nb);
  for (size_t b = 0; b < nb; ++b) {
    int a = slot_of_[s.bonds[b].a], c = slot_of_[s.bonds[b].b];
    if (a > c) std::swap(a, c);
    keyed[b] = {{a, c}, static_cast<int>(b)};
  }
  std::sort(keyed.begin(), keyed.end());
  bi_.resize(nb); bj_.resize(nb); bcls_.resize(nb); bond_slot_.resize(nb); bond_scn_.resize(nb);
  for (size_t k = 0; k < nb; ++k) {
    bi_[k] = keyed[k].first.first;
    bj_[k] = keyed[k].first.second;
    bond_scn_[k] = keyed[k].second;
    bond_slot_[keyed[k].second] = static_cast<int>(k);
    bcls_[k] = s.bonds[keyed[k].second].bond_class;
  }
  bintact_.assign(nb, 1);
  bstate_.assign(nb, ParallelBondState{});
  bout_.assign(nb, BondOut{});
  for (auto* v : {&bbreak_t_, &bbreak_x_,
                  &bbreak_y_, &bbreak_z_, &bbreak_sigma_, &bbreak_tau_})
    v->assign(nb, 0.0);
  bbreak_mode_.assign(nb, 0);
  binc_offsets_.assign(n + 1, 0);
  for (size_t k = 0; k < nb; ++k) {
    ++binc_offsets_[bi_[k] + 1];
    ++binc_offsets_[bj_[k] + 1];
  }
  for (size_t i = 0; i < n; ++i) binc_offsets_[i + 1] += binc_offsets_[i];
  binc_.resize(2 * nb);
  std::vector<int> fill(binc_offsets_.begin(), binc_offsets_.end() - 1);
  for (size_t k = 0; k < nb; ++k) {
    binc_[fill[bi_[k]]++] = static_cast<int>(2 * k);
    binc_[fill[bj_[k]]++] = static_cast<int>(2 * k + 1);
  }
}

long Simulation::bonds_broken() const {
  long c = 0;
  for (auto v : bintact_) c += v == 0;
  return c;
}

std::vector<BondBreak> Simulation::bond_breaks() const {
  std::vector<BondBreak> out;
  for (size_t k = 0; k < bintact_.size(); ++k) {
    if (bintact_[k]) continue;
    BondBreak b;
    b.t_s = bbreak_t_[k];
    b.bond = bond_scn_[k];
    b.mode = static_cast<BondBreakMode>(bbreak_mode_[k]);
    b.x_m[0] = bbreak_x_[k]; b.x_m[1] = bbreak_y_[k]; b.x_m[2] = bbreak_z_[k];
    b.sigma_pa = bbreak_sigma_[k];
    b.tau_pa = bbreak_tau_[k];
    out.push_back(b);
  }
  std::sort(out.begin(), out.end(), [](const BondBreak& a, const BondBreak& b) {
    return a.t_s != b.t_s ? a.t_s < b.t_s : a.bond < b.bond;
  });
  return out;
}

void Simulation::bond_forces() {
  const int nb = static_cast<int>(bi_.size());
  if (nb == 0) {
#pragma omp barrier
    return;
  }
  const double* x = st_.x.data(); const double* y = st_.y.data(); const double* z = st_.z.data();
  const double* vx = st_.vx.data(); const double* vy = st_.vy.data(); const double* vz = st_.vz.data();
  const double* wx = st_.wx.data(); const double* wy = st_.wy.data(); const double* wz = st_.wz.data();
  const double* r = st_.radius.data();
  const bool rate_on = sc_.effects.rate_strength.on;
#pragma omp for schedule(static)
  for (int k = 0; k < nb; ++k) {
    if (!bintact_[k]) continue;
    const int i = bi_[k], j = bj_[k];
    const double dx = x[j] - x[i], dy = y[j] - y[i], dz = z[j] - z[i];
    const double d = std::sqrt(dx * dx + dy * dy + dz * dz), inv = 1.0 / d;
    const double n[3] = {dx * inv, dy * inv, dz * inv};
    const double ov = r[i] + r[j] - d;  // negative across a gap
    const double arm_i = r[i] - 0.5 * ov, arm_j = r[j] - 0.5 * ov;
    const double sx = arm_i * wx[i] + arm_j * wx[j], sy = arm_i * wy[i] + arm_j * wy[j], sz = arm_i * wz[i] + arm_j * wz[j];
    const double u[3] = {vx[i] - vx[j] + (sy * n[2] - sz * n[1]), vy[i] - vy[j] + (sz * n[0] - sx * n[2]),
                         vz[i] - vz[j] + (sx * n[1] - sy * n[0])};
    const double w_rel[3] = {wx[i] - wx[j], wy[i] - wy[j], wz[i] - wz[j]};
    const double w_mean[3] = {0.5 * (wx[i] + wx[j]), 0.5 * (wy[i] + wy[j]), 0.5 * (wz[i] + wz[j])};
    const int c = bcls_[k];
    ParallelBondState& st = bstate_[k];
    double sigma = 0.0, tau = 0.0;
    const double dif = rate_on ? rate_strength_factor(sc_.effects.rate_strength, (u[0] * n[0] + u[1] * n[1] + u[2] * n[2]) / (r[i] + r[j])) : 1.0;
    const BondBreakMode mode =
        ParallelBond::update(sc_.bond_classes[c], barea_[c], bpolar_[c], n, u, w_rel, w_mean, dt_, st, sigma, tau, dif);
    if (mode != BondBreakMode::None) {
      bintact_[k] = 0;
      bbreak_t_[k] = t_;
      bbreak_mode_[k] = static_cast<int>(mode);
      bbreak_x_[k] = x[i] + arm_i * n[0]; bbreak_y_[k] = y[i] + arm_i * n[1]; bbreak_z_[k] = z[i] + arm_i * n[2];
      bbreak_sigma_[k] = sigma;
      bbreak_tau_[k] = tau;
      continue;
    }
    BondOut& o = bout_[k];  // one record per bond: the gather reads it as one block
    for (int a = 0; a < 3; ++a) {
      o.f[a] = -st.fn * n[a] + st.ft[a];
      o.m[a] = st.mn * n[a] + st.mt[a];
    }
    o.t[0] = n[1] * st.ft[2] - n[2] * st.ft[1];
    o.t[1] = n[2] * st.ft[0] - n[0] * st.ft[2];
    o.t[2] = n[0] * st.ft[1] - n[1] * st.ft[0];
    o.overlap = ov;
  }
}

void State::resize(size_t n) {
  for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz, &rx, &ry, &rz, &radius,
                  &mass, &inv_mass, &inv_inertia})
    v->assign(n, 0.0);
  material.assign(n, 0);
  id.assign(n, 0);
}

void Simulation::WallSlots::resize(size_t n) {
  count.assign(n, 0);
  wall.assign(n * kMaxWallContacts, -1);
  for (auto* v : {&nx, &ny, &nz, &hx, &hy, &hz, &overlap, &fn, &ft, &vt, &energy}) v->assign(n * kMaxWallContacts, 0.0);
}

Simulation::Simulation(const Scenario& s, double dt, int threads)
    : sc_(s), dt_(dt), threads_(std::max(1, threads)), nmat_(static_cast<int>(s.materials.size())), g_(s.gravity_m_s2) {
  const size_t n = s.spheres.size();
  st_.resize(n);
  wall_work_.assign(n, 0.0);
  wall_energy_prev_.assign(n, 0.0);
  // Particles are stored in spatial (Morton) order so that neighbours have nearby indices: each
  // thread's block of particles then touches mostly its own pair data. st_.id maps back.
  const std::vector<int> order = morton_order(s.spheres);
  slot_of_.assign(n, 0);
  double rmin = std::numeric_limits<double>::infinity(), rmax = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const SphereSpec& sp = s.spheres[order[i]];
    st_.id[i] = order[i];
    slot_of_[order[i]] = static_cast<int>(i);
    st_.x[i] = sp.position_m.x(); st_.y[i] = sp.position_m.y(); st_.z[i] = sp.position_m.z();
    st_.vx[i] = sp.velocity_m_s.x(); st_.vy[i] = sp.velocity_m_s.y(); st_.vz[i] = sp.velocity_m_s.z();
    st_.wx[i] = sp.angular_velocity_rad_s.x(); st_.wy[i] = sp.angular_velocity_rad_s.y(); st_.wz[i] = sp.angular_velocity_rad_s.z();
    st_.radius[i] = sp.radius_m;
    st_.material[i] = sp.material;
    const double m = s.materials[sp.material].density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * std::pow(sp.radius_m, 3);
    st_.mass[i] = m;
    st_.inv_mass[i] = sp.fixed ? 0.0 : 1.0 / m;  // a fixed sphere keeps its velocity and spin
    st_.inv_inertia[i] = sp.fixed ? 0.0 : 1.0 / (0.4 * m * sp.radius_m * sp.radius_m);  // solid sphere I = 2/5 m r^2
    rmin = std::min(rmin, sp.radius_m);
    rmax = std::max(rmax, sp.radius_m);
  }
  init_bonds_and_loads();
  coeffs_.resize(static_cast<size_t>(nmat_ * nmat_));
  for (int a = 0; a < nmat_; ++a)
    for (int b = 0; b < nmat_; ++b)
      if (const PairProperties* p = s.pair(a, b)) coeffs_[a * nmat_ + b] = HertzMindlin::coefficients(s.materials[a], s.materials[b], *p);
  skin_ = s.skin_m > 0.0 ? s.skin_m : 0.4 * rmin;
  mesh_grids_.resize(s.walls.size());
  for (size_t w = 0; w < s.walls.size(); ++w)
    if (s.walls[w].type == WallType::Mesh) {
      mesh_grids_[w] = MeshGrid(s.walls[w].mesh, 2.0 * rmax + skin_);
      has_mesh_ = true;
    }
  thread_max_.assign(kPad, 0.0);
  cur_.resize(n);
  prev_.resize(n);
  for (const auto& p : s.probes) {
    ProbeRecord r;
    r.spec = p;
    r.a = slot_of_[p.sphere];
    r.b = p.other_sphere >= 0 ? slot_of_[p.other_sphere] : -1;
    probes_.push_back(r);
  }
  // Orphaned work-sharing inside rebuild() binds to the innermost parallel region: give it its own
  // (a team of one), so a Simulation can be built inside a caller's parallel region (campaigns).
  // The t = 0 forces add no tangential or bond increment: the first step does (dt = 0 here).
  const double dt_run = dt_;
  dt_ = 0.0;
#pragma omp parallel num_threads(1)
  {
    rebuild();
    compute_forces();
  }
  dt_ = dt_run;
  for (auto& p : probes_) p.prev_overlap = probe_overlap(p);
}

// Called by every thread of the team (or outside a parallel region).
void Simulation::rebuild() {
  const int n = static_cast<int>(st_.size());
  builder_.build(st_.x.data(), st_.y.data(), st_.z.data(), st_.radius.data(), n, skin_, fresh_);
#pragma omp single
  {
    nhx_.assign(fresh_.size(), 0.0); nhy_.assign(fresh_.size(), 0.0); nhz_.assign(fresh_.size(), 0.0);
    nact_.assign(fresh_.size(), 0);
  }
  // Carry the tangential history of pairs present in both lists (rows are sorted by partner).
  if (!pairs_.row_offsets.empty()) {
#pragma omp for schedule(static)
    for (int i = 0; i < n; ++i) {
      int a = pairs_.row_offsets[i];
      const int ae = pairs_.row_offsets[i + 1];
      for (int b = fresh_.row_offsets[i]; b < fresh_.row_offsets[i + 1]; ++b) {
        while (a < ae && pairs_.second[a] < fresh_.second[b]) ++a;
        if (a < ae && pairs_.second[a] == fresh_.second[b]) {
          nhx_[b] = hx_[a]; nhy_[b] = hy_[a]; nhz_[b] = hz_[a];
          nact_[b] = pactive_[a];
        }
      }
    }
  }
#pragma omp single
  {
    std::swap(pairs_, fresh_);
    std::swap(hx_, nhx_); std::swap(hy_, nhy_); std::swap(hz_, nhz_);
    std::swap(pactive_, nact_);
    const size_t np = pairs_.size();
    pout_.resize(np);
    cand_wall_blocks_.resize(static_cast<size_t>(omp_get_num_threads()));
    cand_tri_blocks_.resize(static_cast<size_t>(omp_get_num_threads()));
    cand_count_.assign(n, 0);
  }
  if (has_mesh_) {
    // Mesh candidates: triangles within r + skin, per particle, in (wall, triangle) order; thread t
    // takes the t-th block of particles and blocks are joined in order.
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    const int i0 = static_cast<int>(static_cast<long>(n) * t / nt), i1 = static_cast<int>(static_cast<long>(n) * (t + 1) / nt);
    std::vector<int>& bw = cand_wall_blocks_[t];
    std::vector<int>& bt = cand_tri_blocks_[t];
    bw.clear();
    bt.clear();
    std::vector<int> tris;
    for (int i = i0; i < i1; ++i) {
      const Eigen::Vector3d p(st_.x[i], st_.y[i], st_.z[i]);
      for (size_t w = 0; w < sc_.walls.size(); ++w) {
        if (sc_.walls[w].type != WallType::Mesh) continue;
        tris.clear();
        mesh_grids_[w].query(sc_.walls[w].mesh, p, st_.radius[i] + skin_, tris);
        for (int tri : tris) {
          bw.push_back(static_cast<int>(w));
          bt.push_back(tri);
        }
        cand_count_[i] += static_cast<int>(tris.size());
      }
    }
  }
#pragma omp barrier
#pragma omp single
  {
    cand_offsets_.assign(n + 1, 0);
    for (int i = 0; i < n; ++i) cand_offsets_[i + 1] = cand_offsets_[i] + cand_count_[i];
    cand_wall_.clear();
    cand_tri_.clear();
    if (has_mesh_)
      for (size_t t = 0; t < cand_wall_blocks_.size(); ++t) {
        cand_wall_.insert(cand_wall_.end(), cand_wall_blocks_[t].begin(), cand_wall_blocks_[t].end());
        cand_tri_.insert(cand_tri_.end(), cand_tri_blocks_[t].begin(), cand_tri_blocks_[t].end());
      }
    ref_x_ = st_.x; ref_y_ = st_.y; ref_z_ = st_.z;
    ++rebuilds_;
  }
}

void Simulation::compute_forces() {
  pair_forces();
  bond_forces();
  std::swap(cur_, prev_);
  particle_forces(false);
}

void Simulation::pair_forces() {
  const int np = static_cast<int>(pairs_.size());
  const double* x = st_.x.data(); const double* y = st_.y.data(); const double* z = st_.z.data();
  const double* vx = st_.vx.data(); const double* vy = st_.vy.data(); const double* vz = st_.vz.data();
  const double* wx = st_.wx.data(); const double* wy = st_.wy.data(); const double* wz = st_.wz.data();
  const double* r = st_.radius.data(); const double* m = st_.mass.data(); const double* im = st_.inv_mass.data();
  const int* mat = st_.material.data();
  const int* fi = pairs_.first.data(); const int* se = pairs_.second.data();
#pragma omp for schedule(static) nowait  // the bond loop's barrier (or the one below) closes it
  for (int k = 0; k < np; ++k) {
    const int i = fi[k], j = se[k];
    const double dx = x[j] - x[i], dy = y[j] - y[i], dz = z[j] - z[i];
    const double d2 = dx * dx + dy * dy + dz * dz;
    const double rs = r[i] + r[j];
    if (d2 >= rs * rs) {
      if (pactive_[k]) {  // contact just ended: forget its history
        pactive_[k] = 0;
        hx_[k] = hy_[k] = hz_[k] = 0.0;
      }
      continue;
    }
    const double d = std::sqrt(d2), inv = 1.0 / d;
    const double n[3] = {dx * inv, dy * inv, dz * inv};
    const double ov = rs - d;
    const double arm_i = r[i] - 0.5 * ov, arm_j = r[j] - 0.5 * ov;
    // Velocity of i's contact point relative to j's: v_i - v_j + (arm_i w_i + arm_j w_j) x n.
    const double sx = arm_i * wx[i] + arm_j * wx[j], sy = arm_i * wy[i] + arm_j * wy[j], sz = arm_i * wz[i] + arm_j * wz[j];
    const double u[3] = {vx[i] - vx[j] + (sy * n[2] - sz * n[1]), vy[i] - vy[j] + (sz * n[0] - sx * n[2]),
                         vz[i] - vz[j] + (sx * n[1] - sy * n[0])};
    const double inv_sum = im[i] + im[j];
    const double r_eff = r[i] * r[j] / rs, m_eff = inv_sum > 0.0 ? 1.0 / inv_sum : m[i];
    const HertzMindlinCoefficients& c = coeff(mat[i], mat[j]);
    double h[3] = {hx_[k], hy_[k], hz_[k]};
    HertzMindlinResult res;
    HertzMindlin::evaluate(c, r_eff, m_eff, ov, n, u, dt_, h, res);
    hx_[k] = h[0]; hy_[k] = h[1]; hz_[k] = h[2];
    PairOut& o = pout_[k];  // one 64-byte record per pair: the gather reads one cache line
    for (int a = 0; a < 3; ++a) o.f[a] = -res.fn * n[a] + res.ft[a];
    double nxf[3];
    cross(n, res.ft.data(), nxf);
    // Torques: arm_i n x F_t on i, arm_j n x F_t on j (arms from the overlap in the gather).
    o.t[0] = nxf[0]; o.t[1] = nxf[1]; o.t[2] = nxf[2];
    o.overlap = ov;
    o.fn = res.fn;
    o.roll = RollingFrictionCDT::magnitude(c.mu_r, res.fn, 1.0);
    pactive_[k] = 1;
  }
}

// Contacts of particle i with all walls: fills cur_ slots, returns the count, adds to F, T, M.
int Simulation::wall_contacts(int i, int slot0) {
  struct Hit { int wall; double n[3]; double dist; };
  Hit hits[kMaxWallContacts];
  int nh = 0;
  const Eigen::Vector3d p(st_.x[i], st_.y[i], st_.z[i]);
  const double r = st_.radius[i];
  int c = cand_offsets_[i];
  const int ce = cand_offsets_[i + 1];
  for (int w = 0; w < static_cast<int>(sc_.walls.size()); ++w) {
    const WallSpec& wall = sc_.walls[w];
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
    const double v[3] = {st_.vx[i], st_.vy[i], st_.vz[i]}, om[3] = {st_.wx[i], st_.wy[i], st_.wz[i]};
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
      double wxn[3];
      cross(om, hit.n, wxn);
      const double u[3] = {v[0] - hit.dist * wxn[0], v[1] - hit.dist * wxn[1], v[2] - hit.dist * wxn[2]};
      const HertzMindlinCoefficients& cf = coeff(st_.material[i], sc_.walls[hit.wall].material);
      HertzMindlinResult res;
      HertzMindlin::evaluate(cf, r, st_.mass[i], ov, nab, u, dt_, h, res);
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
      cur_.ft[s] = std::sqrt(res.ft[0] * res.ft[0] + res.ft[1] * res.ft[1] + res.ft[2] * res.ft[2]);
      cur_.energy[s] = res.energy_n;
    }
    st_.fx[i] += F[0]; st_.fy[i] += F[1]; st_.fz[i] += F[2];
    st_.tx[i] += T[0]; st_.ty[i] += T[1]; st_.tz[i] += T[2];
    st_.rx[i] += M;  // magnitude for now; turned into a vector by the caller
  }
  return nh;
}

void Simulation::particle_forces(bool then_kick) {
  const int n = static_cast<int>(st_.size());
  const bool walls = !sc_.walls.empty();
#pragma omp for schedule(static)
  for (int i = 0; i < n; ++i) {
    double F[3] = {0, 0, 0}, T[3] = {0, 0, 0}, M = 0.0;
    const double ri = st_.radius[i];
    for (int q = pairs_.inc_offsets[i]; q < pairs_.inc_offsets[i + 1]; ++q) {
      const int e = pairs_.inc[q], k = e >> 1;
      if (!pactive_[k]) continue;
      const double sign = (e & 1) == 0 ? 1.0 : -1.0;  // force on first, reaction on second
      const PairOut& o = pout_[k];
      F[0] += sign * o.f[0]; F[1] += sign * o.f[1]; F[2] += sign * o.f[2];
      const double arm = ri - 0.5 * o.overlap;
      T[0] += arm * o.t[0]; T[1] += arm * o.t[1]; T[2] += arm * o.t[2];
      M += o.roll * arm;  // RollingFrictionCDT: mu_r F_n per unit arm, from pair_forces
    }
    for (int q = binc_offsets_[i]; q < binc_offsets_[i + 1]; ++q) {
      const int e = binc_[q], k = e >> 1;
      if (!bintact_[k]) continue;
      const double sign = (e & 1) == 0 ? 1.0 : -1.0;
      const BondOut& o = bout_[k];
      F[0] += sign * o.f[0]; F[1] += sign * o.f[1]; F[2] += sign * o.f[2];
      const double arm = ri - 0.5 * o.overlap;
      T[0] += arm * o.t[0] + sign * o.m[0];
      T[1] += arm * o.t[1] + sign * o.m[1];
      T[2] += arm * o.t[2] + sign * o.m[2];
    }
    if (has_external_) {
      const double ramp = ext_ramp_[i] > 0.0 ? std::min(t_ / ext_ramp_[i], 1.0) : 1.0;
      F[0] += ramp * ext_x_[i]; F[1] += ramp * ext_y_[i]; F[2] += ramp * ext_z_[i];
    }
    const double m = st_.mass[i];
    st_.fx[i] = F[0] + m * g_.x(); st_.fy[i] = F[1] + m * g_.y(); st_.fz[i] = F[2] + m * g_.z();
    st_.tx[i] = T[0]; st_.ty[i] = T[1]; st_.tz[i] = T[2];
    st_.rx[i] = M;
    cur_.count[i] = walls ? wall_contacts(i, i * kMaxWallContacts) : 0;
    if (walls) {  // loading energy: the increases of the wall contacts' strain energy
      double e = 0.0;
      for (int q = 0; q < cur_.count[i]; ++q) e += cur_.energy[i * kMaxWallContacts + q];
      if (e > wall_energy_prev_[i]) wall_work_[i] += e - wall_energy_prev_[i];
      wall_energy_prev_[i] = e;
    }
    // Rolling torque: -M omega_hat (Ai et al. 2011, model A).
    M = st_.rx[i];
    const double wn = std::sqrt(st_.wx[i] * st_.wx[i] + st_.wy[i] * st_.wy[i] + st_.wz[i] * st_.wz[i]);
    const double s = wn > 0.0 ? -M / wn : 0.0;
    st_.rx[i] = s * st_.wx[i]; st_.ry[i] = s * st_.wy[i]; st_.rz[i] = s * st_.wz[i];
    if (then_kick) kick_particle(i, 0.5 * dt_);  // second half kick needs only this particle's force
  }
}

// Velocity-Verlet half kick of particle i, translation and rotation.
inline void Simulation::kick_particle(int i, double half_dt) {
  const double im = st_.inv_mass[i] * half_dt, ii = st_.inv_inertia[i] * half_dt;
  st_.vx[i] += st_.fx[i] * im; st_.vy[i] += st_.fy[i] * im; st_.vz[i] += st_.fz[i] * im;
  double w[3] = {st_.wx[i] + st_.tx[i] * ii, st_.wy[i] + st_.ty[i] * ii, st_.wz[i] + st_.tz[i] * ii};
  // Rolling friction may slow the spin down to zero within a step, never reverse it.
  const double d[3] = {st_.rx[i] * ii, st_.ry[i] * ii, st_.rz[i] * ii};
  const double dn = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (dn > 0.0) {
    const double avail = -(w[0] * d[0] + w[1] * d[1] + w[2] * d[2]) / dn;  // spin component that d opposes
    const double s = dn > avail ? std::max(avail, 0.0) / dn : 1.0;
    for (int a = 0; a < 3; ++a) w[a] += s * d[a];
  }
  st_.wx[i] = w[0]; st_.wy[i] = w[1]; st_.wz[i] = w[2];
}

// First half kick and drift; each thread records its largest displacement since the last rebuild.
void Simulation::kick_drift() {
  const int n = static_cast<int>(st_.size());
  const double half = 0.5 * dt_;
  double maxd2 = 0.0;
#pragma omp for schedule(static) nowait
  for (int i = 0; i < n; ++i) {
    kick_particle(i, half);
    st_.x[i] += st_.vx[i] * dt_; st_.y[i] += st_.vy[i] * dt_; st_.z[i] += st_.vz[i] * dt_;
    const double dx = st_.x[i] - ref_x_[i], dy = st_.y[i] - ref_y_[i], dz = st_.z[i] - ref_z_[i];
    maxd2 = std::max(maxd2, dx * dx + dy * dy + dz * dz);
  }
  thread_max_[static_cast<size_t>(omp_get_thread_num()) * kPad] = maxd2;
}

// One step, executed by every thread of the team: three barriers (single, pair loop, particle loop).
void Simulation::step_in_team() {
  kick_drift();
#pragma omp single
  {
    t_ += dt_;
    ++steps_;
    std::swap(cur_, prev_);  // wall contacts of the last step become the history source
  }
  double maxd2 = 0.0;
  for (size_t t = 0; t < thread_max_.size(); t += kPad) maxd2 = std::max(maxd2, thread_max_[t]);
  if (maxd2 > 0.25 * skin_ * skin_) rebuild();  // the same decision on every thread
  pair_forces();
  bond_forces();
  particle_forces(true);
  if (!probes_.empty()) {
#pragma omp single
    update_probes();
  }
}

void Simulation::run_steps(long n) {
  // Small systems run on one thread: the result is the same, the barriers are not worth it.
  const int team = st_.size() > static_cast<size_t>(kSerialBelow) ? threads_ : 1;
  thread_max_.assign(static_cast<size_t>(team) * kPad, 0.0);
  // Always a region of our own (also for one thread): orphaned work-sharing must not bind to a caller's team.
#pragma omp parallel num_threads(team)
  for (long k = 0; k < n; ++k) step_in_team();
}

Energies Simulation::energies() const {
  Energies e;
  const size_t n = st_.size();
  for (size_t i = 0; i < n; ++i) {
    const double m = st_.mass[i];
    e.kinetic_translational_j += 0.5 * m * (st_.vx[i] * st_.vx[i] + st_.vy[i] * st_.vy[i] + st_.vz[i] * st_.vz[i]);
    e.kinetic_rotational_j += 0.5 * 0.4 * m * st_.radius[i] * st_.radius[i] * (st_.wx[i] * st_.wx[i] + st_.wy[i] * st_.wy[i] + st_.wz[i] * st_.wz[i]);
    e.gravitational_j -= m * (g_.x() * st_.x[i] + g_.y() * st_.y[i] + g_.z() * st_.z[i]);
    for (int s = 0; s < cur_.count[i]; ++s) e.elastic_normal_j += cur_.energy[i * kMaxWallContacts + s];
  }
  for (size_t k = 0; k < bi_.size(); ++k)
    if (bintact_[k]) {
      const int c = bcls_[k];
      e.bond_strain_j += ParallelBond::energy(sc_.bond_classes[c], barea_[c], bpolar_[c], bstate_[k]);
    }
  for (size_t k = 0; k < pairs_.size(); ++k) {
    if (!pactive_[k]) continue;
    const int i = pairs_.first[k], j = pairs_.second[k];
    const double r_eff = st_.radius[i] * st_.radius[j] / (st_.radius[i] + st_.radius[j]), d = pout_[k].overlap;
    e.elastic_normal_j += 8.0 / 15.0 * coeff(st_.material[i], st_.material[j]).e_star_pa * std::sqrt(r_eff) * d * d * std::sqrt(d);
  }
  return e;
}

long Simulation::active_contacts() const {
  long c = 0;
  for (auto a : pactive_) c += a;
  for (auto k : cur_.count) c += k;
  return c;
}

double Simulation::probe_overlap(const ProbeRecord& p) const {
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

void Simulation::update_probes() {
  for (auto& p : probes_) {
    const int a = p.a;
    ProbeSample smp{};
    smp.t_s = t_;
    smp.v[0] = st_.vx[a]; smp.v[1] = st_.vy[a]; smp.v[2] = st_.vz[a];
    smp.w[0] = st_.wx[a]; smp.w[1] = st_.wy[a]; smp.w[2] = st_.wz[a];
    double n[3] = {0, 0, 0};  // towards the probed sphere
    double arm_a = 0.0, arm_b = 0.0;
    double vb[3] = {0, 0, 0}, wb[3] = {0, 0, 0};
    bool contact = false;
    if (p.b >= 0) {
      const int b = p.b;
      const int k = pairs_.find(a, b);
      contact = k >= 0 && pactive_[k];
      if (contact) {
        const PairOut& o = pout_[k];
        smp.overlap_m = o.overlap;
        smp.normal_force_n = o.fn;
        smp.tangential_force_n = std::sqrt(o.t[0] * o.t[0] + o.t[1] * o.t[1] + o.t[2] * o.t[2]);  // |n x F_t|
        smp.contact_points = 1;
        const double dx = st_.x[a] - st_.x[b], dy = st_.y[a] - st_.y[b], dz = st_.z[a] - st_.z[b];
        const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
        n[0] = dx / d; n[1] = dy / d; n[2] = dz / d;
        arm_a = st_.radius[a] - 0.5 * smp.overlap_m;
        arm_b = st_.radius[b] - 0.5 * smp.overlap_m;
        vb[0] = st_.vx[b]; vb[1] = st_.vy[b]; vb[2] = st_.vz[b];
        wb[0] = st_.wx[b]; wb[1] = st_.wy[b]; wb[2] = st_.wz[b];
      }
    } else {
      const int base = a * kMaxWallContacts;
      for (int s = 0; s < cur_.count[a]; ++s) {
        if (cur_.wall[base + s] != p.spec.wall) continue;
        contact = true;
        ++smp.contact_points;
        if (cur_.overlap[base + s] > smp.overlap_m) {
          smp.overlap_m = cur_.overlap[base + s];
          n[0] = cur_.nx[base + s]; n[1] = cur_.ny[base + s]; n[2] = cur_.nz[base + s];
        }
        smp.normal_force_n += cur_.fn[base + s];
        smp.tangential_force_n += cur_.ft[base + s];
      }
      arm_a = st_.radius[a] - smp.overlap_m;
    }
    const double overlap = contact ? smp.overlap_m : probe_overlap(p);
    if (contact) {
      // Relative velocity of the probed sphere's contact point: u = v_a - v_b - (arm_a w_a + arm_b w_b) x n.
      const double s[3] = {arm_a * smp.w[0] + arm_b * wb[0], arm_a * smp.w[1] + arm_b * wb[1], arm_a * smp.w[2] + arm_b * wb[2]};
      double sxn[3];
      cross(s, n, sxn);
      double u[3];
      for (int q = 0; q < 3; ++q) u[q] = smp.v[q] - vb[q] - sxn[q];
      const double un = u[0] * n[0] + u[1] * n[1] + u[2] * n[2];
      smp.normal_velocity_m_s = un;
      const double ut[3] = {u[0] - un * n[0], u[1] - un * n[1], u[2] - un * n[2]};
      smp.tangential_velocity_m_s = std::sqrt(ut[0] * ut[0] + ut[1] * ut[1] + ut[2] * ut[2]);
      ProbeSummary& sm = p.summary;
      if (!p.in_contact) {
        ++sm.contacts;
        if (sm.contacts == 1) {
          const double f = p.prev_overlap < 0.0 ? -p.prev_overlap / (overlap - p.prev_overlap) : 0.0;
          sm.contact_start_s = p.prev_t + f * (t_ - p.prev_t);
        }
      }
      if (sm.contacts == 1) {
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
