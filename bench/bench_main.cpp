// crushlab's benchmarks. Speed is measured here, never asserted in tests.
//   ./build/crushlab_bench                             all, at their full sizes
//   ./build/crushlab_bench --benchmark_filter=Impact   some
//   ./build/crushlab_bench --smoke                     each once at its smallest size (the test command's check that every benchmark runs)
#include <malloc.h>

#include <cstring>

#include "bench_common.hpp"

int main(int argc, char** argv) {
  mallopt(M_MMAP_THRESHOLD, 256 << 20);  // as the crushlab executable does (cli/main.cpp)
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  crushlab::bench::Scratch scratch;
  crushlab::bench::Context ctx{false, &scratch};
  int kept = 1;
  for (int k = 1; k < argc; ++k) {
    if (std::strcmp(argv[k], "--smoke") == 0) ctx.smoke = true;
    else argv[kept++] = argv[k];
  }
  argc = kept;
  crushlab::bench::register_sim(ctx);
  crushlab::bench::register_render(ctx);
  crushlab::bench::register_imaging(ctx);
  crushlab::bench::register_loop(ctx);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
