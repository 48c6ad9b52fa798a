// The loop's fitted model as a scenario file (loop_engine.hpp): DIR/fitted_scenario.yaml, which
// `crushlab run`, `crushlab campaign --scenario` and `crushlab material-test --material` accept.
//
// It is the model scenario at its own resolution with the adopted simulated effects (and comminution,
// a scenario effect too) set to their fitted values — the overrides the loop's runs used —, resolved
// (paths absolute, as in a run directory's scenario.yaml). Provenance in comments: the measured data,
// the settings, the mode and the resolution the fit was made at, the outcome and its reason, each
// adopted parameter with its interval, and the measurement effects fitted, which describe the lab and
// enter no simulation.
#include <fmt/format.h>

#include <cmath>
#include <sstream>

#include "crushlab/sim/scenario/scenario.hpp"
#include "loop_engine.hpp"

namespace crushlab::loop {

namespace {

// One comment block: the text's words in lines of at most 100 characters, each prefixed with "# ".
std::string comment(const std::string& text) {
  std::string out, line, word;
  std::istringstream in(text);
  while (in >> word) {
    if (!line.empty() && line.size() + 1 + word.size() > 100) {
      out += "# " + line + "\n";
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
  }
  if (!line.empty()) out += "# " + line + "\n";
  return out;
}

}  // namespace

std::vector<std::string> Loop::fitted_overrides(const select::SetFit& fit) const {
  std::vector<std::string> names;
  std::vector<double> values;
  for (size_t j = 0; j < fit.set.size(); ++j)
    if (st_.candidates[fit.set[j]].simulated) names.push_back(st_.candidates[fit.set[j]].name), values.push_back(fit.theta[j]);
  std::vector<std::string> o = detail::set_overrides(st_, names, values);
  for (size_t j = 0; j < fit.set.size(); ++j) {
    const LoopCandidate& c = st_.candidates[fit.set[j]];
    if (!c.simulated && c.name == "comminution" && fit.theta[j] > 0.0) {  // a scenario effect too
      const sim::ComminutionEffect e = detail::candidate_post(st_, c.name, fit.theta[j]).comminution;
      o.push_back(fmt::format("effects.comminution={{threshold_j_kg: {:.17g}, energy_scale_j_kg: {:.17g}, t10: {:.17g}}}", e.threshold_j_kg, e.energy_scale_j_kg, e.t10));
    }
  }
  return o;
}

std::string Loop::fitted_scenario(const select::SetFit& fit, const nlohmann::json& out) const {
  const std::vector<std::string> overrides = fitted_overrides(fit);
  const sim::Scenario s = sim::load_scenario(model_, overrides, std::nullopt, false);
  std::string head = "# crushlab loop: the fitted model.\n";
  head += comment(fmt::format("Model: {}. Measured: {}. Settings: {}. Fitted in {} mode at resolution x{:g} ({} repeats per condition, seeds {}..{}); this file holds the model at its own resolution.",
                              model_.string(), data_.source_file, st_.source_file, out["mode"].get<std::string>(), mode_.resolution_scale, mode_.repeats,
                              mode_.seed_base, mode_.seed_base + mode_.repeats - 1));
  if (mode_.resolution_correction)
    head += comment(fmt::format("The fit compared the model corrected to resolution x{:g} (modes.{}.resolution_correction): its numbers at x{:g} carry that resolution's "
                                "discrepancy, which the fit took out.", mode_.reference_scale, out["mode"].get<std::string>(), mode_.resolution_scale));
  head += comment(fmt::format("Outcome: {}. {}", out["effect"].get<std::string>(), out["reason"].get<std::string>()));
  std::string sim_part, lab_part;
  for (size_t j = 0; j < fit.set.size(); ++j) {
    const LoopCandidate& c = st_.candidates[fit.set[j]];
    const select::Interval& iv = fit.intervals[j];
    const std::string line = fmt::format("{} {} = {:.6g} {} (chi2 + 1 interval {:.6g} .. {:.6g}{})", c.name, c.parameter, fit.theta[j], c.unit, iv.lo, iv.hi,
                                         out["parameters"][c.parameter].value("at_bound", false) ? ", at its range's bound" : "");
    std::string& part = (c.simulated || c.name == "comminution") ? sim_part : lab_part;
    part += (part.empty() ? "" : "; ") + line;
  }
  head += comment(sim_part.empty() ? "No simulated effect adopted: the model as given." : "In this file (effects): " + sim_part + ".");
  if (!lab_part.empty()) head += comment("Measurement effects fitted (the lab's chain; they enter no simulation): " + lab_part + ".");
  if (!overrides.empty()) head += comment(fmt::format("Overrides applied to the model: {}.", fmt::join(overrides, " ")));
  return head + s.resolved_yaml;
}

}  // namespace crushlab::loop
