#include "crushlab/sim/analysis/fragments.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

namespace crushlab::sim {

namespace {
int find_root(std::vector<int>& parent, int a) {
  while (parent[a] != a) {
    parent[a] = parent[parent[a]];
    a = parent[a];
  }
  return a;
}
}  // namespace

std::vector<Fragment> find_fragments(const Scenario& s, const Simulation& sim) { return find_fragments(s, end_state(s, sim)); }

std::vector<Fragment> find_fragments(const Scenario& s, const EndState& e) {
  const CohesiveParticleInfo& info = s.particle;
  const int first = info.present ? info.first_sphere : 0;
  const int count = info.present ? info.sphere_count : static_cast<int>(s.spheres.size());
  std::vector<int> parent(count);
  std::iota(parent.begin(), parent.end(), 0);
  for (size_t b = 0; b < s.bonds.size(); ++b) {
    if (!e.bond_intact[b]) continue;
    const int a = s.bonds[b].a - first, c = s.bonds[b].b - first;
    if (a < 0 || c < 0 || a >= count || c >= count) continue;
    const int ra = find_root(parent, a), rc = find_root(parent, c);
    if (ra != rc) parent[std::max(ra, rc)] = std::min(ra, rc);  // root = smallest index: deterministic
  }
  std::vector<int> label(count, -1);
  std::vector<Fragment> frags;
  for (int i = 0; i < count; ++i) {
    const int r = find_root(parent, i);
    if (label[r] < 0) {
      label[r] = static_cast<int>(frags.size());
      frags.emplace_back();
    }
    frags[label[r]].spheres.push_back(first + i);
  }
  const double rho = info.present ? info.bulk_density_kg_m3 : 1.0;
  for (Fragment& f : frags) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
    for (int o : f.spheres) {
      const double m = e.mass_kg[o];
      f.mass_kg += m;
      c += m * Eigen::Vector3d(e.x_m[o], e.y_m[o], e.z_m[o]);
      v += m * Eigen::Vector3d(e.vx_m_s[o], e.vy_m_s[o], e.vz_m_s[o]);
    }
    f.centroid_m = c / f.mass_kg;
    f.velocity_m_s = v / f.mass_kg;
    f.volume_m3 = f.mass_kg / rho;
    f.equivalent_diameter_m = std::cbrt(6.0 * f.volume_m3 / std::numbers::pi);
    // Principal axes of the mass distribution; dimensions = extents of the spheres along them.
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int o : f.spheres) {
      const Eigen::Vector3d d = Eigen::Vector3d(e.x_m[o], e.y_m[o], e.z_m[o]) - f.centroid_m;
      cov += e.mass_kg[o] * d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    double ext[3];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d axis = eig.eigenvectors().col(k);
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (int o : f.spheres) {
        const double p = (Eigen::Vector3d(e.x_m[o], e.y_m[o], e.z_m[o]) - f.centroid_m).dot(axis);
        lo = std::min(lo, p - e.radius_m[o]);
        hi = std::max(hi, p + e.radius_m[o]);
      }
      ext[k] = hi - lo;
    }
    std::sort(ext, ext + 3, std::greater<>());
    f.a_m = ext[0]; f.b_m = ext[1]; f.c_m = ext[2];
    f.sieve_size_m = std::sqrt(0.5 * (f.b_m * f.b_m + f.c_m * f.c_m));
  }
  std::stable_sort(frags.begin(), frags.end(), [](const Fragment& a, const Fragment& b) { return a.mass_kg > b.mass_kg; });
  for (size_t k = 0; k < frags.size(); ++k) frags[k].id = static_cast<int>(k) + 1;  // 0 = background in masks
  return frags;
}

SieveAnalysis sieve_analysis(const std::vector<Fragment>& fragments, double feed_diameter_m, double pieces_threshold_mm) {
  std::vector<SizedMass> pieces;
  pieces.reserve(fragments.size());
  for (const Fragment& f : fragments) pieces.push_back({f.sieve_size_m, f.mass_kg});
  return sieve_analysis(pieces, {}, feed_diameter_m, pieces_threshold_mm);
}

SieveAnalysis sieve_analysis(const std::vector<SizedMass>& pieces, const std::vector<Progeny>& fines, double feed_diameter_m,
                             double pieces_threshold_mm, const std::vector<double>& sieve_mm) {
  SieveAnalysis a;
  a.pieces_threshold_mm = pieces_threshold_mm;
  a.sieve_mm = sieve_mm.empty() ? sieve_series_mm() : sieve_mm;
  if (a.sieve_mm.empty() || a.sieve_mm.back() != 0.0) a.sieve_mm.push_back(0.0);  // pan
  const size_t nk = a.sieve_mm.size();
  a.retained_mass_kg.assign(nk, 0.0);
  for (const SizedMass& f : pieces) {
    const double size_mm = 1e3 * f.sieve_size_m;
    size_t k = 0;  // retained on the first (largest) sieve it does not pass
    while (k + 1 < nk && a.sieve_mm[k] >= size_mm) ++k;
    a.retained_mass_kg[k] += f.mass_kg;
    a.mass_kg += f.mass_kg;
    if (size_mm > pieces_threshold_mm) ++a.pieces;
  }
  for (const Progeny& p : fines) {  // class k holds P(upper) - P(sieve k); P(x) = (x / top)^alpha
    const double top_mm = 1e3 * p.top_size_m;
    auto passing = [&](double x_mm) { return x_mm >= top_mm ? 1.0 : std::pow(x_mm / top_mm, p.exponent); };
    for (size_t k = 0; k < nk; ++k) {
      const double upper = k == 0 ? 1.0 : passing(a.sieve_mm[k - 1]);
      const double lower = k + 1 == nk ? 0.0 : passing(a.sieve_mm[k]);
      a.retained_mass_kg[k] += p.mass_kg * std::max(upper - lower, 0.0);
    }
    a.mass_kg += p.mass_kg;
  }
  a.retained_mass_fraction.resize(nk);
  a.cumulative_passing.resize(nk);
  double passing = 1.0;
  for (size_t k = 0; k < nk; ++k) {
    const double w = a.mass_kg > 0.0 ? a.retained_mass_kg[k] / a.mass_kg : 0.0;
    a.retained_mass_fraction[k] = w;
    passing -= w;
    a.cumulative_passing[k] = std::max(passing, 0.0);
  }
  ratios_from_fractions(a, feed_diameter_m);
  return a;
}

void ratios_from_fractions(SieveAnalysis& a, double feed_diameter_m) {
  double below_sand = 0.0, mean = 0.0;
  const double feed_mm = 1e3 * feed_diameter_m;
  for (size_t k = 0; k < a.sieve_mm.size(); ++k) {
    const double w = a.retained_mass_fraction[k];
    const double upper = k == 0 ? std::max(feed_mm, a.sieve_mm[0]) : a.sieve_mm[k - 1];
    mean += w * 0.5 * (upper + a.sieve_mm[k]);  // class mean size, weighted by mass (eq. 10)
    if (a.sieve_mm[k] < 4.75) below_sand += w;  // eq. 11
  }
  a.mean_size_mm = mean;
  a.crushing_ratio = mean > 0.0 ? feed_mm / mean : 0.0;
  a.sand_ratio = below_sand;
}

}  // namespace crushlab::sim
