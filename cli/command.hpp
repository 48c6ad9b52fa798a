#pragma once
// The command line: one class per subcommand (one file each, cli/cmd_*.cpp). A command registers its
// options on construction and, when parsed, calls one library function and prints one summary line.
#include <CLI/CLI.hpp>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "crushlab/sim/engine/run.hpp"
#include "mpi_gather.hpp"

namespace crushlab::cli {

class Command {
 public:
  virtual ~Command() = default;
  bool parsed() const { return app_ != nullptr && app_->parsed(); }
  // Runs the parsed command; returns the exit code. Library errors propagate (main prints them).
  virtual int run(const Mpi& mpi) = 0;

 protected:
  CLI::App* app_ = nullptr;
};

// Every subcommand, in the order `crushlab --help` lists them.
std::vector<std::unique_ptr<Command>> make_commands(CLI::App& app);

// --- shared by the commands (cli/common.cpp) ---

// Installs SIGINT/SIGTERM handlers: a running job then stops and is marked interrupted.
void stop_on_signals();
bool stop_requested();   // a SIGINT/SIGTERM arrived
bool isatty_stderr();

int threads_or_default(int threads);
std::string asset(const std::string& rel);  // a file under the project's assets/

// A progress bar for runs on a terminal, plain lines every 10 % otherwise; returns false to stop.
class RunProgressBar {
 public:
  explicit RunProgressBar(bool quiet);
  bool operator()(const sim::RunProgress& p);

 private:
  bool quiet_, tty_;
  int last_decile_ = -1;
  double last_draw_ = -1.0;
  std::chrono::steady_clock::time_point start_;
};

// Progress of a job in stages ("loop: base: 12 of 40 runs on this rank, 3.1 s"); `unit` names what is
// counted. Returns false to stop.
std::function<bool(const std::string& stage, int done, int total)> stage_progress(const std::string& job, bool show,
                                                                               const std::string& unit = "runs on this rank");

// Ends a progress line that was redrawn in place before the summary line is printed.
const char* end_of_progress(bool shown);

}  // namespace crushlab::cli
