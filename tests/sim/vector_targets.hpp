#pragma once
// The vector loops' tests (Sim_KickVector, Sim_NeighborList): each Highway target compiled here that
// this machine runs (vector_kernels.hpp), one at a time.
#include <hwy/targets.h>

#include <cstdint>

namespace crushlab::sim::test {

// run() with Highway's dynamic dispatch held to `target` alone, then the machine's best target again.
template <class Run>
auto on_target(std::int64_t target, Run&& run) {
  hwy::SetSupportedTargetsForTest(target);
  auto result = run();
  hwy::SetSupportedTargetsForTest(0);
  return result;
}

}  // namespace crushlab::sim::test
