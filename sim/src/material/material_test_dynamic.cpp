// The shpb test's series (material_test.hpp): the specimen at each nominal strain rate, at the static
// reference rate, the same again without the material's rate law (the model's own inertial rate
// effect), and the measured strengths near each rate; shpb.csv, shpb.png and summary["shpb"].
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <utility>

#include "crushlab/core/atomic_write.hpp"
#include "crushlab/core/error.hpp"
#include "crushlab/core/gnuplot.hpp"
#include "crushlab/sim/material/material_test.hpp"
#include "crushlab/sim/particle/pack_cache.hpp"

namespace crushlab::sim {

namespace {

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  size_t start = 0;
  for (;;) {
    const size_t comma = line.find(',', start);
    out.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

double number_field(const std::string& f, const std::string& file, int line, const std::string& column, bool required) {
  if (f.empty()) {
    if (required) throw InputError(file, line, column, "expected a number, the field is empty");
    return 0.0;
  }
  double v = 0.0;
  const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
  if (ec != std::errc() || end != f.data() + f.size() || !std::isfinite(v)) throw InputError(file, line, column, fmt::format("expected a number, got '{}'", f));
  return v;
}

// Mean and sample standard deviation (0 for one value) of a non-empty list.
std::pair<double, double> mean_sd(const std::vector<double>& v) {
  double m = 0.0, q = 0.0;
  for (double x : v) m += x / v.size();
  for (double x : v) q += (x - m) * (x - m);
  return {m, v.size() > 1 ? std::sqrt(q / (v.size() - 1)) : 0.0};
}

// The measured tests within a factor 1.5 of a rate, and the log-linear fit of every SHPB strength,
// sigma = A + B log10(eps_dot) (least squares), at the rate.
nlohmann::json measured_near(const std::vector<MeasuredStrength>& data, double rate_s) {
  std::vector<double> near;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (const auto& d : data) {
    if (d.method != "SHPB" || !d.failed) continue;
    const double x = std::log10(d.strain_rate_s);
    sx += x; sy += d.strength_pa; sxx += x * x; sxy += x * d.strength_pa; ++n;
    if (d.strain_rate_s >= rate_s / 1.5 && d.strain_rate_s <= rate_s * 1.5) near.push_back(d.strength_pa);
  }
  nlohmann::json j = {{"tests_within_factor_1_5", near.size()}};
  if (!near.empty()) {
    const auto [m, sd] = mean_sd(near);
    j["mean_strength_pa"] = m;
    j["sd_strength_pa"] = sd;
  }
  if (n >= 2 && n * sxx - sx * sx > 0.0) {
    const double b = (n * sxy - sx * sy) / (n * sxx - sx * sx), a = (sy - b * sx) / n;
    j["log_linear_fit_pa"] = a + b * std::log10(rate_s);
    j["fit"] = fmt::format("sigma = {:.4g} + {:.4g} log10(eps_dot) MPa over {} SHPB tests", 1e-6 * a, 1e-6 * b, n);
  }
  return j;
}

nlohmann::json measured_static(const std::vector<MeasuredStrength>& data) {
  std::vector<double> s;
  for (const auto& d : data)
    if (d.method == "UCS" && d.failed) s.push_back(d.strength_pa);
  if (s.empty()) return nullptr;
  const auto [m, sd] = mean_sd(s);
  return {{"tests", s.size()}, {"mean_strength_pa", m}, {"sd_strength_pa", sd}};
}

std::string rate_label(double rate_s) { return fmt::format("{:g}_s", rate_s); }

}  // namespace

std::vector<MeasuredStrength> read_measured_strengths(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path);
  if (!in) throw InputError(file, 0, "", "expected a readable measured strength table (CSV)");
  std::string line;
  if (!std::getline(in, line)) throw InputError(file, 1, "", "expected a header line");
  const std::vector<std::string> header = split_csv(line);
  std::map<std::string, size_t> col;
  for (size_t k = 0; k < header.size(); ++k) col[header[k]] = k;
  for (const char* need : {"test", "method", "strength_mpa", "strength_sd_mpa", "strain_rate_s", "strain_rate_sd_s", "failed"})
    if (!col.count(need)) throw InputError(file, 1, need, "expected this column in the header");
  std::vector<MeasuredStrength> out;
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    const std::vector<std::string> f = split_csv(line);
    if (f.size() != header.size()) throw InputError(file, lineno, "", fmt::format("expected {} comma-separated fields, found {}", header.size(), f.size()));
    for (size_t k = 0; k < f.size(); ++k)  // every other column holds a number or nothing: junk is refused, not skipped
      if (header[k] != "test" && header[k] != "method" && header[k] != "failed") number_field(f[k], file, lineno, header[k], false);
    MeasuredStrength m;
    m.test = f[col["test"]];
    m.method = f[col["method"]];
    if (m.method != "UCS" && m.method != "SHPB") throw InputError(file, lineno, "method", fmt::format("expected UCS or SHPB, got '{}'", m.method));
    m.strength_pa = 1e6 * number_field(f[col["strength_mpa"]], file, lineno, "strength_mpa", true);
    m.strength_sd_pa = 1e6 * number_field(f[col["strength_sd_mpa"]], file, lineno, "strength_sd_mpa", false);
    m.strain_rate_s = number_field(f[col["strain_rate_s"]], file, lineno, "strain_rate_s", true);
    m.strain_rate_sd_s = number_field(f[col["strain_rate_sd_s"]], file, lineno, "strain_rate_sd_s", false);
    if (!(m.strength_pa > 0.0)) throw InputError(file, lineno, "strength_mpa", "expected a strength > 0");
    if (!(m.strain_rate_s > 0.0)) throw InputError(file, lineno, "strain_rate_s", "expected a strain rate > 0");
    const std::string& failed = f[col["failed"]];
    if (failed != "Y" && failed != "N") throw InputError(file, lineno, "failed", fmt::format("expected Y or N, got '{}'", failed));
    m.failed = failed == "Y";
    out.push_back(m);
  }
  if (out.empty()) throw InputError(file, 2, "", "expected at least one test row");
  return out;
}

void run_shpb_series(const MaterialTestSpec& t, const MaterialTestOptions& opt, MaterialTestResult& res) {
  PackCache packs;  // one specimen for every run
  const bool has_rate_law = t.material.effects.rate_strength.on;
  const Scenario base = material_test_scenario(t, t.platen_speed_m_s, &packs);
  Scenario base_off = base;
  base_off.effects.rate_strength.on = false;
  const int runs = (1 + static_cast<int>(t.strain_rates_s.size())) * (has_rate_law ? 2 : 1);
  int pass = 0;
  // The rate law lives in the scenario's effects (base_off without it); the spec holds only the loading.
  // The static reference stands for the lab's quasi-static test (static_physical_rate_s, if given).
  auto load = [&](const Scenario& set_up, double rate_s, const std::string& file, double physical_rate_s = 0.0) {
    ++pass;
    const int p = pass;
    Scenario s = with_platen_speed(set_up, t, shpb_platen_speed_m_s(t, rate_s));
    set_physical_rate(s, rate_s, physical_rate_s);
    MaterialCurve c = load_specimen(t, s, opt.threads,
                                    [&opt, p](const MaterialTestProgress& q) { return !opt.progress || opt.progress({q.strain, q.fraction, p}); });
    write_file_atomic(opt.out_dir / file, material_curve_csv(c));
    res.complete = res.complete && c.complete;
    return c;
  };
  const std::vector<MeasuredStrength>& data = t.measured;
  nlohmann::json j = {{"runs", runs}, {"rate_law", has_rate_law}, {"specimen_length_m", t.length_m}, {"specimen_diameter_m", t.diameter_m}};
  const nlohmann::json static_macro = material_macro_values(t, load(base, t.static_rate_s, "stress_strain_static.csv", t.physical_rate_s));
  const double s_static = static_macro["peak_stress_pa"].get<double>();
  j["static"] = {{"strain_rate_s", t.static_rate_s}, {"macro", static_macro}, {"file", "stress_strain_static.csv"}};
  if (t.physical_rate_s > 0.0) j["static"]["physical_rate_s"] = t.physical_rate_s;  // what the rate law sees it as
  double s_static_off = s_static;
  if (has_rate_law && res.complete) {
    s_static_off = material_macro_values(t, load(base_off, t.static_rate_s, "stress_strain_static_no_rate_law.csv", t.physical_rate_s))["peak_stress_pa"].get<double>();
    j["static"]["peak_stress_no_rate_law_pa"] = s_static_off;
  }
  if (!data.empty()) j["measured"] = {{"file", t.measured_file.string()}, {"static", measured_static(data)}};
  std::string csv = "nominal_rate_s,strain_rate_at_failure_s,strength_pa,dif,strength_no_rate_law_pa,inertial_dif,equilibrium_ratio_at_peak,"
                    "measured_tests_near,measured_mean_pa,measured_sd_pa,measured_fit_pa\n";
  for (size_t k = 0; k < t.strain_rates_s.size() && res.complete; ++k) {
    const double rate = t.strain_rates_s[k];
    const std::string label = rate_label(rate);
    const MaterialCurve c = load(base, rate, "stress_strain_" + label + ".csv");
    if (k == 0) res.curve = c;
    nlohmann::json row = {{"nominal_rate_s", rate}, {"platen_speed_m_s", shpb_platen_speed_m_s(t, rate)}, {"macro", material_macro_values(t, c)},
                          {"file", "stress_strain_" + label + ".csv"}};
    const double s_dyn = row["macro"]["peak_stress_pa"].get<double>();
    row["dif"] = s_dyn / s_static;
    double s_off = s_dyn;
    if (has_rate_law && res.complete) {
      row["no_rate_law_macro"] = material_macro_values(t, load(base_off, rate, "stress_strain_" + label + "_no_rate_law.csv"));
      s_off = row["no_rate_law_macro"]["peak_stress_pa"].get<double>();
    }
    row["inertial_dif"] = s_off / s_static_off;
    nlohmann::json meas = nullptr;
    if (!data.empty()) row["measured"] = meas = measured_near(data, rate);
    auto num = [](const nlohmann::json& v, const char* key) { return v.is_object() && v.contains(key) ? fmt::format("{:.6g}", v[key].get<double>()) : std::string(); };
    const nlohmann::json& m = row["macro"];
    csv += fmt::format("{:g},{},{:.6g},{:.6g},{:.6g},{:.6g},{},{},{},{},{}\n", rate, num(m, "strain_rate_at_failure_s"), s_dyn, s_dyn / s_static, s_off,
                       s_off / s_static_off, num(m, "equilibrium_ratio_at_peak"),
                       meas.is_object() ? std::to_string(meas["tests_within_factor_1_5"].get<size_t>()) : "", num(meas, "mean_strength_pa"),
                       num(meas, "sd_strength_pa"), num(meas, "log_linear_fit_pa"));
    j["rates"].push_back(row);
  }
  write_file_atomic(opt.out_dir / "shpb.csv", csv);
  // The plot: the model's strengths (with and without its rate law) and the measured ones against rate.
  std::string gp = "set terminal pngcairo size 900,600\nset output 'shpb.png'\nset datafile separator ','\nset logscale x\n"
                   "set xlabel 'strain rate (1/s)'\nset ylabel 'strength (MPa)'\nset grid\nset key left top\n"
                   "set title '" + t.name + ": dynamic compressive strength' noenhanced\n"
                   "plot 'shpb.csv' every ::1 using 1:($3/1e6) with linespoints lw 2 pt 7 title 'model'";
  if (has_rate_law) gp += ", '' every ::1 using 1:($5/1e6) with linespoints dt 2 pt 6 title 'model without its rate law (inertia only)'";
  if (!data.empty()) {
    std::string pts;
    for (const auto& d : data)
      if (d.method == "SHPB" && d.failed) pts += fmt::format("{:.6g},{:.6g},{:.6g},{:.6g}\n", d.strain_rate_s, 1e-6 * d.strength_pa, d.strain_rate_sd_s, 1e-6 * d.strength_sd_pa);
    write_file_atomic(opt.out_dir / "shpb_measured.csv", "strain_rate_s,strength_mpa,strain_rate_sd_s,strength_sd_mpa\n" + pts);
    gp += ", 'shpb_measured.csv' every ::1 using 1:2:3:4 with xyerrorbars pt 5 title 'measured (SHPB)'";
  }
  write_file_atomic(opt.out_dir / "shpb.gp", gp + "\n");
  j["plot"] = core::draw_gnuplot(opt.out_dir, "shpb") ? "shpb.png" : "";
  j["table"] = "shpb.csv";
  res.summary["shpb"] = j;
}

}  // namespace crushlab::sim
