// The subcommands, in the order `crushlab --help` lists them.
#include "command.hpp"

namespace crushlab::cli {

std::unique_ptr<Command> make_run_command(CLI::App& app);
std::unique_ptr<Command> make_campaign_command(CLI::App& app);
std::unique_ptr<Command> make_render_command(CLI::App& app);
std::unique_ptr<Command> make_calibrate_command(CLI::App& app);
std::unique_ptr<Command> make_size_command(CLI::App& app);
std::unique_ptr<Command> make_validate_command(CLI::App& app);
std::unique_ptr<Command> make_compare_command(CLI::App& app);
std::unique_ptr<Command> make_score_command(CLI::App& app);
std::unique_ptr<Command> make_loop_command(CLI::App& app);
std::unique_ptr<Command> make_synth_lab_command(CLI::App& app);
std::unique_ptr<Command> make_effects_command(CLI::App& app);
std::unique_ptr<Command> make_material_test_command(CLI::App& app);

std::vector<std::unique_ptr<Command>> make_commands(CLI::App& app) {
  std::vector<std::unique_ptr<Command>> c;
  c.push_back(make_run_command(app));
  c.push_back(make_campaign_command(app));
  c.push_back(make_render_command(app));
  c.push_back(make_calibrate_command(app));
  c.push_back(make_size_command(app));
  c.push_back(make_validate_command(app));
  c.push_back(make_compare_command(app));
  c.push_back(make_score_command(app));
  c.push_back(make_loop_command(app));
  c.push_back(make_synth_lab_command(app));
  c.push_back(make_effects_command(app));
  c.push_back(make_material_test_command(app));
  return c;
}

}  // namespace crushlab::cli
