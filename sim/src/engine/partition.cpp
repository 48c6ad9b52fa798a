// The threads' blocks: contiguous ranges of particles (in storage order, which is spatial), each with
// the pairs and bonds whose first sphere lies in it, balanced by the step's expected cost. Results do
// not depend on the blocks (pairs and bonds are independent; each particle sums its own in a fixed
// order), only the speed does; so the partition may follow the contacts, the broken bonds and the
// threads' measured times.
#include <algorithm>
#include <cmath>

#include "engine.hpp"

namespace crushlab::sim {

namespace {
// Relative costs of a step's parts (perf on the default impact, AMD EPYC VM, 2026-12-19): a touching
// pair ~8x an untouched one, an intact bond ~3x, a mesh candidate ~4x, a particle's kick, drift and
// fixed gather ~6x. Only a starting point: the measured times correct it (below).
constexpr double kParticle = 6.0;
constexpr double kIncidence = 1.0;  // one entry of the gather's pair or bond incidence
constexpr double kPairTouching = 8.0;
constexpr double kPairApart = 1.0;
constexpr double kBondIntact = 3.0;
constexpr double kMeshCandidate = 4.0;
constexpr double kMinBusyS = 2e-4;  // feedback only from blocks timed for at least this long
}  // namespace

void Engine::partition(int team) {
  const int n = static_cast<int>(st_.size());
  const bool same_team = team == team_ && part_.size() == static_cast<size_t>(team) + 1;
  if (!same_team || pscale_.size() != static_cast<size_t>(n)) pscale_.assign(static_cast<size_t>(n), 1.0);
  // Feedback: a block that took longer than its modelled share scales its particles' costs up (by the
  // square root of the ratio, so the boundary settles rather than swings).
  if (same_team && team > 1) {
    bool timed = true;
    double mean = 0.0;
    for (int t = 0; t < team; ++t) {
      timed = timed && slots_[t].busy_s > kMinBusyS && block_cost_[t] > 0.0;
      mean += timed ? slots_[t].busy_s / block_cost_[t] / team : 0.0;
    }
    if (timed)
      for (int t = 0; t < team; ++t) {
        const double f = std::sqrt(slots_[t].busy_s / block_cost_[t] / mean);
        for (int i = part_[t]; i < part_[t + 1]; ++i) pscale_[i] = std::clamp(pscale_[i] * f, 0.1, 10.0);
      }
  }
  team_ = team;
  slots_.resize(static_cast<size_t>(team));
  for (ThreadSlot& slot : slots_) slot.busy_s = 0.0;  // the skin fields are written by every kick_drift before they are read
  block_cost_.assign(static_cast<size_t>(team), 0.0);
  part_.assign(static_cast<size_t>(team) + 1, n);
  part_[0] = 0;
  if (team > 1) {
    std::vector<double> w(static_cast<size_t>(n), 0.0);
    for (size_t k = 0; k < bonds_.size(); ++k)
      if (bonds_.intact[k]) w[bonds_.first[k]] += kBondIntact;  // evaluated by its first sphere's block
    std::vector<double> cum(static_cast<size_t>(n) + 1, 0.0);
    for (int i = 0; i < n; ++i) {
      w[i] += kParticle + kIncidence * (pairs_.inc_offsets[i + 1] - pairs_.inc_offsets[i] + bonds_.inc_offsets[i + 1] -
                                        bonds_.inc_offsets[i]);
      for (int k = pairs_.row_offsets[i]; k < pairs_.row_offsets[i + 1]; ++k) w[i] += pactive_[k] ? kPairTouching : kPairApart;
      w[i] += kMeshCandidate * (cand_offsets_[i + 1] - cand_offsets_[i]);
      cum[i + 1] = cum[i] + w[i] * pscale_[i];
    }
    for (int t = 1; t < team; ++t) {
      const double target = cum[n] * t / team;
      part_[t] = std::clamp(static_cast<int>(std::lower_bound(cum.begin(), cum.end(), target) - cum.begin()), part_[t - 1], n);
    }
    for (int t = 0; t < team; ++t) block_cost_[t] = cum[part_[t + 1]] - cum[part_[t]];
  }
  // Bonds of each law group whose first sphere lies in each block (a group is sorted by first).
  const size_t groups = bonds_.group_begin.empty() ? 0 : bonds_.group_begin.size() - 1;
  const size_t stride = static_cast<size_t>(team) + 1;
  bond_part_.assign(groups * stride, 0);
  for (size_t g = 0; g < groups; ++g) {
    const auto b0 = bonds_.first.begin() + bonds_.group_begin[g], b1 = bonds_.first.begin() + bonds_.group_begin[g + 1];
    for (int t = 0; t <= team; ++t) bond_part_[g * stride + t] = static_cast<int>(std::lower_bound(b0, b1, part_[t]) - bonds_.first.begin());
  }
}

}  // namespace crushlab::sim
