#pragma once
// The bond-law registry: laws chosen by name (bond_classes.NAME.law in a scenario), each with its
// declared properties and history (bond_law.hpp) and its kernel. The built-in laws are listed in
// bond_registry.cpp, one line each; a caller may add its own to a copy (tests do) and pass it to
// load_scenario, which keeps it with the scenario for the engine.
#include <string>
#include <string_view>
#include <vector>

#include "crushlab/sim/bond/bond_kernel.hpp"

namespace crushlab::sim {

struct BondLawEntry {
  std::string_view name, source;
  std::vector<BondLawProperty> properties;
  int history_doubles = 0;
  void (*kernel)(BondSet&, const BondStepInput&, int k0, int k1) = nullptr;
  double (*energy)(const BondClass&, const BondGeometry&, const BondForceState&, const double* history) = nullptr;
};

class BondLawRegistry {
 public:
  template <class Law>
  void add() {
    entries_.push_back({Law::kName, Law::kSource, std::vector<BondLawProperty>(Law::kProperties.begin(), Law::kProperties.end()),
                        Law::kHistoryDoubles, &bond_kernel<Law>, &Law::energy});
  }
  // The law's index, or -1.
  int index_of(std::string_view name) const {
    for (size_t i = 0; i < entries_.size(); ++i)
      if (entries_[i].name == name) return static_cast<int>(i);
    return -1;
  }
  const BondLawEntry& at(int i) const { return entries_.at(static_cast<size_t>(i)); }
  const std::vector<BondLawEntry>& entries() const { return entries_; }
  std::string names() const {
    std::string s;
    for (const auto& e : entries_) s += (s.empty() ? "" : ", ") + std::string(e.name);
    return s;
  }

 private:
  std::vector<BondLawEntry> entries_;
};

// The laws crushlab ships (an immutable registry built once).
const BondLawRegistry& builtin_bond_laws();

}  // namespace crushlab::sim
