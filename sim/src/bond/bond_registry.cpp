#include "crushlab/sim/bond/bond_registry.hpp"

#include "crushlab/sim/bond/mohr_coulomb_bond.hpp"
#include "crushlab/sim/bond/parallel_bond.hpp"

namespace crushlab::sim {

const BondLawRegistry& builtin_bond_laws() {
  static const BondLawRegistry laws = [] {
    BondLawRegistry r;
    r.add<ParallelBond>();  // one line per law
    r.add<MohrCoulombBond>();
    return r;
  }();
  return laws;
}

}  // namespace crushlab::sim
