// Random dense packing of sub-spheres in a ball or a cylinder (packing.hpp: the protocol).
#include "crushlab/sim/particle/packing.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "crushlab/sim/contact/material.hpp"
#include "crushlab/sim/engine/neighbor_list.hpp"

namespace crushlab::sim {

namespace {

constexpr int kStageIterations = 20;     // FIRE iterations per compression step at most
constexpr double kStageGrowth = 0.004;   // radius growth per compression step
constexpr int kJamPatience = 150;        // iterations at full size before the most overlapped spheres go
constexpr double kJamRemoval = 0.002;    // share of spheres removed each time the packing jams

}  // namespace

double PackContainer::volume_m3() const {
  return shape == PackShape::Sphere ? sphere_volume(radius_m) : std::numbers::pi * radius_m * radius_m * 2.0 * half_length_m;
}

PackedSpheres pack_spheres(const PackContainer& box, const PackSettings& spec, core::Rng& rng) {
  PackedSpheres out;
  const bool ball = box.shape == PackShape::Sphere;
  const double R = box.radius_m, H = box.half_length_m;
  const double vball = box.volume_m3();
  const int ntypes = static_cast<int>(spec.sub_radii_m.size());
  double vmean = 0.0, rmin = spec.sub_radii_m[0];
  for (double r : spec.sub_radii_m) {
    vmean += sphere_volume(r) / ntypes;
    rmin = std::min(rmin, r);
  }
  int n = std::max(1, static_cast<int>(std::lround(spec.solid_fraction * vball / vmean)));
  std::vector<int> type(n);
  for (int i = 0; i < n; ++i) type[i] = i % ntypes;
  for (int i = n - 1; i > 0; --i) std::swap(type[i], type[static_cast<int>(rng.uniform() * (i + 1)) % (i + 1)]);
  std::vector<double> rad(n), x(n), y(n), z(n);
  for (int i = 0; i < n; ++i) {
    rad[i] = spec.sub_radii_m[type[i]];
    const double reach = std::max(R - (1.0 - spec.surface_protrusion) * rad[i], 0.0);
    const double reach_z = ball ? reach : std::max(H - (1.0 - spec.surface_protrusion) * rad[i], 0.0);
    Eigen::Vector3d p;
    do {
      p = Eigen::Vector3d(2 * rng.uniform() - 1, 2 * rng.uniform() - 1, 2 * rng.uniform() - 1);
    } while ((ball ? p.squaredNorm() : p.x() * p.x() + p.y() * p.y()) > 1.0);
    x[i] = p.x() * reach; y[i] = p.y() * reach; z[i] = p.z() * reach_z;
  }
  std::vector<double> vx(n, 0.0), vy(n, 0.0), vz(n, 0.0), fx(n), fy(n), fz(n), sum_ov(n);
  const double skin = 0.5 * rmin;
  PairTopology pairs;
  PairBuilder builder;  // kept: its grid and buffers are reused by every rebuild
  std::vector<double> rx, ry, rz;
  auto rebuild = [&] {
#pragma omp parallel num_threads(1)
    builder.build(x.data(), y.data(), z.data(), rad.data(), n, skin, pairs);
    rx = x; ry = y; rz = z;
  };
  rebuild();
  double scale = std::cbrt(0.5 / spec.solid_fraction), worst = 0.0;
  auto forces = [&] {
    std::fill(fx.begin(), fx.end(), 0.0); std::fill(fy.begin(), fy.end(), 0.0); std::fill(fz.begin(), fz.end(), 0.0);
    std::fill(sum_ov.begin(), sum_ov.end(), 0.0);
    worst = 0.0;
    for (size_t k = 0; k < pairs.size(); ++k) {
      const int i = pairs.first[k], j = pairs.second[k];
      const double ex = x[j] - x[i], ey = y[j] - y[i], ez = z[j] - z[i];
      const double d2 = ex * ex + ey * ey + ez * ez, cut = scale * (rad[i] + rad[j]);
      if (d2 >= cut * cut || d2 == 0.0) continue;
      const double d = std::sqrt(d2), ov = cut - d, f = ov / d;
      worst = std::max(worst, ov);
      sum_ov[i] += ov; sum_ov[j] += ov;
      fx[i] -= f * ex; fy[i] -= f * ey; fz[i] -= f * ez;
      fx[j] += f * ex; fy[j] += f * ey; fz[j] += f * ez;
    }
    for (int i = 0; i < n; ++i) {
      const double inset = (1.0 - spec.surface_protrusion) * scale * rad[i];
      if (ball) {
        const double d = std::sqrt(x[i] * x[i] + y[i] * y[i] + z[i] * z[i]);
        const double ov = d + inset - R;
        if (ov > 0.0 && d > 0.0) {
          worst = std::max(worst, ov);
          sum_ov[i] += ov;
          fx[i] -= ov * x[i] / d; fy[i] -= ov * y[i] / d; fz[i] -= ov * z[i] / d;
        }
        continue;
      }
      const double rho = std::sqrt(x[i] * x[i] + y[i] * y[i]);  // cylinder: the mantle and the two ends
      const double ov = rho + inset - R;
      if (ov > 0.0 && rho > 0.0) {
        worst = std::max(worst, ov);
        sum_ov[i] += ov;
        fx[i] -= ov * x[i] / rho; fy[i] -= ov * y[i] / rho;
      }
      const double oz = std::abs(z[i]) + inset - H;
      if (oz > 0.0) {
        worst = std::max(worst, oz);
        sum_ov[i] += oz;
        fz[i] -= z[i] > 0.0 ? oz : -oz;
      }
    }
  };
  auto remove_worst = [&] {  // the most overlapped spheres (ties: lower index first) leave
    std::vector<int> idx(n);
    for (int i = 0; i < n; ++i) idx[i] = i;
    const int k = std::max(1, static_cast<int>(kJamRemoval * n));
    std::partial_sort(idx.begin(), idx.begin() + k, idx.end(),
                      [&](int a, int b) { return sum_ov[a] != sum_ov[b] ? sum_ov[a] > sum_ov[b] : a < b; });
    std::vector<char> gone(n, 0);
    for (int q = 0; q < k; ++q) gone[idx[q]] = 1;
    int w = 0;
    for (int i = 0; i < n; ++i) {
      if (gone[i]) continue;
      x[w] = x[i]; y[w] = y[i]; z[w] = z[i]; rad[w] = rad[i]; type[w] = type[i];
      vx[w] = vy[w] = vz[w] = 0.0;
      ++w;
    }
    n = w;
    for (auto* v : {&x, &y, &z, &rad, &vx, &vy, &vz, &fx, &fy, &fz, &sum_ov}) v->resize(n);
    type.resize(n);
    rebuild();
  };
  const double tol = spec.overlap_tolerance * rmin, dt_max = 0.5, alpha0 = 0.1;
  double dt = 0.1, alpha = alpha0;
  int positive = 0, it = 0, stuck = 0;
  double window_worst = std::numeric_limits<double>::infinity();
  forces();
  for (; it < spec.max_iterations; ++it) {
    if (scale >= 1.0 && worst < tol) break;
    if (scale < 1.0 && (worst < tol || it % kStageIterations == 0)) {
      scale = std::min(1.0, scale * (1.0 + kStageGrowth));
      forces();
    }
    if (scale >= 1.0 && ++stuck % kJamPatience == 0) {  // no progress over the window: jammed
      if (worst > 0.7 * window_worst) {
        remove_worst();
        forces();
      }
      window_worst = worst;
    }
    double power = 0.0, vnorm = 0.0, fnorm = 0.0;
    for (int i = 0; i < n; ++i) {
      power += fx[i] * vx[i] + fy[i] * vy[i] + fz[i] * vz[i];
      vnorm += vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i];
      fnorm += fx[i] * fx[i] + fy[i] * fy[i] + fz[i] * fz[i];
    }
    if (power > 0.0) {  // FIRE: steer the velocity towards the force, speed up
      const double mix = fnorm > 0.0 ? alpha * std::sqrt(vnorm / fnorm) : 0.0;
      for (int i = 0; i < n; ++i) {
        vx[i] = (1 - alpha) * vx[i] + mix * fx[i]; vy[i] = (1 - alpha) * vy[i] + mix * fy[i]; vz[i] = (1 - alpha) * vz[i] + mix * fz[i];
      }
      if (++positive > 5) { dt = std::min(dt * 1.1, dt_max); alpha *= 0.99; }
    } else {  // uphill: stop, slow down
      positive = 0;
      dt *= 0.5;
      alpha = alpha0;
      std::fill(vx.begin(), vx.end(), 0.0); std::fill(vy.begin(), vy.end(), 0.0); std::fill(vz.begin(), vz.end(), 0.0);
    }
    double moved = 0.0;
    for (int i = 0; i < n; ++i) {
      vx[i] += fx[i] * dt; vy[i] += fy[i] * dt; vz[i] += fz[i] * dt;
      x[i] += vx[i] * dt; y[i] += vy[i] * dt; z[i] += vz[i] * dt;
      moved = std::max(moved, (x[i] - rx[i]) * (x[i] - rx[i]) + (y[i] - ry[i]) * (y[i] - ry[i]) + (z[i] - rz[i]) * (z[i] - rz[i]));
    }
    if (moved > 0.25 * skin * skin) rebuild();
    forces();
  }
  out.iterations = it;
  out.max_overlap_rel = worst / rmin;
  out.x.resize(n);
  out.r = rad;
  out.type = type;
  double vsub = 0.0;
  for (int i = 0; i < n; ++i) {
    out.x[i] = Eigen::Vector3d(x[i], y[i], z[i]);
    vsub += sphere_volume(rad[i]);
  }
  out.solid_fraction = vsub / vball;
  out.density_scale = vball / vsub;
  return out;
}


}  // namespace crushlab::sim
