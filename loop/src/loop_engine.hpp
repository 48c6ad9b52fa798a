#pragma once
// The loop's engine (private to loop/src): its state and steps, defined over four files —
//   model_loop.cpp     the run: selection, outcome, loop.json
//   loop_engine.cpp    the model's runs (cached), its predictions with candidates, raw data measured
//   loop_material.cpp  the material conditions' virtual rock tests (cached)
//   loop_elements.cpp  the measured numbers, which are informative, the measured resolution floors
//   loop_design.cpp    which shot next: where an unidentifiable candidate's signature is largest
//   loop_verdict.cpp   the outcome: none, named, partial (and why) or unexplained
//   loop_fitted.cpp    the fitted model as a scenario file
//   loop_null.cpp      the statistics calibrated on null data (floors, p, false-find rate)
//   loop_joint.cpp     the joint calibration: a design of joint runs, an emulator, history-matching waves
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
#include "emulator.hpp"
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
  // The floors' paired runs when they take more seeds than the repeats (modes.*.floor_repeats).
  static constexpr const char* kFloorBase = "floor_base";
  static constexpr const char* kFloorReference = "floor_reference";
  bool extra_floor_seeds() const { return mode_.reference_scale > 0.0 && mode_.floor_seeds() > mode_.repeats; }
  static std::string config_key(const std::string& name, double theta);

  // loop_engine.cpp
  // One configuration of the model: the key its runs are kept by, its candidates' scenario overrides.
  struct RunConfig {
    std::string key;
    std::vector<std::string> overrides;  // besides the mode's resolution
    bool reference = false;              // at the reference resolution instead
    int repeats = 0;                     // seeds seed_base .. + repeats - 1; 0: the mode's repeats
  };
  int repeats_of(const RunConfig& rc) const { return rc.repeats > 0 ? rc.repeats : mode_.repeats; }
  RunConfig run_config(const std::string& name, double theta) const;  // one candidate at theta ("" : the base model)
  // Runs (or reads from the cache) the model for configurations at conditions `conds` (indices into
  // condition()), every repeat.
  void simulate(const std::vector<RunConfig>& configs, const std::string& stage, const std::vector<int>& conds);
  const MeasuredCondition& condition(int k) const;  // measured, then the design grid's
  // loop_material.cpp: the material conditions among `conds` (simulate() passes them on).
  void simulate_material(const std::vector<RunConfig>& configs, const std::string& stage, const std::vector<int>& conds);
  nlohmann::json rate_coverage() const;  // the SHPB tests' rates against the base model's rates at failure
  std::vector<detail::Shot> shots(const std::string& key, int k, const detail::PostParams& p) const;
  stats::Preds preds_of(const std::string& key, const detail::PostParams& p) const;
  stats::Preds preds(const std::vector<int>& set, const std::vector<double>& theta) const;  // memoised
  stats::Preds preds_uncached(const std::vector<int>& set, const std::vector<double>& theta) const;
  void measure_raw(MeasuredCondition& c) const;

  // loop_elements.cpp
  double floor_of(const stats::Elem& e, double value) const;
  double floor_without_correction(const stats::Elem& e, double value) const;
  // modes.*.resolution_correction: sets each number's correction from the base model's shots at the
  // mode's resolution (a) and the reference (b); loop.json's resolution_floors.correction.
  nlohmann::json apply_resolution_correction(const std::vector<std::vector<detail::Shot>>& a, const std::vector<std::vector<detail::Shot>>& b);
  // The model's predictions with the resolution correction added to their means (unchanged without one):
  // what is compared with the data. The emulator learns and is checked on the uncorrected runs.
  stats::Preds corrected(stats::Preds p) const;
  stats::CondElems elements_of(const MeasuredCondition& c) const;
  void build_elements();
  nlohmann::json measure_resolution_floors();
  // Per group, the resolution discrepancy beyond its noise with post-run effects `post` on both
  // resolutions' records (n: the numbers per group).
  std::array<double, stats::kGroups> resolution_discrepancy(const detail::PostParams& post, std::array<int, stats::kGroups>& n) const;
  // Every condition's base-model shots at the mode's resolution (a) and at the reference (b), with `post`.
  void resolution_shots(const detail::PostParams& post, std::vector<std::vector<detail::Shot>>& a, std::vector<std::vector<detail::Shot>>& b) const;
  // The discrepancy at the fit (Kennedy & O'Hagan 2001: the model's discrepancy in the likelihood where
  // the fit moves it): the adopted simulated effects run at both resolutions at their fitted values, the
  // post-run ones on both's records; floors raised where it exceeds the base's, the set refitted.
  nlohmann::json discrepancy_at_fit(select::Objective& obj, select::Step& last, int dof);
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
    nlohmann::json alternatives = nlohmann::json::array();   // candidates that fit as well as an adopted one
    nlohmann::json shifts = nlohmann::json::array();         // none: groups whose numbers sit coherently off
  };
  Verdict verdict(const std::vector<select::Step>& steps, const select::Space& space, double chi2_base, int dof, double p_base) const;
  nlohmann::json largest_residuals(const stats::Preds& after, int count) const;
  nlohmann::json coherent_shifts(const stats::Preds& p) const { return coherent_shifts(p, elems_); }
  nlohmann::json coherent_shifts(const stats::Preds& p, const std::vector<stats::CondElems>& elems) const;
  // The selection's targeted test (select::Decision::targeted) against a data set: the current set's
  // residual shows a coherent shift, the candidate's fit none.
  std::function<bool(const select::SetFit&, const select::SetFit&)> shift_removed_on(const std::vector<stats::CondElems>& data) const;
  // Per observable group, sqrt(n) x the mean z of its informative numbers (n: their count).
  std::array<double, stats::kGroups> shift_statistics(const stats::Preds& p, const std::vector<stats::CondElems>& elems, std::array<int, stats::kGroups>& n) const;

  // loop_null.cpp: the statistics calibrated on null data (scales every floor; returns loop.json's "null")
  std::vector<std::vector<std::vector<double>>> null_data_sets(int count) const;
  std::vector<stats::CondElems> with_data(const std::vector<std::vector<double>>& y, double floor_scale) const;
  struct NullCalibration {
    nlohmann::json json;
    double threshold = 0.0;  // the held-out chi2 drop that counts: min_improvement or the null sets' (1 - alpha) quantile
    bool targeted = false;   // the targeted test may adopt: its false finds measured on null sets, the whole rate within alpha + 2 se
  };
  // The shift statistic on the null sets `data` (floors as calibrated): shift_null_ set, loop.json's
  // "coherent_shift_null" returned.
  nlohmann::json calibrate_shifts(const stats::Preds& base, const std::vector<std::vector<stats::CondElems>>& data);
  NullCalibration calibrate_on_null(double chi2_observed, int dof,
                                    const std::function<std::vector<select::Step>(const std::vector<stats::CondElems>&)>& select_on);

  // loop_bootstrap.cpp: the adopted parameters' parametric-bootstrap intervals; per parameter (the
  // fit's order), loop.json's parameters.NAME.bootstrap.
  std::vector<nlohmann::json> bootstrap_intervals(const select::Space& space, const select::SetFit& fit) const;

  // loop_fitted.cpp: the fitted model as a scenario (fitted_scenario.yaml)
  std::vector<std::string> fitted_overrides(const select::SetFit& fit) const;
  std::string fitted_scenario(const select::SetFit& fit, const nlohmann::json& out) const;

  // loop_joint.cpp: the joint calibration (every candidate one parameter of an emulated model)
  struct JointPoint {
    std::vector<double> u, theta;  // in the unit cube of the ranges; the candidates' parameters
    std::string key;               // its runs
    int wave = 0;
  };
  std::vector<double> joint_theta(const std::vector<double>& u) const;
  std::vector<double> joint_unit(const std::vector<double>& theta) const;
  RunConfig joint_config(const std::vector<double>& theta) const;
  detail::PostParams joint_post(const std::vector<double>& theta) const;
  std::vector<RunConfig> joint_first_wave();  // the design (kept in joint_points_); the base model is its first point
  nlohmann::json joint_waves();               // the history-matching waves; loop.json's "joint"
  void fit_emulator();
  stats::Preds emulate(const std::vector<double>& u) const;
  double emulated_chi2(const std::vector<double>& u) const;
  double implausibility(const std::vector<double>& u) const;
  std::vector<std::vector<double>> wave_points(int wave, nlohmann::json& info) const;
  nlohmann::json coverage_of(const std::vector<stats::Preds>& predicted, size_t from) const;
  nlohmann::json loo_coverage() const;
  nlohmann::json worst_number(int k, size_t i, double z, double run, double emulated) const;
  // The model run at the fit against the emulator there; `keep`: where they disagree, the run joins the
  // design and the emulator is refitted.
  nlohmann::json joint_check(const select::SetFit& fit, int dof, bool keep);
  double fit_chi2_z(const stats::Preds& emulated, const stats::Preds& run) const;
  // The fitted nugget of condition k's number i (0 without emulators), in the output's units where the
  // emulated mean is `mean` (a log-scale emulator's nugget scales with it).
  double emulator_nugget(int k, size_t i, double mean) const;
  // Points predicted, then run and kept in the design as `wave`: their coverage (loop_joint.cpp).
  nlohmann::json predict_then_run(const std::vector<std::vector<double>>& us, int wave, const std::string& stage);
  nlohmann::json joint_validation();  // validation_points runs, predicted first, not trained on (loop_joint.cpp)
  // Sum over a condition's informative numbers of w log(1 + var_emulator / (sem_data^2 + floor^2)).
  static double emulator_penalty(const stats::Pred& p, const stats::CondElems& ce, const std::vector<size_t>& unit);  // over the unit's elements

  // model_loop.cpp
  struct Selection {
    stats::Preds base;               // the base model's predictions (emulated in a joint calibration)
    double chi2_base = 0.0;
    NullCalibration nc;
    std::vector<select::Step> steps;
    nlohmann::json discrepancy, fit_runs;
    int evaluations = 0;
  };
  select::Space selection_space() const;
  std::function<select::Residuals(const std::vector<int>&, const std::vector<double>&)> residuals_against(const std::vector<stats::CondElems>& data) const;
  Selection select_effects(select::Space& space, int dof);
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
  double threshold_ = 0.0;  // the held-out chi2 drop that counts (calibrated on null data)
  // The coherent-shift statistic's mean and spread per group over the null sets (calibrate_shifts);
  // n < 2: not calibrated (the independent normal then).
  std::array<Stat, stats::kGroups> shift_null_{};
  std::vector<JointPoint> joint_points_;
  std::vector<emu::Gp> gps_;      // per measured number: condition k's at gp_offset_[k] + i
  std::vector<int> gp_offset_;
  mutable std::map<std::string, stats::Preds> preds_memo_;  // preds() by set and parameters (the null sets revisit them)
  static constexpr size_t kPredsMemoMax = 200000;
  // shots(): a condition's kept records sieved, by configuration, condition and the parameters sieving
  // depends on (detail::sieve_key); emptied past kSievedMemoMax entries.
  mutable std::map<std::string, std::vector<sim::SieveAnalysis>> sieved_memo_;
  static constexpr size_t kSievedMemoMax = 50000;
};

}  // namespace crushlab::loop
