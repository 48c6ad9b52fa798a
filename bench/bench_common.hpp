#pragma once
// What the benchmark files share: their registration (full sizes, or the smoke run the test command
// makes: every benchmark once at its smallest size, `crushlab_bench --smoke`) and a scratch folder
// per process (two benches at once do not meet; a second run on the same machine starts afresh),
// removed at exit, handing out a new empty folder for each use.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace crushlab::bench {

class Scratch {
 public:
  Scratch() : root_(std::filesystem::temp_directory_path() / ("crushlab_bench_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(root_);
    std::filesystem::create_directories(root_);
  }
  ~Scratch() {
    std::error_code ec;
    std::filesystem::remove_all(root_, ec);
  }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;
  // A folder that does not exist yet (name_1, name_2, ...): outputs that must go to a new or empty folder.
  std::filesystem::path fresh(const std::string& name) { return root_ / (name + "_" + std::to_string(++count_)); }
  const std::filesystem::path& root() const { return root_; }

 private:
  std::filesystem::path root_;
  long count_ = 0;
};

struct Context {
  bool smoke = false;  // every benchmark once, at its first (smallest) argument set
  Scratch* scratch = nullptr;
};

// How long a benchmark runs at full size (Google Benchmark takes one of the two, never both).
struct Timing {
  double min_time_s = 0.0;  // > 0: at least this long
  int iterations = 0;       // > 0: exactly this many
};

// Registers `fn(state, ctx)` under `name` with its argument sets and timing; in smoke mode only the
// first argument set, once.
template <class Fn>
benchmark::internal::Benchmark* add(const Context& ctx, const char* name, Fn fn, const std::vector<std::vector<std::int64_t>>& args,
                                    Timing timing = {}) {
  benchmark::internal::Benchmark* b = benchmark::RegisterBenchmark(name, [fn, ctx](benchmark::State& s) { fn(s, ctx); });
  for (size_t k = 0; k < (ctx.smoke ? std::min<size_t>(1, args.size()) : args.size()); ++k) b->Args(args[k]);
  if (ctx.smoke) b->Iterations(1);
  else if (timing.iterations > 0) b->Iterations(timing.iterations);
  else if (timing.min_time_s > 0.0) b->MinTime(timing.min_time_s);
  return b;
}

void register_sim(const Context& ctx);
void register_render(const Context& ctx);
void register_imaging(const Context& ctx);
void register_loop(const Context& ctx);

}  // namespace crushlab::bench
