#pragma once
// The laws' vector loops (contact/hertz_mindlin_vector.cpp, bond/parallel_bond_vector.cpp): Google
// Highway's dynamic dispatch picks, at run time, the best target they are compiled for (AVX-512,
// AVX2, or one lane). Each gives the bits of the law's scalar loop; the registries keep that loop as
// the reference (scalar_pair_kernel, scalar_kernel) and can run it instead (use_scalar_kernels).
#include <cstdint>
#include <vector>

namespace crushlab::sim {

// The targets the vector loops are compiled for that this machine runs (Highway's bits, as
// hwy::SupportedAndGeneratedTargets in the loops' own files). Tests run each with
// hwy::SetSupportedTargetsForTest and compare it with the scalar loop.
std::vector<std::int64_t> vector_kernel_targets();

}  // namespace crushlab::sim
