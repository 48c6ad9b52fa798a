#pragma once
// The loop's outputs (private to loop/src): loop.json, report.md, residuals.csv and the gnuplot
// plots (psd.png, observables.png) from the outcome and the predictions before and after.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "loop_stats.hpp"

namespace crushlab::loop {

struct LoopReport {
  const LoopOptions& opt_;
  const std::filesystem::path& model_;
  const LoopSettings& st_;
  const ModeSettings& mode_;
  const MeasuredData& data_;
  const std::vector<int>& all_;
  const std::vector<stats::CondElems>& elems_;
  const std::filesystem::path& cache_;
  void write(const nlohmann::json& out, const stats::Preds& before, const stats::Preds& after) const;
};

}  // namespace crushlab::loop
