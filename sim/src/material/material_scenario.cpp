// The scenario of a material test (material_test.hpp): the specimen (a packed or lattice cylinder or
// disc, or the scenario's cohesive particle), its bonds by the particle's rule, two moving platens.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "crushlab/core/error.hpp"
#include "crushlab/core/random.hpp"
#include "crushlab/sim/engine/neighbor_list.hpp"
#include "crushlab/sim/material/material_test.hpp"
#include "crushlab/sim/particle/pack_cache.hpp"

namespace crushlab::sim {

namespace {

// Centres and radii of the specimen, axis z; returns container volume / sub-sphere volume.
double specimen_spheres(const MaterialTestSpec& t, std::vector<Eigen::Vector3d>& x, std::vector<double>& r, PackCache* packs) {
  const CohesiveParticleSpec& ps = t.material.particle.spec;
  const double R = 0.5 * t.diameter_m, H = 0.5 * t.length_m;
  const PackContainer box{PackShape::Cylinder, R, H};
  if (t.cubic) {  // simple-cubic lattice of the first radius, columns along z
    const double r0 = ps.sub_radii_m[0], d = 2.0 * r0 * t.lattice_spacing;
    const int layers = static_cast<int>(std::floor((t.length_m - 2.0 * r0) / d + 1e-9)) + 1;
    const int half = static_cast<int>(std::floor((R - r0) / d + 1e-9));
    for (int i = -half; i <= half; ++i)
      for (int j = -half; j <= half; ++j) {
        if ((i * i + j * j) * d * d > (R - r0) * (R - r0) * (1.0 + 1e-12)) continue;
        for (int k = 0; k < layers; ++k) {
          x.emplace_back(i * d, j * d, (k - 0.5 * (layers - 1)) * d);
          r.push_back(r0);
        }
      }
    double vs = 0.0;
    for (double q : r) vs += sphere_volume(q);
    return box.volume_m3() / vs;
  }
  const std::shared_ptr<const PackedSpheres> p =
      packed_spheres(packs, box, {ps.sub_radii_m, ps.solid_fraction, 0.0, ps.max_iterations, ps.overlap_tolerance}, t.seed);
  x = p->x;
  r = p->r;
  return p->density_scale;
}

// Bonds between every pair closer than contact_radius_factor (r_a + r_b): a class drawn from the
// specimen's classes, a defect (a weaker class, as in the cohesive particle) at defect_fraction.
void bond_specimen(const MaterialTestSpec& t, Scenario& s, int first) {
  const CohesiveParticleSpec& ps = t.material.particle.spec;
  const int n = static_cast<int>(s.spheres.size()) - first;
  std::vector<double> x(n), y(n), z(n), r(n);
  double rmax = 0.0;
  for (int i = 0; i < n; ++i) {
    const SphereSpec& sp = s.spheres[first + i];
    x[i] = sp.position_m.x(); y[i] = sp.position_m.y(); z[i] = sp.position_m.z(); r[i] = sp.radius_m;
    rmax = std::max(rmax, r[i]);
  }
  PairTopology pairs;
  build_pairs(x.data(), y.data(), z.data(), r.data(), n, 2.0 * (ps.contact_radius_factor - 1.0) * rmax + 1e-12, 1, pairs);
  core::Rng rng(t.seed, core::RngPurpose::Defects);
  for (size_t k = 0; k < pairs.size(); ++k) {
    const int a = pairs.first[k], b = pairs.second[k];
    const double dx = x[a] - x[b], dy = y[a] - y[b], dz = z[a] - z[b];
    if (std::sqrt(dx * dx + dy * dy + dz * dz) >= ps.contact_radius_factor * (r[a] + r[b])) continue;
    const size_t pick = static_cast<size_t>(rng.uniform() * static_cast<double>(t.classes.size()));
    int cls = t.classes[std::min(pick, t.classes.size() - 1)];
    if (rng.uniform() < t.defect_fraction) cls = defect_class(ps, s.bond_classes, cls, rng);
    s.bonds.push_back({first + a, first + b, cls, false});
  }
}


}  // namespace

Scenario material_test_scenario(const MaterialTestSpec& t, double speed_m_s, PackCache* packs) {
  const Scenario& m = t.material;
  Scenario s;
  s.source_file = t.source_file;
  s.name = t.name;
  s.seed = t.seed;
  s.materials = m.materials;
  s.pairs = m.pairs;
  s.bond_classes = m.bond_classes;
  s.contact_law = m.contact_law;
  s.laws = m.laws;
  s.effects = m.effects;
  s.gravity_m_s2 = Eigen::Vector3d::Zero();
  s.initial_overlaps_line = t.line_of_specimen;
  if (t.kind == MaterialTestKind::Platen) {  // the particle as built, at rest, centred at the origin
    const CohesiveParticleInfo& info = m.particle;
    for (int i = 0; i < info.sphere_count; ++i) {
      SphereSpec sp = m.spheres[info.first_sphere + i];
      sp.position_m -= info.centre_m;
      sp.velocity_m_s.setZero();
      sp.angular_velocity_rad_s.setZero();
      s.spheres.push_back(sp);
    }
    for (int k = 0; k < info.bond_count; ++k) {
      BondSpec b = m.bonds[info.first_bond + k];
      b.a -= info.first_sphere;
      b.b -= info.first_sphere;
      s.bonds.push_back(b);
    }
  } else {
    std::vector<Eigen::Vector3d> x;
    std::vector<double> r;
    const double scale = specimen_spheres(t, x, r, packs);
    const int sub = add_subsphere_material(s, m.particle.bulk_material, scale);
    for (size_t i = 0; i < x.size(); ++i) {
      SphereSpec sp;
      // The Brazilian disc lies with its axis along x: loaded across a diameter along z.
      sp.position_m = t.kind == MaterialTestKind::Brazilian ? Eigen::Vector3d(x[i].z(), x[i].y(), -x[i].x()) : x[i];
      sp.radius_m = r[i];
      sp.material = sub;
      s.spheres.push_back(sp);
    }
    bond_specimen(t, s, 0);
  }
  if (s.bonds.empty())
    throw InputError(t.source_file, t.line_of_specimen, t.kind == MaterialTestKind::Platen ? "material_from" : "specimen",
                     fmt::format("expected a bonded specimen; its {} sub-spheres have no bond (pairs closer than contact_radius_factor {:g} x (r_a + r_b) are bonded{})",
                                 s.spheres.size(), m.particle.spec.contact_radius_factor, t.cubic ? "; lattice_spacing is larger" : ""));
  // Extent of the specimen.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& sp : s.spheres) {
    lo = lo.cwiseMin(sp.position_m - Eigen::Vector3d::Constant(sp.radius_m));
    hi = hi.cwiseMax(sp.position_m + Eigen::Vector3d::Constant(sp.radius_m));
  }
  s.output.energy_samples = 1;
  if (t.kind == MaterialTestKind::Tension) {  // the grips: the sub-spheres within grip_length_m of an end
    for (auto& sp : s.spheres)
      sp.fixed = sp.position_m.z() < lo.z() + t.grip_length_m || sp.position_m.z() > hi.z() - t.grip_length_m;
    return with_platen_speed(s, t, speed_m_s);
  }
  // Platens: the mesh, centred on the axis, its face `gap` clear of the specimen; moving towards each other.
  const TriangleMesh mesh = load_mesh(t.platen_file, t.platen_scale, Eigen::Vector3d::Zero(), t.source_file, t.line_of_platens, "platens.file");
  const Eigen::Vector3d mlo = mesh.bbox_min(), mhi = mesh.bbox_max();
  const Eigen::Vector3d mc = 0.5 * (mlo + mhi);
  if (mhi.x() - mlo.x() < hi.x() - lo.x() || mhi.y() - mlo.y() < hi.y() - lo.y())
    throw InputError(t.source_file, t.line_of_platens, "platens.file",
                     fmt::format("expected platens that cover the specimen ({:.4g} x {:.4g} mm), got {:.4g} x {:.4g} mm (scale {:g})",
                                 1e3 * (hi.x() - lo.x()), 1e3 * (hi.y() - lo.y()), 1e3 * (mhi.x() - mlo.x()), 1e3 * (mhi.y() - mlo.y()), t.platen_scale));
  const Eigen::Vector3d centre_xy(mc.x(), mc.y(), 0.0);
  for (int side = 0; side < 2; ++side) {
    WallSpec w;
    w.type = WallType::Mesh;
    w.name = side == 0 ? "bottom_platen" : "top_platen";
    w.material = t.platen_material;
    w.mesh = mesh;
    // shpb: the specimen sits on the far platen (the transmitter bar), touching it at t = 0.
    const double far_gap = t.kind == MaterialTestKind::Shpb ? 0.0 : t.gap_m;
    const double dz = side == 0 ? lo.z() - far_gap - mhi.z() : hi.z() + t.gap_m - mlo.z();
    for (auto& v : w.mesh.vertices) v += Eigen::Vector3d(0.0, 0.0, dz) - centre_xy;
    w.mesh_file = t.platen_file.string();
    w.velocity_ramp_s = t.ramp_s;
    s.walls.push_back(std::move(w));
  }
  return with_platen_speed(s, t, speed_m_s);
}

double shpb_platen_speed_m_s(const MaterialTestSpec& t, double strain_rate_s) { return strain_rate_s * t.length_m; }

Scenario with_platen_speed(const Scenario& set_up, const MaterialTestSpec& t, double speed_m_s) {
  Scenario s = set_up;
  double lo = 1e300, hi = -1e300;
  for (const auto& sp : s.spheres) {
    lo = std::min(lo, sp.position_m.z() - sp.radius_m);
    hi = std::max(hi, sp.position_m.z() + sp.radius_m);
  }
  if (t.kind == MaterialTestKind::Tension) {  // the grips pulled apart, each at the speed (the test ramps them)
    const double mid = 0.5 * (lo + hi);
    for (auto& sp : s.spheres)
      sp.velocity_m_s = sp.fixed ? Eigen::Vector3d(0.0, 0.0, sp.position_m.z() < mid ? -speed_m_s : speed_m_s) : Eigen::Vector3d::Zero();
    s.time.duration_s = t.max_strain * (hi - lo - 2.0 * t.grip_length_m) / (2.0 * speed_m_s) + 0.5 * t.ramp_s;
    set_physical_rate(s, 2.0 * speed_m_s / (hi - lo - 2.0 * t.grip_length_m), t.physical_rate_s);
    return s;
  }
  const bool shpb = t.kind == MaterialTestKind::Shpb;  // the far platen at rest (the transmitter bar)
  s.walls[0].velocity_m_s = Eigen::Vector3d(0.0, 0.0, shpb ? 0.0 : speed_m_s);   // bottom platen
  s.walls[1].velocity_m_s = Eigen::Vector3d(0.0, 0.0, -speed_m_s);              // top platen
  s.time.duration_s = shpb ? t.max_strain * (hi - lo) / speed_m_s + 0.5 * t.ramp_s + t.gap_m / speed_m_s
                           : t.max_strain * (hi - lo) / (2.0 * speed_m_s) + 0.5 * t.ramp_s + t.gap_m / speed_m_s;
  if (!shpb) set_physical_rate(s, 2.0 * speed_m_s / (hi - lo), t.physical_rate_s);  // shpb: its static reference only (run_shpb_series)
  return s;
}

void set_physical_rate(Scenario& s, double simulated_rate_s, double physical_rate_s) {
  if (physical_rate_s > 0.0) s.effects.rate_strength.rate_scale = physical_rate_s / simulated_rate_s;
}

}  // namespace crushlab::sim
