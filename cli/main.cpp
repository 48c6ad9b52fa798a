// crushlab: the one executable. It parses arguments and runs the one command given (cli/cmd_*.cpp),
// which calls one library function. Bad input: one line naming file, line and key, exit code 2.
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <cstdio>

#include "command.hpp"
#include "crushlab/core/error.hpp"

int main(int argc, char** argv) {
  // Frames and pair lists are large and short-lived: keep them in the heap instead of mapping and
  // unmapping them each time (page faults cost a 4x slower render loop on this VM).
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  CLI::App app{"crushlab: a rock-crushing lab in software (DEM impact, high-speed camera, image sizing, model-data loop)"};
  app.set_version_flag("--version", std::string(CRUSHLAB_VERSION));
  app.require_subcommand(1);
  const auto commands = crushlab::cli::make_commands(app);
  CLI11_PARSE(app, argc, argv);
  crushlab::cli::Mpi mpi(&argc, &argv);
  try {
    for (const auto& c : commands)
      if (c->parsed()) return c->run(mpi);
  } catch (const crushlab::InputError& e) {
    std::fprintf(stderr, "crushlab: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "crushlab: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
