#pragma once
// The loop's engine (private to loop/src): its state and steps, defined over four files —
//   model_loop.cpp     the run: selection, outcome, loop.json
//   loop_engine.cpp    the model's runs (cached), its predictions with candidates, raw data measured
//   loop_material.cpp  the material conditions' virtual rock tests (cached)
//   loop_elements.cpp  the measured numbers, which are informative, the measured resolution floors
//   loop_design.cpp    which shot next: where an unidentifiable candidate's signature is largest
//   loop_verdict.cpp   the outcome: none, named, partial (and why) or unexplained
//   loop_fitted.cpp    the fitted model as a scenario file
#include <array>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "crushlab/loop/model_loop.hpp"
#include "crushlab/sim/analysis/comminution.hpp"
#include "crushlab/sim/particle/pack_cache.hpp"
#include "loop_model.hpp"
#include "loop_select.hpp"
#include "loop_stats.hpp"

namespace crushlab::loop {

class Loop {
 public:
  explicit Loop(const LoopOptions& opt);
  nlohmann::json run();

 private:
  using Err = std::function<double(double)>;
  static constexpr const char* kReference = "reference";  // the base model at the mode's reference resolution
  static std::string config_key(const std::string& name, double theta);

  // loop_engine.cpp
  // Runs (or reads from the cache) the model for candidate configurations at conditions `conds`
  // (indices into condition(); default the measured ones), every repeat.
  void simulate(const std::vector<std::pair<std::string, double>>& configs, const std::string& stage, const std::vector<int>& conds);
  const MeasuredCondition& condition(int k) const;  // measured, then the design grid's
  // loop_material.cpp: the material conditions among `conds` (simulate() passes them on).
  void simulate_material(const std::vector<std::pair<std::string, double>>& configs, const std::string& stage, const std::vector<int>& conds);
  std::vector<detail::Shot> shots(const std::string& key, int k, const detail::PostParams& p) const;
  stats::Preds preds_of(const std::string& key, const detail::PostParams& p) const;
  stats::Preds preds(const std::vector<int>& set, const std::vector<double>& theta) const;
  void measure_raw(MeasuredCondition& c) const;

  // loop_elements.cpp
  stats::CondElems elements_of(const MeasuredCondition& c) const;
  void build_elements();
  nlohmann::json measure_resolution_floors();
  void mark_informative();
  int informative_count() const;
  nlohmann::json numbers_json() const;

  // loop_design.cpp
  nlohmann::json next_shots(const std::vector<int>& cands);

  // loop_verdict.cpp
  struct Verdict {
    std::string outcome, reason;                     // none | the adopted effects "a+b" | partial | unexplained
    std::vector<std::string> adopted, partial_reasons, discrepancies;
    std::vector<bool> at_bound;                      // per adopted parameter
    nlohmann::json largest_after = nlohmann::json::array();  // the largest remaining residuals
  };
  Verdict verdict(const std::vector<select::Step>& steps, const select::Space& space, double chi2_base, int dof) const;
  nlohmann::json largest_residuals(const stats::Preds& after, int count) const;

  // loop_fitted.cpp: the fitted model as a scenario (fitted_scenario.yaml)
  std::vector<std::string> fitted_overrides(const select::SetFit& fit) const;
  std::string fitted_scenario(const select::SetFit& fit, const nlohmann::json& out) const;

  // model_loop.cpp
  nlohmann::json header_json() const;
  nlohmann::json interval_json(const select::Interval& iv) const;
  nlohmann::json parameter_json(const select::SetFit& f, size_t j, const select::Interval& iv) const;
  nlohmann::json step_json(const select::Step& s, int index, const Err& err) const;
  nlohmann::json candidate_json(const select::Try& t, double signature, const Err& err) const;
  nlohmann::json condition_json(int k, const stats::Pred& before, const stats::Pred& after) const;

  LoopOptions opt_;
  std::filesystem::path model_, cache_;
  sim::PackCache packs_;  // packed particles and specimens, shared by every run of the loop
  LoopSettings st_;
  ModeSettings mode_;
  MeasuredData data_;
  std::vector<MeasuredCondition> design_;  // the design grid's conditions (no measurements)
  std::vector<std::string> resolution_, reference_;
  double sub_diameter_min_mm_ = 0.0, sub_diameter_max_mm_ = 0.0;  // the model's sub-spheres at its resolution
  std::array<double, stats::kGroups> resolution_floor_{};  // measured (relative for stats::relative_group)
  std::vector<int> all_;
  std::vector<stats::CondElems> elems_;
  std::map<std::string, std::vector<std::vector<sim::BreakageRecord>>> records_;  // config -> [condition][repeat]
  std::map<std::string, std::vector<std::vector<detail::Shot>>> material_;        // config -> [condition][repeat]: material conditions' tests
  int runs_done_ = 0;
};

}  // namespace crushlab::loop
