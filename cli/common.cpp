#include <omp.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>

#include "command.hpp"

namespace crushlab::cli {

namespace {
// Set by SIGINT/SIGTERM (the one piece of process state a signal handler may touch).
std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop = true; }
bool tty() { return ::isatty(STDERR_FILENO) != 0; }
}  // namespace

void stop_on_signals() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

bool stop_requested() { return g_stop; }
bool isatty_stderr() { return tty(); }

int threads_or_default(int t) { return t > 0 ? t : omp_get_max_threads(); }

std::string asset(const std::string& rel) { return std::string(CRUSHLAB_ASSETS_DIR) + "/" + rel; }

RunProgressBar::RunProgressBar(bool quiet) : quiet_(quiet), tty_(tty()), start_(std::chrono::steady_clock::now()) {}

bool RunProgressBar::operator()(const sim::RunProgress& p) {
  if (quiet_) return !g_stop;
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (p.fraction < 1.0 && el - last_draw_ < 0.1) return !g_stop;  // at most 10 redraws a second
  last_draw_ = el;
  const double eta = p.fraction > 0 ? el * (1.0 - p.fraction) / p.fraction : 0.0;
  if (tty_) {
    const int w = 40, fill = static_cast<int>(p.fraction * w);
    std::fprintf(stderr, "\r[%s%s] %5.1f%%  t=%.4g s  steps=%ld  eta %.1f s ", std::string(fill, '#').c_str(),
                 std::string(w - fill, ' ').c_str(), 100.0 * p.fraction, p.time_s, p.steps, eta);
    if (p.fraction >= 1.0) std::fprintf(stderr, "\n");
  } else if (static_cast<int>(p.fraction * 10) > last_decile_) {
    last_decile_ = static_cast<int>(p.fraction * 10);
    std::fprintf(stderr, "progress %3.0f%%  t=%.4g s  steps=%ld  elapsed %.1f s\n", 100.0 * p.fraction, p.time_s, p.steps, el);
  }
  return !g_stop;
}

std::function<bool(const std::string&, int, int)> stage_progress(const std::string& job, bool show, const std::string& unit) {
  const auto t0 = std::chrono::steady_clock::now();
  return [job, show, unit, t0](const std::string& stage, int done, int total) {
    if (show)
      std::fprintf(stderr, "%s%s: %s%s%d of %d%s%s, %.1f s%s", tty() ? "\r" : "", job.c_str(), stage.c_str(), stage.empty() ? "" : ": ", done,
                   total, unit.empty() ? "" : " ", unit.c_str(), std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                   tty() ? "  " : "\n");
    return !g_stop;
  };
}

const char* end_of_progress(bool shown) { return shown && tty() ? "\n" : ""; }

}  // namespace crushlab::cli
