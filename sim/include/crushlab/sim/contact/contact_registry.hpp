#pragma once
// The contact-law registry: laws chosen by name (pairs[].law in a scenario, one law per scenario),
// each with its declared properties and history (contact_law.hpp), its coefficients, force, energy
// and pair kernel. The built-in laws are listed in contact_registry.cpp, one line each; a caller may
// add its own to a copy (tests do) and pass it to load_scenario.
#include <string>

#include "crushlab/core/named_registry.hpp"
#include <string_view>
#include <vector>

#include "crushlab/sim/contact/material.hpp"
#include "crushlab/sim/contact/pair_kernel.hpp"

namespace crushlab::sim {

struct ContactLawEntry {
  std::string_view name, source;
  std::vector<std::string_view> material_properties, pair_properties;
  int history_doubles = 0;
  ContactCoefficients (*coefficients)(const Material&, const Material&, const PairProperties&) = nullptr;
  void (*evaluate)(const ContactCoefficients&, const ContactKinematics&, double history[3], ContactResult&) = nullptr;
  double (*energy)(const ContactCoefficients&, double r_eff, double overlap) = nullptr;
  ContactTimeScales (*time_scales)(const ContactCoefficients&, double r_eff, double m_eff, double v) = nullptr;
  void (*pair_kernel)(const PairStepInput&) = nullptr;         // the pair loop the engine runs
  void (*scalar_pair_kernel)(const PairStepInput&) = nullptr;  // pair_kernel<Law>: the reference a law's vector loop matches bit for bit
};

// A law may bring its own pair loop (a vector one), `static void vector_pair_kernel(const PairStepInput&)`,
// giving the same bits as pair_kernel<Law>; the engine then runs it.
template <class Law>
concept HasVectorPairKernel = requires(const PairStepInput& in) { Law::vector_pair_kernel(in); };

class ContactLawRegistry : public core::NamedRegistry<ContactLawEntry> {
 public:
  template <class Law>
  void add() {
    static_assert(Law::kHistoryDoubles >= 0 && Law::kHistoryDoubles <= 3, "the engine keeps three history doubles per contact");
    void (*kernel)(const PairStepInput&) = &pair_kernel<Law>;
    if constexpr (HasVectorPairKernel<Law>) kernel = &Law::vector_pair_kernel;
    entries_.push_back({Law::kName, Law::kSource,
                        std::vector<std::string_view>(Law::kMaterialProperties.begin(), Law::kMaterialProperties.end()),
                        std::vector<std::string_view>(Law::kPairProperties.begin(), Law::kPairProperties.end()), Law::kHistoryDoubles,
                        &Law::coefficients, &Law::evaluate, &Law::energy, &Law::time_scales, kernel, &pair_kernel<Law>});
  }
  // Every law on its scalar loop (benchmarks: the vector loop's speed-up measured in one run), and
  // the engine's own per-particle loops on their scalar code (engine/kick_vector.cpp): the same bits.
  void use_scalar_kernels() {
    for (auto& e : entries_) e.pair_kernel = e.scalar_pair_kernel;
    scalar_ = true;
  }
  bool scalar_kernels() const { return scalar_; }

 private:
  bool scalar_ = false;
};

// The laws crushlab ships (an immutable registry built once). Its first law is the default of
// pairs[].law (default_name()).
const ContactLawRegistry& builtin_contact_laws();

}  // namespace crushlab::sim
