#pragma once
// The bond-law registry: laws chosen by name (bond_classes.NAME.law in a scenario), each with its
// declared properties and history (bond_law.hpp) and its kernel. The built-in laws are listed in
// bond_registry.cpp, one line each; a caller may add its own to a copy (tests do) and pass it to
// load_scenario, which keeps it with the scenario for the engine.
#include <string>

#include "crushlab/core/named_registry.hpp"
#include <string_view>
#include <vector>

#include "crushlab/sim/bond/bond_kernel.hpp"

namespace crushlab::sim {

struct BondLawEntry {
  std::string_view name, source;
  std::vector<BondLawProperty> properties;
  int history_doubles = 0;
  void (*kernel)(BondSet&, const BondStepInput&, int k0, int k1) = nullptr;         // the bond loop the engine runs
  void (*scalar_kernel)(BondSet&, const BondStepInput&, int k0, int k1) = nullptr;  // bond_kernel<Law>: the reference a vector loop matches bit for bit
  double (*energy)(const BondClass&, const BondGeometry&, const BondForceState&, const double* history) = nullptr;
  BondStiffness (*stiffness)(const BondClass&, const BondGeometry&) = nullptr;
  // The value of each declared property when a class sets none of them (NaN where required).
  std::vector<double> default_values() const {
    std::vector<double> v;
    for (const auto& p : properties) v.push_back(p.default_value);
    return v;
  }
  // The index of a declared property, or -1.
  int property_index(std::string_view key) const {
    for (size_t i = 0; i < properties.size(); ++i)
      if (properties[i].key == key) return static_cast<int>(i);
    return -1;
  }
};

// A law may bring its own bond loop (a vector one), `static void vector_kernel(BondSet&, const
// BondStepInput&, int, int)`, giving the same bits as bond_kernel<Law>; the engine then runs it.
template <class Law>
concept HasVectorBondKernel = requires(BondSet& b, const BondStepInput& in) { Law::vector_kernel(b, in, 0, 0); };

class BondLawRegistry : public core::NamedRegistry<BondLawEntry> {
 public:
  template <class Law>
  void add() {
    void (*kernel)(BondSet&, const BondStepInput&, int, int) = &bond_kernel<Law>;
    if constexpr (HasVectorBondKernel<Law>) kernel = &Law::vector_kernel;
    entries_.push_back({Law::kName, Law::kSource, std::vector<BondLawProperty>(Law::kProperties.begin(), Law::kProperties.end()),
                        Law::kHistoryDoubles, kernel, &bond_kernel<Law>, &Law::energy, &Law::stiffness});
  }
  // Every law on its scalar loop (benchmarks: the vector loops' speed-up measured in one run).
  void use_scalar_kernels() {
    for (auto& e : entries_) e.kernel = e.scalar_kernel;
  }
};

// The laws crushlab ships (an immutable registry built once). Its first law is the default of
// bond_classes.NAME.law (default_name()).
const BondLawRegistry& builtin_bond_laws();

}  // namespace crushlab::sim
