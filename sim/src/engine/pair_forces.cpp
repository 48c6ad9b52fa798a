// Sphere-sphere contacts of one step: the scenario's contact law over the half pair list, through
// its kernel (contact/pair_kernel.hpp), one record per pair for the gather.
#include "engine.hpp"

#include <omp.h>

namespace crushlab::sim {

// Called by every thread of the team on the pairs of its block; no barrier (bond_forces closes the phase).
void Engine::pair_forces() {
  const int t = omp_get_thread_num();
  const PairStepInput in{st_.x.data(), st_.y.data(), st_.z.data(), st_.vx.data(), st_.vy.data(), st_.vz.data(),
                         st_.wx.data(), st_.wy.data(), st_.wz.data(), st_.radius.data(), st_.mass.data(), st_.inv_mass.data(),
                         vend_.data(), st_.material.data(), pairs_.first.data(), pairs_.second.data(),
                         pairs_.row_offsets[part_[t]], pairs_.row_offsets[part_[t + 1]],
                         coeffs_.data(), nmat_, dt_, pactive_.data(), hx_.data(), hy_.data(), hz_.data(), pout_.data()};
  contact_law_->pair_kernel(in);
}

}  // namespace crushlab::sim
