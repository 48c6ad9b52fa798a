// Simulation: construction (storage order, coefficients, walls, probes), the pair-list rebuild, energies.
#include "engine.hpp"

#include <fmt/format.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "crushlab/core/error.hpp"

namespace crushlab::sim {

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


void State::resize(size_t n) {
  for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz, &rx, &ry, &rz, &radius,
                  &mass, &inv_mass, &inv_inertia})
    v->assign(n, 0.0);
  material.assign(n, 0);
  id.assign(n, 0);
}

void Engine::WallSlots::resize(size_t n) {
  count.assign(n, 0);
  wall.assign(n * kMaxWallContacts, -1);
  for (auto* v : {&nx, &ny, &nz, &hx, &hy, &hz, &overlap, &fn, &ftx, &fty, &ftz, &energy}) v->assign(n * kMaxWallContacts, 0.0);
}

void Engine::init_external_loads() {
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
}

Engine::Engine(const Scenario& s, double dt, int threads)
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
    const double m = sphere_mass_kg(s.materials[sp.material].density_kg_m3, sp.radius_m);
    st_.mass[i] = m;
    st_.inv_mass[i] = sp.fixed ? 0.0 : 1.0 / m;  // a fixed sphere keeps its velocity and spin
    st_.inv_inertia[i] = sp.fixed ? 0.0 : 1.0 / (0.4 * m * sp.radius_m * sp.radius_m);  // solid sphere I = 2/5 m r^2
    rmin = std::min(rmin, sp.radius_m);
    rmax = std::max(rmax, sp.radius_m);
  }
  init_external_loads();
  init_bonds();
  const int law = s.laws.contact->index_of(s.contact_law);
  if (law < 0) throw std::invalid_argument("no contact law " + s.contact_law);
  contact_law_ = &s.laws.contact->at(law);
  vector_loops_ = !s.laws.contact->scalar_kernels();
  coeffs_.resize(static_cast<size_t>(nmat_ * nmat_));
  for (int a = 0; a < nmat_; ++a)
    for (int b = 0; b < nmat_; ++b)
      if (const PairProperties* p = s.pair(a, b)) coeffs_[a * nmat_ + b] = contact_law_->coefficients(s.materials[a], s.materials[b], *p);
  skin_ = s.skin_m > 0.0 ? s.skin_m : 0.4 * rmin;
  mesh_grids_.resize(s.walls.size());
  for (size_t w = 0; w < s.walls.size(); ++w)
    if (s.walls[w].type == WallType::Mesh) {
      mesh_grids_[w] = MeshGrid(s.walls[w].mesh, 2.0 * rmax + skin_);
      has_mesh_ = true;
    }
  woff_.assign(3 * s.walls.size(), 0.0);
  wvel_.assign(3 * s.walls.size(), 0.0);
  wref_.assign(3 * s.walls.size(), 0.0);
  for (const auto& w : s.walls) moving_walls_ = moving_walls_ || w.moving();
  move_walls();
  cand_offsets_.assign(n + 1, 0);  // no mesh: no candidates (a mesh fills them at each rebuild)
  cur_.resize(n);
  vend_.assign(n, EndVelocity{});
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
    rebuild(true, true);
    compute_forces();
  }
  dt_ = dt_run;
  check_initial_overlaps();
  init_probes();
}

// Unbonded sphere pairs and sphere-wall contacts present at t = 0, with an overlap above 1e-9 of the
// smaller radius (round-off of bodies placed just touching). Refused unless the scenario allows them.
void Engine::check_initial_overlaps() {
  InitialOverlaps& rep = initial_overlaps_;
  std::vector<std::uint64_t> bonded;
  bonded.reserve(bonds_.first.size());
  auto key = [](int a, int b) { return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b)); };
  for (size_t k = 0; k < bonds_.first.size(); ++k) bonded.push_back(key(bonds_.first[k], bonds_.second[k]));
  std::sort(bonded.begin(), bonded.end());
  auto consider = [&rep](double overlap, double radius, const std::string& what) {
    if (overlap / radius > rep.max_overlap_rel) {
      rep.max_overlap_rel = overlap / radius;
      rep.max_overlap_m = overlap;
      rep.worst = what;
    }
  };
  for (size_t k = 0; k < pairs_.size(); ++k) {
    if (!pactive_[k]) continue;
    const int a = pairs_.first[k], b = pairs_.second[k];
    const double rmin = std::min(st_.radius[a], st_.radius[b]);
    if (pout_[k].overlap <= 1e-9 * rmin || std::binary_search(bonded.begin(), bonded.end(), key(a, b))) continue;
    ++rep.sphere_pairs;
    consider(pout_[k].overlap, rmin, fmt::format("spheres {} and {}", std::min(st_.id[a], st_.id[b]), std::max(st_.id[a], st_.id[b])));
  }
  const int n = static_cast<int>(st_.size());
  for (int i = 0; i < n; ++i)
    for (int q = 0; q < cur_.count[i]; ++q) {
      const int slot = i * kMaxWallContacts + q;
      if (cur_.overlap[slot] <= 1e-9 * st_.radius[i]) continue;
      ++rep.sphere_walls;
      consider(cur_.overlap[slot], st_.radius[i], fmt::format("sphere {} and wall '{}'", st_.id[i], sc_.walls[cur_.wall[slot]].name));
    }
  if (rep.count() > 0 && !sc_.allow_initial_overlaps)
    throw InputError(sc_.source_file, sc_.initial_overlaps_line, "initial_overlaps",
                     fmt::format("expected no unbonded bodies overlapping at t = 0; {} sphere pair(s) and {} sphere-wall contact(s) "
                                 "overlap, the deepest {} by {:.4g} m ({:.3g} % of the smaller radius): move them apart, or set "
                                 "initial_overlaps: allow to start from that stored energy",
                                 rep.sphere_pairs, rep.sphere_walls, rep.worst, rep.max_overlap_m, 100.0 * rep.max_overlap_rel));
}

void Engine::compute_forces() {
  for (size_t i = 0; i < st_.size(); ++i)  // the t = 0 forces: the velocities as they are
    vend_[i] = {{st_.vx[i], st_.vy[i], st_.vz[i]}, {st_.wx[i], st_.wy[i], st_.wz[i]}};
  pair_forces();
  bond_forces();
#pragma omp barrier
  std::swap(cur_, prev_);
  particle_forces(false);
}

Energies Engine::energies() const {
  Energies e;
  const size_t n = st_.size();
  for (size_t i = 0; i < n; ++i) {
    const double m = st_.mass[i];
    e.kinetic_translational_j += 0.5 * m * (st_.vx[i] * st_.vx[i] + st_.vy[i] * st_.vy[i] + st_.vz[i] * st_.vz[i]);
    e.kinetic_rotational_j += 0.5 * 0.4 * m * st_.radius[i] * st_.radius[i] * (st_.wx[i] * st_.wx[i] + st_.wy[i] * st_.wy[i] + st_.wz[i] * st_.wz[i]);
    e.gravitational_j -= m * (g_.x() * st_.x[i] + g_.y() * st_.y[i] + g_.z() * st_.z[i]);
    for (int s = 0; s < cur_.count[i]; ++s) e.elastic_normal_j += cur_.energy[i * kMaxWallContacts + s];
  }
  for (size_t g = 0; g + 1 < bonds_.group_begin.size(); ++g)
    for (int k = bonds_.group_begin[g]; k < bonds_.group_begin[g + 1]; ++k)
      if (bonds_.intact[k]) {
        const int c = bonds_.cls[k];
        e.bond_strain_j += bonds_.group_law[g]->energy(sc_.bond_classes[c], bonds_.geometry_of(k), bonds_.state[k],
                                                       bonds_.history.data() + static_cast<size_t>(k) * bonds_.history_stride);
      }
  for (size_t k = 0; k < pairs_.size(); ++k) {
    if (!pactive_[k]) continue;
    const int i = pairs_.first[k], j = pairs_.second[k];
    const double r_eff = st_.radius[i] * st_.radius[j] / (st_.radius[i] + st_.radius[j]), d = pout_[k].overlap;
    e.elastic_normal_j += contact_law_->energy(coeff(st_.material[i], st_.material[j]), r_eff, d);
  }
  return e;
}

void Engine::move_walls() {
  if (!moving_walls_) return;
  wall_shift_ = 0.0;
  for (size_t w = 0; w < sc_.walls.size(); ++w) {
    const Eigen::Vector3d o = sc_.walls[w].offset_at(t_), v = sc_.walls[w].velocity_at(t_);
    double d2 = 0.0;
    for (int a = 0; a < 3; ++a) {
      woff_[3 * w + a] = o[a];
      wvel_[3 * w + a] = v[a];
      d2 += (o[a] - wref_[3 * w + a]) * (o[a] - wref_[3 * w + a]);
    }
    wall_shift_ = std::max(wall_shift_, std::sqrt(d2));
  }
}

Eigen::Vector3d Engine::wall_force_n(int w) const {
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  const size_t n = st_.size();
  for (size_t i = 0; i < n; ++i)
    for (int q = 0; q < cur_.count[i]; ++q) {
      const size_t s = i * kMaxWallContacts + q;
      if (cur_.wall[s] != w) continue;
      f -= Eigen::Vector3d(cur_.fn[s] * cur_.nx[s] + cur_.ftx[s], cur_.fn[s] * cur_.ny[s] + cur_.fty[s], cur_.fn[s] * cur_.nz[s] + cur_.ftz[s]);
    }
  return f;
}

long Engine::active_contacts() const {
  long c = 0;
  for (auto a : pactive_) c += a;
  for (auto k : cur_.count) c += k;
  return c;
}

}  // namespace crushlab::sim
