// crushlab effects: the candidate effects.
#include <cstdio>
#include <string>
#include <vector>

#include "command.hpp"
#include "crushlab/loop/measurement_effects.hpp"
#include "crushlab/sim/bond/effects.hpp"

namespace crushlab::cli {

namespace {

class EffectsCommand final : public Command {
 public:
  explicit EffectsCommand(CLI::App& app) {
    app_ = app.add_subcommand("effects", "List the candidate effects the base model lacks (off by default; scenario key effects.NAME)");
  }

  int run(const Mpi&) override {
    for (const auto& e : sim::effect_library()) {
      std::printf("%s  [%s]\n  model:  %s\n  source: %s\n", e.name.c_str(), e.where.c_str(), e.model.c_str(), e.source.c_str());
      for (const auto& p : e.parameters)
        std::printf("  effects.%s.%s = %g %s  (%s)\n", e.name.c_str(), p.key.c_str(), p.default_value, p.unit.c_str(), p.meaning.c_str());
      std::printf("\n");
  }
  for (const auto& e : loop::measurement_effect_library())
    std::printf("%s  [measurement chain]\n  model:  %s\n  source: %s\n  parameter: %s (%s)\n\n", e.name.c_str(), e.model.c_str(), e.source.c_str(),
                e.parameter.c_str(), e.unit.c_str());
  return 0;
  }
};

}  // namespace

std::unique_ptr<Command> make_effects_command(CLI::App& app) { return std::make_unique<EffectsCommand>(app); }

}  // namespace crushlab::cli
