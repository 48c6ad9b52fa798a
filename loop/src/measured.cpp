#include "crushlab/loop/measured.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>

#include "crushlab/core/error.hpp"
#include "crushlab/core/settings_reader.hpp"
#include "crushlab/imaging/lab_chain.hpp"
#include "crushlab/sim/analysis/fragments.hpp"
#include "crushlab/sim/campaign/campaign.hpp"
#include "crushlab/sim/material/material_test.hpp"

namespace crushlab::loop {

Stat Stat::of(const std::vector<double>& v) {
  Stat s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / s.n;
  double ss = 0.0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.std = s.n > 1 ? std::sqrt(ss / (s.n - 1)) : 0.0;
  return s;
}

namespace {

// The settings reader with the measured format's one addition: a scalar observable.
struct Ctx {
  core::SettingsReader r;
  [[noreturn]] void fail(const YAML::Node& n, const std::string& key, const std::string& what) const { r.fail(n, key, what); }
  double number(const YAML::Node& n, const std::string& key) const { return r.number(n, key, nullptr, ""); }
  // A count of repeats: a whole number in [1, 1,000,000] (no cast of an arbitrary double to int).
  int count(const YAML::Node& n, const std::string& key) const {
    const double v = r.number(n, key, [](double x) { return x >= 1.0 && x <= 1e6 && x == std::floor(x); }, "a whole number in [1, 1000000]");
    return static_cast<int>(v);
  }
  std::vector<double> numbers(const YAML::Node& n, const std::string& key) const { return r.numbers(n, key, nullptr, ""); }
  void keys(const YAML::Node& m, const std::string& path, std::initializer_list<const char*> allowed) const { r.keys(m, path, allowed); }
  // A scalar observable: a list of per-repeat values, {mean, std, n}, or {range: [lo, hi]} — a
  // stated range read as a uniform over it (mean (lo + hi) / 2, std (hi - lo) / sqrt(12), n = 1).
  Stat stat(const YAML::Node& n, const std::string& key, int repeats) const {
    if (n.IsSequence()) return Stat::of(numbers(n, key));
    if (n.IsMap() && n["range"]) {
      keys(n, key, {"range", "source"});
      r.text(n, key, "source", "");
      const std::vector<double> lo_hi = numbers(n["range"], key + ".range");
      if (lo_hi.size() != 2 || !(lo_hi[1] > lo_hi[0])) fail(n["range"], key + ".range", "expected [lo, hi] with lo < hi");
      return {0.5 * (lo_hi[0] + lo_hi[1]), (lo_hi[1] - lo_hi[0]) / std::sqrt(12.0), 1};
    }
    if (n.IsMap()) {
      keys(n, key, {"mean", "std", "n", "source"});
      r.text(n, key, "source", "");
      Stat s;
      s.mean = number(n["mean"], key + ".mean");
      s.std = n["std"] ? number(n["std"], key + ".std") : 0.0;
      s.n = n["n"] ? count(n["n"], key + ".n") : repeats;
      if (s.std < 0.0 || s.n < 1) fail(n, key, "expected std >= 0 and n >= 1");
      return s;
    }
    return Stat::of({number(n, key)});
  }
};

// Mass-retained fractions of one sieving (or their means): each in [0, 1], together 1 within 1e-3
// (a sieving accounts for the whole recovered mass; a share lost is reported by renormalising).
void check_fractions(const Ctx& c, const YAML::Node& n, const std::string& key, const std::vector<double>& w) {
  double sum = 0.0;
  for (size_t j = 0; j < w.size(); ++j) {
    if (!(w[j] >= 0.0 && w[j] <= 1.0)) c.fail(n, key, fmt::format("expected mass fractions in [0, 1]; class {} holds {:g}", j, w[j]));
    sum += w[j];
  }
  if (!(std::abs(sum - 1.0) <= 1e-3)) c.fail(n, key, fmt::format("expected mass fractions that sum to 1 within 1e-3 (sum {:.6g})", sum));
}

constexpr const char* kMaterialKeys[] = {"ucs_mpa", "young_gpa", "poisson_ratio", "tensile_mpa", "strength_ratio", "dynamic_strength_mpa", "specimen_scatter_rel"};

// SHPB strengths: `dynamic_strength_mpa: [{test, strain_rate_s, strain_rate_sd_s, strength_mpa,
// strength_sd_mpa}, ...]` (one entry per test, the columns of the source's table) with
// `specimen_scatter_rel`, the rock's specimen-to-specimen scatter (relative) a single test does not show.
// Each strength's standard deviation combines in quadrature its gauges' spread (strength_sd_mpa), the
// specimen scatter (specimen_scatter_rel x the trend's strength at the test's rate) and its strain rate's
// spread carried through that trend (b strain_rate_sd / (strain_rate ln 10)); the trend: the data's own
// least-squares line of strength against log10 rate over the entries (b MPa per decade; 0 with one
// rate, the mean strength then; the mean too where the line falls to 0 or below). Every rate must lie
// within the shpb test's nominal strain_rates_s; the model is read off the same kind of line through its
// runs' rates at failure (detail::dynamic_strength_at), which a rising pulse puts below the nominal ones
// (the loop lists the tests outside them: loop.json -> shpb_rates).
void read_dynamic_strengths(const Ctx& c, const YAML::Node& n, const std::string& path, MeasuredCondition& m) {
  const YAML::Node d = n["dynamic_strength_mpa"];
  if (!d) {
    if (n["specimen_scatter_rel"]) c.fail(n["specimen_scatter_rel"], path + ".specimen_scatter_rel", "expected dynamic_strength_mpa with it (it widens their errors)");
    return;
  }
  if (m.shpb_test.empty()) c.fail(d, path + ".dynamic_strength_mpa", "expected material_tests.shpb for dynamic_strength_mpa (the test that measures it)");
  if (!d.IsSequence() || d.size() == 0) c.fail(d, path + ".dynamic_strength_mpa", "expected a list of {test, strain_rate_s, strain_rate_sd_s, strength_mpa, strength_sd_mpa}");
  if (!n["specimen_scatter_rel"])
    c.fail(n, path + ".specimen_scatter_rel", "expected specimen_scatter_rel beside dynamic_strength_mpa: the specimen-to-specimen scatter (relative) one test does not show");
  const double rel = c.r.number(n, path, "specimen_scatter_rel", 0.0, [](double x) { return x >= 0.0 && x < 1.0; }, "in [0, 1)");
  const double lo = *std::min_element(m.shpb_rates_s.begin(), m.shpb_rates_s.end()), hi = *std::max_element(m.shpb_rates_s.begin(), m.shpb_rates_s.end());
  std::set<std::string> names;
  std::vector<double> sd_given;
  for (size_t i = 0; i < d.size(); ++i) {
    const YAML::Node e = d[i];
    const std::string key = fmt::format("{}.dynamic_strength_mpa.{}", path, i);
    c.keys(e, key, {"test", "strain_rate_s", "strain_rate_sd_s", "strength_mpa", "strength_sd_mpa", "source"});
    c.r.text(e, key, "source", "");
    DynamicStrength x;
    x.line = e.Mark().line + 1;
    x.test = c.r.text(e, key, "test", std::nullopt);
    if (!names.insert(x.test).second) c.fail(e["test"], key + ".test", "expected a unique test name, '" + x.test + "' repeats");
    x.strain_rate_s = c.r.number(e, key, "strain_rate_s", std::nullopt, [](double v) { return v > 0.0; }, "> 0 (1/s)");
    x.strain_rate_sd_s = c.r.number(e, key, "strain_rate_sd_s", 0.0, [](double v) { return v >= 0.0; }, ">= 0 (1/s)");
    x.strength_mpa.mean = c.r.number(e, key, "strength_mpa", std::nullopt, [](double v) { return v > 0.0; }, "> 0 (MPa)");
    sd_given.push_back(c.r.number(e, key, "strength_sd_mpa", 0.0, [](double v) { return v >= 0.0; }, ">= 0 (MPa)"));
    x.strength_mpa.n = 1;
    if (!(x.strain_rate_s >= lo && x.strain_rate_s <= hi))
      c.fail(e["strain_rate_s"], key + ".strain_rate_s",
             fmt::format("expected a strain rate within the shpb test's strain_rates_s, {:g}..{:g} /s (the model runs the shpb test at those rates; beyond them it would be extrapolated)", lo, hi));
    m.dynamic_strength.push_back(x);
  }
  // The data's own trend: strength against log10 rate, least squares.
  double sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
  const double k = static_cast<double>(m.dynamic_strength.size());
  for (const auto& x : m.dynamic_strength) {
    const double lx = std::log10(x.strain_rate_s), y = x.strength_mpa.mean;
    sx += lx, sy += y, sxx += lx * lx, sxy += lx * y;
  }
  const double den = k * sxx - sx * sx, slope = den > 1e-12 * k * sxx ? (k * sxy - sx * sy) / den : 0.0, intercept = (sy - slope * sx) / k;
  for (size_t i = 0; i < m.dynamic_strength.size(); ++i) {
    DynamicStrength& x = m.dynamic_strength[i];
    const double from_rate = slope * x.strain_rate_sd_s / (x.strain_rate_s * std::log(10.0));
    // The specimen scatter is relative to the strength expected at the test's rate (the trend), not to
    // the test's own value: an error scaled by the measured number itself gives the low ones the tight
    // errors and pulls every fit low (Neyman's chi2; Baker & Cousins 1984, Nucl. Instrum. Meth. 221, 437).
    const double trend = intercept + slope * std::log10(x.strain_rate_s), expected = trend > 0.0 ? trend : sy / k;
    x.strength_mpa.std = std::sqrt(sd_given[i] * sd_given[i] + std::pow(rel * expected, 2) + from_rate * from_rate);
  }
}

// A material condition: `material_tests: {ucs: FILE, brazilian: FILE}` (either or both, relative to
// the measured file) and the rock's macro values, each needing the test that measures it.
void read_material_condition(const Ctx& c, const YAML::Node& n, const std::string& path, const std::filesystem::path& file, MeasuredCondition& m) {
  for (const char* k : {"diameter_m", "speed_m_s", "repeats", "psd", "pieces", "crushing_ratio", "sand_ratio", "velocity_mps", "mass_share", "frames", "tray_photo"})
    if (n[k]) c.fail(n[k], path + "." + k, "expected no impact key in a material condition (material_tests; its repeats are each value's n)");
  const YAML::Node t = n["material_tests"];
  if (!t.IsMap() || t.size() == 0) c.fail(t, path + ".material_tests", "expected a map {ucs: FILE, brazilian: FILE, shpb: FILE} (any of them)");
  c.keys(t, path + ".material_tests", {"ucs", "brazilian", "shpb"});
  for (const char* kind : {"ucs", "brazilian", "shpb"}) {
    if (!t[kind]) continue;
    const std::string key = path + ".material_tests." + kind;
    std::filesystem::path f(c.r.text(t, path + ".material_tests", kind, std::nullopt));
    if (f.is_relative()) f = std::filesystem::absolute(file.parent_path() / f).lexically_normal();
    if (!std::filesystem::is_regular_file(f)) c.fail(t[kind], key, "expected an existing material-test file: " + f.string());
    const sim::MaterialTestSpec spec = sim::load_material_test(f);
    if (sim::material_test_name(spec.kind) != std::string(kind))
      c.fail(t[kind], key, fmt::format("expected a {} test, {} is a {} test", kind, f.string(), sim::material_test_name(spec.kind)));
    (std::string(kind) == "ucs" ? m.ucs_test : std::string(kind) == "brazilian" ? m.brazilian_test : m.shpb_test) = f;
    if (spec.kind == sim::MaterialTestKind::Shpb) m.shpb_rates_s = spec.strain_rates_s;
  }
  read_dynamic_strengths(c, n, path, m);
  auto value = [&](const char* k, std::optional<Stat>& out, bool needs_ucs, bool needs_bts) {
    if (!n[k]) return;
    if ((needs_ucs && m.ucs_test.empty()) || (needs_bts && m.brazilian_test.empty()))
      c.fail(n[k], path + "." + k, fmt::format("expected material_tests.{} for {} (the test that measures it)", needs_ucs && m.ucs_test.empty() ? "ucs" : "brazilian", k));
    out = c.stat(n[k], path + "." + k, 1);
    const double lo = n[k].IsMap() && n[k]["range"] ? n[k]["range"][0].as<double>() : out->mean;  // a range: its lower end
    if (!(out->mean > 0.0 && lo > 0.0)) c.fail(n[k], path + "." + k, "expected values > 0");
  };
  value("ucs_mpa", m.ucs_mpa, true, false);
  value("young_gpa", m.young_gpa, true, false);
  value("poisson_ratio", m.poisson_ratio, true, false);
  value("tensile_mpa", m.tensile_mpa, false, true);
  value("strength_ratio", m.strength_ratio, true, true);
  if (m.poisson_ratio && !(m.poisson_ratio->mean + std::sqrt(3.0) * m.poisson_ratio->std < 0.5))  // a range's upper end, or mean + sqrt(3) std
    c.fail(n["poisson_ratio"], path + ".poisson_ratio", "expected a Poisson's ratio below 0.5");
  if (m.ucs_mpa && m.tensile_mpa && m.strength_ratio)  // two quantities, not three degrees of freedom
    c.fail(n["strength_ratio"], path + ".strength_ratio", "expected at most two of ucs_mpa, tensile_mpa and strength_ratio (the third follows from them)");
  if (!m.ucs_mpa && !m.young_gpa && !m.poisson_ratio && !m.tensile_mpa && !m.strength_ratio && m.dynamic_strength.empty())
    c.fail(n, path, "expected at least one macro value (ucs_mpa, young_gpa, poisson_ratio, tensile_mpa, strength_ratio, dynamic_strength_mpa)");
  if (!m.shpb_test.empty() && m.dynamic_strength.empty())
    c.fail(t["shpb"], path + ".material_tests.shpb", "expected dynamic_strength_mpa beside an shpb test (the strengths it is compared with)");
}

}  // namespace

MeasuredData load_measured(const std::filesystem::path& file) {
  const YAML::Node root = core::load_yaml_file(file, "measured-data file");
  const Ctx c{core::SettingsReader(file.string())};
  c.keys(root, "", {"schema", "name", "material", "conditions", "checks", "source"});  // checks: the campaign's stated observations (sim/campaign/campaign.hpp)
  if (!root["schema"] || c.number(root["schema"], "schema") != 2) c.fail(root, "schema", "expected 2 (per-condition observables)");
  MeasuredData d;
  d.source_file = file.string();
  d.name = c.r.text(root, "", "name", file.stem().string());
  const std::string material = c.r.text(root, "", "material", "limestone");
  c.r.text(root, "", "source", "");
  sim::check_measured_checks(file, root);
  const YAML::Node conds = root["conditions"];
  if (!conds || !conds.IsSequence() || conds.size() == 0) c.fail(root, "conditions", "expected a list of conditions");
  std::set<std::string> names;
  for (size_t i = 0; i < conds.size(); ++i) {
    const YAML::Node n = conds[i];
    const std::string path = "conditions." + std::to_string(i);
    c.keys(n, path, {"name", "material", "diameter_m", "speed_m_s", "repeats", "psd", "pieces", "crushing_ratio", "sand_ratio",
                     "velocity_mps", "mass_share", "frames", "tray_photo", "source", "material_tests", "ucs_mpa", "young_gpa", "poisson_ratio",
                     "tensile_mpa", "strength_ratio", "dynamic_strength_mpa", "specimen_scatter_rel"});
    c.r.text(n, path, "source", "");
    MeasuredCondition m;
    m.line = n.Mark().line + 1;
    if (!n["name"]) c.fail(n, path + ".name", "expected a name");
    m.name = c.r.text(n, path, "name", std::nullopt);
    if (!names.insert(m.name).second) c.fail(n["name"], path + ".name", "expected a unique name, '" + m.name + "' repeats");
    m.material = c.r.text(n, path, "material", material);
    m.file = file.string();
    if (n["material_tests"]) {
      read_material_condition(c, n, path, file, m);
      d.conditions.push_back(std::move(m));
      continue;
    }
    for (const char* k : kMaterialKeys)
      if (n[k]) c.fail(n[k], path + "." + k, "expected material_tests with a rock's macro value (an impact condition has none)");
    if (!n["diameter_m"] || !n["speed_m_s"]) c.fail(n, path, "expected diameter_m and speed_m_s");
    m.diameter_m = c.number(n["diameter_m"], path + ".diameter_m");
    m.speed_m_s = c.number(n["speed_m_s"], path + ".speed_m_s");
    if (!(m.diameter_m > 0.0) || !(m.speed_m_s > 0.0)) c.fail(n, path, "expected diameter_m and speed_m_s > 0");
    m.repeats = n["repeats"] ? c.count(n["repeats"], path + ".repeats") : 1;
    if (const YAML::Node p = n["psd"]) {
      c.keys(p, path + ".psd", {"sieve_mm", "retained_fraction", "retained_fraction_mean", "retained_fraction_std"});
      m.sieve_mm = p["sieve_mm"] ? c.numbers(p["sieve_mm"], path + ".psd.sieve_mm") : sim::sieve_series_mm();
      for (size_t j = 0; j < m.sieve_mm.size(); ++j)
        if (!(m.sieve_mm[j] >= 0.0) || (j > 0 && !(m.sieve_mm[j] < m.sieve_mm[j - 1])))
          c.fail(p["sieve_mm"], path + ".psd.sieve_mm", "expected apertures in mm, decreasing, the pan (0) last if given");
      if (m.sieve_mm.empty() || m.sieve_mm.back() != 0.0) m.sieve_mm.push_back(0.0);  // the pan
      const size_t nk = m.sieve_mm.size();
      if (const YAML::Node r = p["retained_fraction"]) {  // per repeat: a list of lists
        if (!r.IsSequence() || r.size() == 0) c.fail(r, path + ".psd.retained_fraction", "expected one list per repeat");
        std::vector<std::vector<double>> reps;
        for (size_t k = 0; k < r.size(); ++k) {
          const std::string key = path + ".psd.retained_fraction." + std::to_string(k);
          reps.push_back(c.numbers(r[k], key));
          if (reps.back().size() != nk) c.fail(r[k], path + ".psd.retained_fraction", "expected one value per sieve class and the pan");
          check_fractions(c, r[k], key, reps.back());
        }
        for (size_t j = 0; j < nk; ++j) {
          std::vector<double> v;
          for (const auto& rep : reps) v.push_back(rep[j]);
          m.retained_fraction.push_back(Stat::of(v));
        }
      } else if (const YAML::Node mean = p["retained_fraction_mean"]) {
        const auto mu = c.numbers(mean, path + ".psd.retained_fraction_mean");
        const auto sd = p["retained_fraction_std"] ? c.numbers(p["retained_fraction_std"], path + ".psd.retained_fraction_std")
                                                   : std::vector<double>(mu.size(), 0.0);
        if (mu.size() != nk || sd.size() != nk) c.fail(mean, path + ".psd", "expected one value per sieve class and the pan");
        check_fractions(c, mean, path + ".psd.retained_fraction_mean", mu);
        for (double v : sd)
          if (!(v >= 0.0)) c.fail(p["retained_fraction_std"], path + ".psd.retained_fraction_std", "expected standard deviations >= 0");
        for (size_t j = 0; j < nk; ++j) m.retained_fraction.push_back({mu[j], sd[j], m.repeats});
      } else {
        c.fail(p, path + ".psd", "expected retained_fraction (per repeat) or retained_fraction_mean");
      }
    }
    if (n["pieces"]) m.pieces = c.stat(n["pieces"], path + ".pieces", m.repeats);
    if (n["crushing_ratio"]) m.crushing_ratio = c.stat(n["crushing_ratio"], path + ".crushing_ratio", m.repeats);
    if (n["sand_ratio"]) m.sand_ratio = c.stat(n["sand_ratio"], path + ".sand_ratio", m.repeats);
    if (m.sand_ratio && !(m.sand_ratio->mean >= 0.0 && m.sand_ratio->mean <= 1.0)) c.fail(n["sand_ratio"], path + ".sand_ratio", "expected a mass share in [0, 1]");
    if (m.pieces && !(m.pieces->mean >= 0.0)) c.fail(n["pieces"], path + ".pieces", "expected a count >= 0");
    if (n["velocity_mps"]) m.velocity_mps = c.stat(n["velocity_mps"], path + ".velocity_mps", m.repeats);
    if (const YAML::Node ms = n["mass_share"]) {  // {range_mm: [lo, hi], mean, std, n} or {range_mm, values}
      c.keys(ms, path + ".mass_share", {"range_mm", "mean", "std", "n", "values"});
      const auto range = ms["range_mm"] ? c.numbers(ms["range_mm"], path + ".mass_share.range_mm") : std::vector<double>{};
      if (range.size() != 2 || !(range[0] >= 0.0) || !(range[1] > range[0])) c.fail(ms, path + ".mass_share.range_mm", "expected [lo, hi] mm with 0 <= lo < hi");
      m.mass_share_lo_mm = range[0];
      m.mass_share_hi_mm = range[1];
      if (ms["values"]) {
        m.mass_share = Stat::of(c.numbers(ms["values"], path + ".mass_share.values"));
      } else {
        if (!ms["mean"]) c.fail(ms, path + ".mass_share", "expected mean (and std, n) or values");
        Stat st;
        st.mean = c.number(ms["mean"], path + ".mass_share.mean");
        st.std = ms["std"] ? c.number(ms["std"], path + ".mass_share.std") : 0.0;
        st.n = ms["n"] ? c.count(ms["n"], path + ".mass_share.n") : m.repeats;
        if (st.std < 0.0 || st.n < 1) c.fail(ms, path + ".mass_share", "expected std >= 0 and n >= 1");
        m.mass_share = st;
      }
    }
    if (m.mass_share && !(m.mass_share->mean >= 0.0 && m.mass_share->mean <= 1.0)) c.fail(n["mass_share"], path + ".mass_share", "expected a mass share in [0, 1]");
    auto raw = [&](const char* key, std::filesystem::path& out) {
      if (!n[key]) return;
      out = std::filesystem::path(c.r.text(n, path, key, std::nullopt));
      if (out.is_relative()) out = file.parent_path() / out;
      if (!std::filesystem::exists(out)) c.fail(n[key], path + "." + key, "expected an existing file or folder: " + out.string());
    };
    raw("frames", m.frames);
    raw("tray_photo", m.tray_photo);
    if (!m.tray_photo.empty()) {  // the lab chain (imaging/lab_chain.hpp): the photo shows the coarse fraction only
      if (m.retained_fraction.empty())
        c.fail(n["tray_photo"], path + ".psd", fmt::format("expected the sieved psd with the tray photo: the photo shows the fraction retained on {:g} mm, weighed as one", imaging::kLabSieveMm));
      if (std::find(m.sieve_mm.begin(), m.sieve_mm.end(), imaging::kLabSieveMm) == m.sieve_mm.end())
        c.fail(n["psd"], path + ".psd.sieve_mm", fmt::format("expected the lab sieve {:g} mm in the series (the tray photo sizes what it retains)", imaging::kLabSieveMm));
    }
    if (m.retained_fraction.empty() && !m.pieces && !m.crushing_ratio && !m.sand_ratio && !m.velocity_mps && !m.mass_share && m.frames.empty() &&
        m.tray_photo.empty())
      c.fail(n, path, "expected at least one observable (psd, pieces, crushing_ratio, sand_ratio, velocity_mps, frames, tray_photo)");
    d.conditions.push_back(std::move(m));
  }
  return d;
}

MeasuredData load_measured(const std::vector<std::filesystem::path>& files) {
  if (files.empty()) throw std::invalid_argument("load_measured: no file");
  MeasuredData d = load_measured(files.front());
  std::set<std::string> names;
  for (const auto& c : d.conditions) names.insert(c.name);
  for (size_t i = 1; i < files.size(); ++i) {
    const MeasuredData more = load_measured(files[i]);
    for (size_t j = 0; j < more.conditions.size(); ++j) {
      const MeasuredCondition& c = more.conditions[j];
      if (!names.insert(c.name).second)
        throw InputError(c.file, c.line, fmt::format("conditions.{}.name", j), fmt::format("expected condition names unique across the measured files, '{}' is also in {}", c.name, d.source_file));
      d.conditions.push_back(c);
    }
    d.source_file += " + " + more.source_file;
    d.name += " + " + more.name;
  }
  return d;
}

}  // namespace crushlab::loop
