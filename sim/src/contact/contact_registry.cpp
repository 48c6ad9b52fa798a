#include "crushlab/sim/contact/contact_registry.hpp"

#include "crushlab/sim/contact/hertz_mindlin.hpp"

namespace crushlab::sim {

const ContactLawRegistry& builtin_contact_laws() {
  static const ContactLawRegistry laws = [] {
    ContactLawRegistry r;
    r.add<HertzMindlin>();  // one line per law
    return r;
  }();
  return laws;
}

}  // namespace crushlab::sim
