#include "loop_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <map>

#include "crushlab/core/atomic_write.hpp"
#include "crushlab/core/gnuplot.hpp"

namespace crushlab::loop {

namespace fs = std::filesystem;
using namespace stats;

namespace {

// The joint calibration's emulator in report.md: its coverage on the three checks, and the validation
// points with numbers outside the 95 % intervals (each one's worst number named).
std::string emulator_paragraph(const nlohmann::json& joint) {
  std::vector<std::string> checks;
  auto share = [&](const nlohmann::json& c, const std::string& of) {
    if (c.value("numbers", 0) > 0) checks.push_back(fmt::format("{:.0f} % of {} {}", 100.0 * c["coverage_95"].get<double>(), c["numbers"].get<int>(), of));
  };
  share(joint["leave_one_out"], "leave-one-out values");
  share(joint["held_out"], "numbers of the waves' runs (predicted before they ran)");
  const nlohmann::json& v = joint["validation"];
  if (v.value("points", 0) > 0) share(v, fmt::format("numbers at {} validation points never trained on", v["points"].get<int>()));
  std::string md = fmt::format("Emulator ({} configurations): ", joint["configurations"].get<int>());
  if (checks.empty()) return md + "no numbers to check its 95 % intervals on.\n\n";
  md += "its 95 % intervals cover " + fmt::format("{}", fmt::join(checks, ", ")) + " (90-99 % expected)";
  std::string misses;
  for (const auto& q : v.value("each_point", nlohmann::json::array())) {
    if (q["within_95"] == q["numbers"]) continue;
    std::string theta;
    for (size_t j = 0; j < q["theta"].size(); ++j)
      theta += fmt::format("{}{} {:.3g}", j == 0 ? "" : ", ", joint["parameters"][j]["name"].get<std::string>(), q["theta"][j].get<double>());
    const nlohmann::json& w = q["worst"];
    const std::string which = w.contains("test") ? " " + w["test"].get<std::string>() : w.contains("class_mm") ? fmt::format(" {:g} mm", w["class_mm"].get<double>()) : "";
    misses += fmt::format("{}({}): {} of {} outside, worst {}{} in {} at z {:+.1f}", misses.empty() ? "" : "; ", theta, q["numbers"].get<int>() - q["within_95"].get<int>(),
                          q["numbers"].get<int>(), w["observable"].get<std::string>(), which, w["condition"].get<std::string>(), w["z"].get<double>());
  }
  if (!misses.empty()) md += ". Validation points with numbers outside: " + misses + " (`loop.json` → `joint.validation.each_point`)";
  return md + ".\n\n";
}

}  // namespace

void LoopReport::write(const nlohmann::json& out, const Preds& before, const Preds& after) const {
  const fs::path plots = opt_.out_dir / "plots";
  fs::create_directories(plots);
  // Cumulative passing per condition (error bars: the classes' standard errors combined in quadrature).
  std::string gp = "set terminal pngcairo size 1400,900 font ',10' noenhanced\nset output 'psd.png'\n";
  const int n = static_cast<int>(all_.size()), cols = n <= 2 ? n : (n <= 4 ? 2 : (n <= 6 ? 3 : 4)), rows = (n + cols - 1) / cols;
  gp += fmt::format("set multiplot layout {},{} title 'Measured and model PSD, before and after ({})'\nset logscale x\nset grid\nset key bottom right\n"
                    "set xlabel 'sieve (mm)'\nset ylabel 'cumulative passing'\nset yrange [0:1.05]\n",
                    rows, cols, out["effect"].get<std::string>());
  bool any_psd = false;
  for (int k : all_) {
    const auto& c = data_.conditions[k];
    if (c.retained_fraction.empty()) continue;
    any_psd = true;
    const std::vector<double> series = detail::sieve_series(c);
    std::string dat = "# sieve_mm measured measured_err before after\n";
    // Passing sieve j sums the classes below it, or 1 minus those above: the classes' standard errors in
    // quadrature over the shorter side (they are anti-correlated: the fractions sum to 1).
    double pm = 1.0, pb = 1.0, pa = 1.0, total_var = 0.0, var_above = 0.0;
    for (const auto& w : c.retained_fraction) total_var += w.sem() * w.sem();
    for (size_t j = 0; j + 1 < series.size(); ++j) {
      double wb = 0.0, wa = 0.0;
      bool inside = false;  // inside a merged class: no point at this sieve
      for (size_t i = 0; i < elems_[k].elems.size(); ++i) {
        const Elem& e = elems_[k].elems[i];
        if (e.group != kPsd) continue;
        if (e.cls_last == static_cast<int>(j)) wb = before[k].mean[i], wa = after[k].mean[i];
        if (e.cls <= static_cast<int>(j) && static_cast<int>(j) < e.cls_last) inside = true;
      }
      pm -= c.retained_fraction[j].mean;
      pb -= wb;
      pa -= wa;
      var_above += c.retained_fraction[j].sem() * c.retained_fraction[j].sem();
      const double var = std::min(var_above, std::max(0.0, total_var - var_above));
      if (series[j] < 1.5 * 1e3 * c.diameter_m && !inside)
        dat += fmt::format("{} {} {} {} {}\n", series[j], std::max(pm, 0.0), std::sqrt(var), std::max(pb, 0.0), std::max(pa, 0.0));
    }
    const std::string file = fmt::format("psd_{}.dat", c.name);
    write_file_atomic(plots / file, dat);
    gp += fmt::format("set title '{}: D = {:g} mm, v = {:g} m/s'\nplot '{}' using 1:2:3 with yerrorbars pt 7 lc rgb 'black' title 'measured', "
                      "'' using 1:4 with linespoints lw 2 lc rgb '#d62728' title 'model before', '' using 1:5 with linespoints lw 2 lc rgb '#1f77b4' title 'model after'\n",
                      c.name, 1e3 * c.diameter_m, c.speed_m_s, file);
  }
  gp += "unset multiplot\n";
  // Scalar observables: one panel per observable, conditions along x.
  std::string gs = "set terminal pngcairo size 1400,900 font ',10' noenhanced\nset output 'observables.png'\n";
  std::vector<int> present;
  for (int g = kPieces; g < kDynamic; ++g)  // dynamic strengths: their own plot against strain rate
    for (int k : all_)
      for (const auto& e : elems_[k].elems)
        if (e.group == g && std::find(present.begin(), present.end(), g) == present.end()) present.push_back(g);
  const int m = static_cast<int>(present.size()), mc = m <= 2 ? std::max(m, 1) : (m <= 4 ? 2 : 3), mr = (std::max(m, 1) + mc - 1) / mc;
  gs += fmt::format("set multiplot layout {},{} title 'Measured and model, before and after ({})'\nset grid\nset key outside top center horizontal\nset xtics rotate by -30\n", mr, mc,
                    out["effect"].get<std::string>());
  for (int g : present) {
    std::string dat = "# index measured err before before_err after after_err name\n";
    for (int k : all_)
      for (size_t i = 0; i < elems_[k].elems.size(); ++i) {
        const Elem& e = elems_[k].elems[i];
        if (e.group != g) continue;
        dat += fmt::format("{} {} {} {} {} {} {} {}\n", k, e.data_mean, e.data_sem, before[k].mean[i], before[k].sem[i], after[k].mean[i], after[k].sem[i],
                           data_.conditions[k].name);
      }
    const std::string file = fmt::format("{}.dat", kGroupName[g]);
    write_file_atomic(plots / file, dat);
    gs += fmt::format("set title '{}'\nset xrange [-0.5:{}]\nplot '{}' using 1:2:3:xtic(8) with yerrorbars pt 7 ps 1.2 lc rgb 'black' title 'measured', "
                      "'' using ($1-0.15):4:5 with yerrorbars pt 5 lc rgb '#d62728' title 'model before', '' using ($1+0.15):6:7 with yerrorbars pt 9 lc rgb '#1f77b4' title 'model after'\n",
                      kGroupName[g], n - 0.5, file);
  }
  gs += "unset multiplot\n";
  // Dynamic strengths against strain rate: measured with their errors, the model before and after.
  std::string dyn;
  for (int k : all_)
    for (size_t i = 0; i < elems_[k].elems.size(); ++i) {
      const Elem& e = elems_[k].elems[i];
      if (e.group != kDynamic) continue;
      dyn += fmt::format("{} {} {} {} {} {} {} {}\n", e.at_rate_s, data_.conditions[k].dynamic_strength[e.cls].strain_rate_sd_s, e.data_mean, e.data_sem, before[k].mean[i],
                         before[k].sem[i], after[k].mean[i], after[k].sem[i]);
    }
  if (!dyn.empty()) {
    write_file_atomic(plots / "dynamic_strength.dat", "# strain_rate_s rate_sd measured err before before_err after after_err\n" + dyn);
    write_file_atomic(plots / "dynamic_strength.gp",
                      fmt::format("set terminal pngcairo size 900,600 font ',10' noenhanced\nset output 'dynamic_strength.png'\nset logscale x\nset grid\nset key left top\n"
                                  "set xlabel 'strain rate at failure (1/s)'\nset ylabel 'dynamic strength (MPa)'\nset title 'Dynamic strength, measured and model ({})'\n"
                                  "plot 'dynamic_strength.dat' using 1:3:2:4 with xyerrorbars pt 7 lc rgb 'black' title 'measured', "
                                  "'' using 1:5:6 with yerrorbars pt 5 lc rgb '#d62728' title 'model before', '' using 1:7:8 with yerrorbars pt 9 lc rgb '#1f77b4' title 'model after'\n",
                                  out["effect"].get<std::string>()));
  }
  if (any_psd) write_file_atomic(plots / "psd.gp", gp);
  if (m > 0) write_file_atomic(plots / "observables.gp", gs);
  std::vector<std::string> pngs;
  for (const char* name : {"psd", "observables", "dynamic_strength"}) {
    if (!fs::exists(plots / (std::string(name) + ".gp"))) continue;
    if (core::draw_gnuplot(plots, name)) pngs.push_back(std::string("plots/") + name + ".png");
  }
  std::string csv = "condition,diameter_m,speed_m_s,observable,sieve_mm,measured,measured_sem,model_before,model_before_sem,model_after,model_after_sem,z_before,z_after,informative\n";
  for (const auto& c : out["conditions"])
    for (const auto& o : c["observables"])
      csv += fmt::format("{},{},{},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.4f},{:.4f},{}\n", c["name"].get<std::string>(),
                         c.contains("material_tests") ? "" : fmt::format("{:g}", c["diameter_m"].get<double>()),
                         c.contains("material_tests") ? "" : fmt::format("{:g}", c["speed_m_s"].get<double>()), o["observable"].get<std::string>(), o["class"].is_null() ? "" : fmt::format("{:g}", o["class"].get<double>()),
                         o["measured"].get<double>(), o["measured_sem"].get<double>(), o["model_before"].get<double>(), o["model_before_sem"].get<double>(),
                         o["model_after"].get<double>(), o["model_after_sem"].get<double>(), o["z_before"].get<double>(), o["z_after"].get<double>(), o["informative"].get<bool>() ? 1 : 0);
  write_file_atomic(opt_.out_dir / "residuals.csv", csv);
  nlohmann::json j = out;
  j["plots"] = pngs;
  j["table"] = "residuals.csv";
  write_json_atomic(opt_.out_dir / "loop.json", j);

  std::string md = fmt::format("# Model-measurement loop: {}\n\nMeasured: `{}`; model: `{}` ({} mode: resolution x{:g}, {} repeats per condition, seeds {}..{}).\n\n",
                               out["effect"].get<std::string>(), data_.source_file, model_.string(), out["mode"].get<std::string>(), mode_.resolution_scale,
                               mode_.repeats, mode_.seed_base, mode_.seed_base + mode_.repeats - 1);
  md += fmt::format("**Outcome: {}.** {}.\n\n| | error (sqrt(chi2/N), N = {} informative numbers of {}) |\n|---|---|\n| before | {:.3f} |\n| after (in sample) | {:.3f} |\n| after (held out) | {:.3f} |\n\n",
                    out["effect"].get<std::string>(), out["reason"].get<std::string>(), out["dof"].get<int>(), out["numbers"]["measured"].get<int>(),
                    out["error_before"].get<double>(), out["error_after"].get<double>(), out["error_after_held_out"].get<double>());
  if (out["numbers"]["dropped"].get<size_t>() > 0) {
    std::map<std::string, int> why;
    for (const auto& d : out["numbers"]["dropped_numbers"]) ++why[d["why"].get<std::string>()];
    md += fmt::format("Not counted in N ({} numbers, listed in `loop.json` → `numbers`):", out["numbers"]["dropped"].get<size_t>());
    for (const auto& [w, k] : why) md += fmt::format(" {} {};", k, w);
    md += "\n\n";
  }
  if (!out["shpb_rates"]["extrapolated"].empty()) {
    md += "SHPB tests beyond the model's rates at failure (their strengths extrapolated along the model's log-linear trend in rate; more rates in the shpb test would cover them):";
    for (const auto& x : out["shpb_rates"]["extrapolated"])
      md += fmt::format(" {} at {:g} /s (the model's {:.3g}..{:.3g} /s);", x["test"].get<std::string>(), x["strain_rate_s"].get<double>(),
                        x["model_rates_at_failure_s"][0].get<double>(), x["model_rates_at_failure_s"][1].get<double>());
    md += "\n\n";
  }
  if (out["resolution_floors"].contains("correction")) {
    md += fmt::format("Resolution corrected (Kennedy & O'Hagan 2000: the base model at x{:g} against x{:g}, {} paired seeds; each number's model mean + the difference, "
                      "its standard error beside the settings' floor; no resolution floor applied). Correction / its sem, mean square per group:",
                      out["resolution_floors"]["resolution_scale"].get<double>(), out["resolution_floors"]["reference_scale"].get<double>(),
                      out["resolution_floors"]["seeds"].get<int>());
    for (const auto& [g, v] : out["resolution_floors"]["correction"]["groups"].items()) md += fmt::format(" {} {:.3g};", g, v["mean_z2"].get<double>());
    md += "\n\n";
  } else if (out["resolution_floors"].value("measured", false)) {
    md += fmt::format("Resolution floors measured (the base model at x{:g} against x{:g}; each number's floor is the larger of this and the settings' floor):",
                      out["resolution_floors"]["resolution_scale"].get<double>(), out["resolution_floors"]["reference_scale"].get<double>());
    for (const auto& [g, v] : out["resolution_floors"]["groups"].items())
      md += fmt::format(" {} {:.3g}{};", g, v["floor"].get<double>(), v["relative"].get<bool>() ? " (relative)" : "");
    md += "\n\n";
  }
  if (out["null"].value("calibrated", false)) {
    const nlohmann::json& nc = out["null"];
    md += fmt::format("Statistics calibrated on {} null data sets ({}): every floor x {:.3g} ({}); the base chi2's p among them {:.3g} (Wilson-Hilferty {:.3g})",
                      nc["floor_sets"].get<int>(), nc["lab"].get<std::string>(), nc["floor_scale"].get<double>(), nc["floor_scale_note"].get<std::string>(),
                      nc["p_calibrated"].get<double>(), nc["p_wilson_hilferty"].get<double>());
    if (nc.contains("threshold"))
      md += fmt::format("; the held-out chi2 drop that counts {:.3g} ({}); false finds on {} null sets: {} at {:g}, {} at {:.3g}", nc["threshold"].get<double>(),
                        nc["threshold_note"].get<std::string>(), nc["decision_sets"].get<int>(), nc["at_min_improvement"]["false_finds"].get<int>(),
                        nc["at_min_improvement"]["threshold"].get<double>(), nc["at_threshold"]["false_finds"].get<int>(), nc["threshold"].get<double>());
    md += ".\n\n";
  }
  if (out.contains("joint")) md += emulator_paragraph(out["joint"]);
  auto range = [](const nlohmann::json& p) {
    std::string r = fmt::format("{:.4g} .. {:.4g}", p["lo"].get<double>(), p["hi"].get<double>());
    if (!p["identifiable"].get<bool>())
      r += fmt::format(", not identifiable: chi2 flat on [{:.4g}, {:.4g}]", p["flat_range"][0].get<double>(), p["flat_range"][1].get<double>());
    if (p.contains("at_range_limit")) r += " (reaches the range limit)";
    return r;
  };
  for (const auto& [name, p] : out["parameters"].items()) {
    md += fmt::format("Fitted `{}` = {:.4g} {} ({}: {})", name, p["value"].get<double>(), p["unit"].get<std::string>(), p["interval"].get<std::string>(), range(p));
    if (p.contains("bootstrap")) {
      const nlohmann::json& b = p["bootstrap"];
      md += fmt::format("; parametric bootstrap 95 %: {:.4g} .. {:.4g} ({} sets; {:.0f} and {:.0f} % of them at the range's lower and upper limits)",
                        b["lo_95"].get<double>(), b["hi_95"].get<double>(), b["sets"].get<int>(), 100.0 * b["at_range_limits_share"][0].get<double>(),
                        100.0 * b["at_range_limits_share"][1].get<double>());
      if (b.contains("note")) md += "; " + b["note"].get<std::string>();
    }
    md += ".\n\n";
  }
  md += "## Steps (forward selection: adopt the best candidate while it lowers the held-out chi2 by more than the threshold, or removes a coherent shift and lowers it by more than its parameter's cost)\n\n"
        "| step | added | effects | parameters | error in sample | error held out | p (in sample, N - k) | p (held out) |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& st : out["steps"]) {
    std::string ps;
    for (const auto& [k, v] : st["parameters"].items()) ps += fmt::format("{}{} = {:.4g}", ps.empty() ? "" : ", ", k, v.get<double>());
    std::string ef;
    for (const auto& e : st["effects"]) ef += (ef.empty() ? "" : " + ") + e.get<std::string>();
    md += fmt::format("| {} | {} | {} | {} | {:.3f} | {:.3f} | {:.3g} | {:.3g} |\n", st["step"].get<int>(),
                      st["added"].get<std::string>() + (st.value("adopted_by", "").rfind("coherent", 0) == 0 ? " (on the coherent shift)" : ""), ef.empty() ? "-" : ef,
                      ps.empty() ? "-" : ps, st["error_in_sample"].get<double>(), st["error_held_out"].get<double>(), st["p"].get<double>(),
                      st["p_held_out"].get<double>());
  }
  md += "\n## Candidates on the base model (by the share of the residual their signature explains)\n\n"
        "| candidate | share | fitted parameter (chi2 + 1 interval) | error in sample | error held out | largest signature (chi2) | note |\n|---|---|---|---|---|---|---|\n";
  for (const auto& c : out["candidates"]) {
    const std::string sig = fmt::format("{:.1f}{}", c["largest_signature_chi2"].get<double>(),
                                        !c.value("acts_alone", true)                       ? " (acts only beside another candidate)"
                                        : c["identifiable_at_these_conditions"].get<bool>() ? ""
                                                                                            : " (below the threshold: not identifiable at these conditions)");
    if (c["fitted"].get<bool>()) {
      const auto& p = c["parameters"][c["parameter"].get<std::string>()];
      md += fmt::format("| {} | {:.2f} | {} = {:.4g} {} ({}) | {:.3f} | {:.3f} | {} | {} |\n", c["name"].get<std::string>(), c["residual_share"].get<double>(),
                        c["parameter"].get<std::string>(), p["value"].get<double>(), c["unit"].get<std::string>(), range(p), c["error_in_sample"].get<double>(),
                        c["error_held_out"].get<double>(), sig, c["note"].get<std::string>());
    } else {
      md += fmt::format("| {} | {:.2f} | - | | | {} | {} |\n", c["name"].get<std::string>(), c["residual_share"].get<double>(), sig, c["note"].get<std::string>());
    }
  }
  md += "\n## Conditions\n\n| condition | D (mm) | v (m/s) | chi2 before | chi2 after | measured numbers |\n|---|---|---|---|---|---|\n";
  for (const auto& c : out["conditions"])
    md += fmt::format("| {} | {} | {} | {:.2f} | {:.2f} | {} |\n", c["name"].get<std::string>(),
                      c.contains("material_tests") ? "rock tests" : fmt::format("{:g}", 1e3 * c["diameter_m"].get<double>()),
                      c.contains("material_tests") ? "-" : fmt::format("{:g}", c["speed_m_s"].get<double>()), c["chi2_before"].get<double>(), c["chi2_after"].get<double>(),
                      c["dof"].get<int>());
  md += "\n";
  for (const auto& p : pngs) md += fmt::format("![{}]({})\n\n", p, p);
  md += "Every measured number with the model before and after and its z: `residuals.csv`.\n\n";
  md += fmt::format("Runs: {} simulated or read from the cache (`{}`); wall time {:.1f} s on {} thread(s) x {} rank(s).\n", out["runs"]["simulated_or_cached"].get<int>(),
                    cache_.string(), out["performance"]["wall_s"].get<double>(), opt_.threads, opt_.mpi_size);
  write_file_atomic(opt_.out_dir / "report.md", md);
}

}  // namespace crushlab::loop
