#include "loop_model.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <numbers>
#include <limits>
#include <set>

#include "crushlab/core/error.hpp"
#include "crushlab/imaging/lab_chain.hpp"
#include "crushlab/core/settings_reader.hpp"
#include "crushlab/sim/analysis/fragments.hpp"
#include "crushlab/sim/scenario/scenario.hpp"

namespace crushlab::loop {

namespace {

constexpr double kOpticalAboveMm = imaging::kLabSieveMm;  // the lab sizes optically above this sieve (paper sec. 2.4)

using Reader = core::SettingsReader;

ModeSettings read_mode(const Reader& r, const YAML::Node& n, const std::string& path, ModeSettings m) {
  r.keys(n, path, {"resolution_scale", "repeats", "seed_base", "reference_scale", "floor_repeats", "resolution_correction"});
  m.resolution_scale = r.number(n, path, "resolution_scale", m.resolution_scale, nullptr, "");
  m.repeats = static_cast<int>(r.integer(n, path, "repeats", m.repeats, 1, 1000000));
  m.seed_base = static_cast<std::uint64_t>(r.integer(n, path, "seed_base", static_cast<long long>(m.seed_base), 0, std::numeric_limits<long long>::max()));
  if (!(m.resolution_scale > 0.2 && m.resolution_scale < 5.0)) r.fail(n, path + ".resolution_scale", "expected 0.2 < s < 5");
  if (m.repeats < 2) r.fail(n, path + ".repeats", "expected at least 2 repeats (the scatter is the noise)");
  m.reference_scale = r.number(n, path, "reference_scale", m.reference_scale, nullptr, "");
  if (n["reference_scale"] && path.rfind("modes.lab_", 0) == 0)
    r.fail(n["reference_scale"], path + ".reference_scale", "expected no reference_scale in a synth-lab mode (the loop's modes measure their floors)");
  if (n["reference_scale"] && m.reference_scale != 0.0 && !(m.reference_scale > 0.2 && m.reference_scale < m.resolution_scale))
    r.fail(n["reference_scale"], path + ".reference_scale", "expected 0 (off) or 0.2 < reference_scale < resolution_scale (a finer resolution)");
  if (n["floor_repeats"]) {
    if (path.rfind("modes.lab_", 0) == 0)
      r.fail(n["floor_repeats"], path + ".floor_repeats", "expected no floor_repeats in a synth-lab mode (the loop's modes measure their floors)");
    m.floor_repeats = static_cast<int>(r.integer(n, path, "floor_repeats", m.floor_repeats, 0, 1000));
    if (m.floor_repeats != 0 && m.floor_repeats < m.repeats)
      r.fail(n["floor_repeats"], path + ".floor_repeats", "expected 0 (the repeats) or at least repeats (" + std::to_string(m.repeats) + ")");
  }
  if (n["resolution_correction"]) {
    if (path.rfind("modes.lab_", 0) == 0)
      r.fail(n["resolution_correction"], path + ".resolution_correction", "expected no resolution_correction in a synth-lab mode (the loop's modes correct their own runs)");
    m.resolution_correction = r.flag(n, path, "resolution_correction", m.resolution_correction);
    if (m.resolution_correction && !(m.reference_scale > 0.0))
      r.fail(n["resolution_correction"], path + ".resolution_correction", "expected a reference_scale > 0 beside resolution_correction: true (the correction is the base model's difference from it)");
    if (m.resolution_correction && m.floor_seeds() < 5)
      r.fail(n["resolution_correction"], path + ".resolution_correction",
             "expected floor_repeats >= 5 beside resolution_correction: true (the correction's standard error from " + std::to_string(m.floor_seeds()) +
                 " paired seeds is itself too uncertain to weigh it)");
  }
  return m;
}

// candidates.NAME.keys: the simulated effect's other parameters (sim's effect library), held fixed; not the
// ones its parameter sets.
void read_fixed_keys(const Reader& r, const YAML::Node& fk, const std::string& path, const LoopSettings& s, LoopCandidate& k) {
  const auto& lib = sim::effect_library();
  const auto e = std::find_if(lib.begin(), lib.end(), [&k](const sim::EffectInfo& x) { return x.name == k.name; });
  if (!k.simulated || e == lib.end())
    r.fail(fk, path + ".keys", "expected keys only on a simulated effect of the scenario (its other parameters, held fixed)");
  if (!fk.IsMap() || fk.size() == 0) r.fail(fk, path + ".keys", "expected a map of the effect's parameters and their values");
  const std::vector<std::string> own = detail::candidate_overrides_plain(s, k.name, 0.5 * (k.lo + k.hi) == 0.0 ? k.hi : 0.5 * (k.lo + k.hi));
  for (const auto& kv : fk) {
    const std::string key = kv.first.as<std::string>(), kpath = path + ".keys." + key;
    const bool known = std::any_of(e->parameters.begin(), e->parameters.end(), [&key](const sim::EffectParameter& p) { return p.key == key; });
    if (!known) r.fail(kv.first, kpath, fmt::format("expected a parameter of effects.{} (sim/bond/effects.hpp; `crushlab effects` lists them)", k.name));
    for (const auto& o : own)
      if (o.find("{" + key + ":") != std::string::npos || o.find(" " + key + ":") != std::string::npos)
        r.fail(kv.first, kpath, fmt::format("expected a key the candidate's parameter does not set ({} is its theta)", key));
    k.fixed_keys.emplace_back(key, r.number(kv.second, kpath, nullptr, ""));
  }
}

}  // namespace

LoopSettings load_loop_settings(const std::filesystem::path& file) {
  const YAML::Node root = core::load_yaml_file(file, "loop settings file");
  const Reader r(file.string());
  r.keys(root, "", {"schema", "modes", "floors", "decision", "null_calibration", "fines_below_mm", "reference_diameter_m", "design", "candidates", "joint"});
  if (r.integer(root, "", "schema", 0, 0, 1000) != 1) r.fail(root["schema"], "schema", "expected 1");
  LoopSettings s;
  s.source_file = file.string();
  ModeSettings lab_quick{1.3, 4, 500000}, lab_full{0.85, 5, 500000};
  if (const YAML::Node m = root["modes"]) {
    r.keys(m, "modes", {"quick", "full", "lab_quick", "lab_full"});
    if (m["quick"]) s.quick = read_mode(r, m["quick"], "modes.quick", s.quick);
    if (m["full"]) s.full = read_mode(r, m["full"], "modes.full", s.full);
    if (m["lab_quick"]) lab_quick = read_mode(r, m["lab_quick"], "modes.lab_quick", lab_quick);
    if (m["lab_full"]) lab_full = read_mode(r, m["lab_full"], "modes.lab_full", lab_full);
  }
  s.lab_quick = lab_quick;
  s.lab_full = lab_full;
  if (const YAML::Node f = root["floors"]) {
    r.keys(f, "floors", {"psd_abs", "psd_rel", "pieces", "crushing_ratio_rel", "sand_ratio", "velocity_rel", "mass_share", "material_rel"});
    s.floor_psd_abs = r.number(f, "floors", "psd_abs", s.floor_psd_abs, nullptr, "");
    s.floor_psd_rel = r.number(f, "floors", "psd_rel", s.floor_psd_rel, nullptr, "");
    s.floor_pieces = r.number(f, "floors", "pieces", s.floor_pieces, nullptr, "");
    s.floor_crushing_ratio_rel = r.number(f, "floors", "crushing_ratio_rel", s.floor_crushing_ratio_rel, nullptr, "");
    s.floor_sand_ratio = r.number(f, "floors", "sand_ratio", s.floor_sand_ratio, nullptr, "");
    s.floor_velocity_rel = r.number(f, "floors", "velocity_rel", s.floor_velocity_rel, nullptr, "");
    s.floor_mass_share = r.number(f, "floors", "mass_share", s.floor_mass_share, nullptr, "");
    s.floor_material_rel = r.number(f, "floors", "material_rel", s.floor_material_rel, nullptr, "");
    for (double v : {s.floor_psd_abs, s.floor_psd_rel, s.floor_pieces, s.floor_crushing_ratio_rel, s.floor_sand_ratio, s.floor_velocity_rel, s.floor_mass_share,
                     s.floor_material_rel})
      if (!(v > 0.0)) r.fail(f, "floors", "expected every floor > 0 (a zero scatter must not make a residual infinite)");
  }
  if (const YAML::Node d = root["decision"]) {
    r.keys(d, "decision", {"alpha", "min_improvement", "penalty_per_parameter", "alternative_margin", "fit_leading", "max_effects", "bootstrap_sets"});
    s.alpha = r.number(d, "decision", "alpha", s.alpha, nullptr, "");
    s.min_improvement = r.number(d, "decision", "min_improvement", s.min_improvement, nullptr, "");
    s.penalty_per_parameter = r.number(d, "decision", "penalty_per_parameter", s.penalty_per_parameter, nullptr, "");
    s.alternative_margin = r.number(d, "decision", "alternative_margin", s.alternative_margin, nullptr, "");
    if (!(s.alternative_margin >= 0.0)) r.fail(d["alternative_margin"], "decision.alternative_margin", "expected a chi2 difference >= 0");
    s.fit_leading = static_cast<int>(r.integer(d, "decision", "fit_leading", s.fit_leading, 0, 100));
    s.max_effects = static_cast<int>(r.integer(d, "decision", "max_effects", s.max_effects, 1, 10));
    s.bootstrap_sets = static_cast<int>(r.integer(d, "decision", "bootstrap_sets", s.bootstrap_sets, 0, 100000));
    if (!(s.alpha > 0.0 && s.alpha < 0.5)) r.fail(d, "decision.alpha", "expected 0 < alpha < 0.5");
    if (s.fit_leading < 1) r.fail(d, "decision.fit_leading", "expected >= 1");
  }
  if (const YAML::Node n = root["null_calibration"]) {
    r.keys(n, "null_calibration", {"floor_sets", "decision_sets", "seed", "min_floor_scale"});
    s.null_min_floor_scale = r.number(n, "null_calibration", "min_floor_scale", s.null_min_floor_scale, [](double x) { return x >= 0.0 && x <= 10.0; }, "in [0, 10]");
    s.null_floor_sets = static_cast<int>(r.integer(n, "null_calibration", "floor_sets", s.null_floor_sets, 0, 100000));
    s.null_decision_sets = static_cast<int>(r.integer(n, "null_calibration", "decision_sets", s.null_decision_sets, 0, 100000));
    s.null_seed = static_cast<std::uint64_t>(r.integer(n, "null_calibration", "seed", static_cast<long long>(s.null_seed), 0, 1LL << 62));
    if (s.null_decision_sets > 0 && s.null_floor_sets == 0) r.fail(n, "null_calibration.decision_sets", "expected 0 with floor_sets 0 (no calibration, no null set)");
  }
  s.fines_below_mm = r.number(root, "", "fines_below_mm", s.fines_below_mm, nullptr, "");
  s.reference_diameter_m = r.number(root, "", "reference_diameter_m", s.reference_diameter_m, nullptr, "");
  if (!(s.fines_below_mm > 0.0) || !(s.reference_diameter_m > 0.0)) r.fail(root, "fines_below_mm", "expected fines_below_mm and reference_diameter_m > 0");
  if (const YAML::Node d = root["design"]) {
    r.keys(d, "design", {"diameters_m", "speeds_m_s"});
    s.design_diameters_m = d["diameters_m"] ? r.numbers(d["diameters_m"], "design.diameters_m", nullptr, "") : std::vector<double>{};
    s.design_speeds_m_s = d["speeds_m_s"] ? r.numbers(d["speeds_m_s"], "design.speeds_m_s", nullptr, "") : std::vector<double>{};
    if (s.design_diameters_m.empty() || s.design_speeds_m_s.empty()) r.fail(d, "design", "expected diameters_m and speeds_m_s, each a non-empty list");
    for (size_t i = 0; i < s.design_diameters_m.size(); ++i)
      if (!(s.design_diameters_m[i] > 0.0 && s.design_diameters_m[i] < 1.0) || (i > 0 && !(s.design_diameters_m[i] > s.design_diameters_m[i - 1])))
        r.fail(d["diameters_m"], "design.diameters_m", "expected increasing diameters in m, 0 < D < 1");
    for (size_t i = 0; i < s.design_speeds_m_s.size(); ++i)
      if (!(s.design_speeds_m_s[i] > 0.0 && s.design_speeds_m_s[i] < 1000.0) || (i > 0 && !(s.design_speeds_m_s[i] > s.design_speeds_m_s[i - 1])))
        r.fail(d["speeds_m_s"], "design.speeds_m_s", "expected increasing speeds in m/s, 0 < v < 1000");
  }
  if (const YAML::Node j = root["joint"]) {
    r.keys(j, "joint", {"design_points", "waves", "wave_points", "implausibility", "refits", "validation_points", "seed"});
    s.joint.on = true;
    s.joint.design_points = static_cast<int>(r.integer(j, "joint", "design_points", s.joint.design_points, 2, 1000));
    s.joint.waves = static_cast<int>(r.integer(j, "joint", "waves", s.joint.waves, 0, 20));
    s.joint.wave_points = static_cast<int>(r.integer(j, "joint", "wave_points", s.joint.wave_points, 1, 1000));
    s.joint.refits = static_cast<int>(r.integer(j, "joint", "refits", s.joint.refits, 0, 20));
    s.joint.validation_points = static_cast<int>(r.integer(j, "joint", "validation_points", s.joint.validation_points, 0, 1000));
    s.joint.implausibility = r.number(j, "joint", "implausibility", s.joint.implausibility, [](double x) { return x >= 1.0 && x <= 10.0; }, "in [1, 10]");
    s.joint.seed = static_cast<std::uint64_t>(r.integer(j, "joint", "seed", static_cast<long long>(s.joint.seed), 0, 1LL << 62));
  }
  const YAML::Node c = root["candidates"];
  if (!c || !c.IsMap() || c.size() == 0) r.fail(root, "candidates", "expected a map of candidate effects");
  for (const auto& kv : c) {
    const std::string name = kv.first.as<std::string>(), path = "candidates." + name;
    const YAML::Node n = kv.second;
    r.keys(n, path, {"lo", "hi", "grid", "keys"});
    LoopCandidate k;
    k.name = name;
    k.lo = r.number(n, path, "lo", 0.0, nullptr, "");
    k.hi = r.number(n, path, "hi", 0.0, nullptr, "");
    if (!(k.lo <= 0.0 && k.hi >= 0.0 && k.hi > k.lo)) r.fail(n, path, "expected lo <= 0 <= hi, lo < hi (0 is the base model)");
    auto def = [&k](std::string parameter, std::string unit, std::string meaning, std::string source, bool simulated) {
      k.parameter = std::move(parameter), k.unit = std::move(unit), k.meaning = std::move(meaning), k.source = std::move(source), k.simulated = simulated;
    };
    if (name == "size_strength") {
      def("size_exponent", "-", "strength ~ D^-theta, theta = 3 / m (Weibull modulus m)", "Weibull 1951; Bazant & Planas 1998, ch. 12", true);
    } else if (name == "rate_strength") {
      def("slope_per_decade", "-", "DIF = min(4, 1 + theta log10(eps_dot / 10 /s)) above 10 /s (a bounded log-linear rate law)",
           "Zhang & Zhao 2014, Rock Mech. Rock Eng. 47, 1411", true);
    } else if (name == "rate_threshold") {
      k.acts_alone = false;
      def("log10_threshold_factor", "-", "the rate law's threshold eps_dot_t = 10 /s x 10^theta (acts with rate_strength in a joint calibration)",
          "Zhang & Zhao 2014, Rock Mech. Rock Eng. 47, 1411 (the DIF's threshold rate)", true);
    } else if (name == "bond_friction") {
      def("tan_friction_angle", "-", "every parallel bond's shear strength tau_c = c + sigma tan(phi_b) under compression, theta = tan(phi_b)",
           "PFC linear parallel bond; Potyondy 2015, Geosyst. Eng. 18, 1", true);
    } else if (name == "interaction_range") {
      def("range_increase", "-", "bonds between sub-spheres closer than (contact_radius_factor + theta) (r_a + r_b)",
           "Scholtes & Donze 2013, J. Mech. Phys. Solids 61, 352", true);
    } else if (name == "material_scale") {
      def("log2_factor", "-", "the particle's moduli, bond stiffness and bond strengths x 2^theta (a BPM calibrated to a rock's E and UCS)",
           "Potyondy & Cundall 2004, Int. J. Rock Mech. Min. Sci. 41, 1329, sec. 3.1", true);
    } else if (name == "stiffness_scale" || name == "strength_scale") {
      def(name == "stiffness_scale" ? "log2_stiffness_factor" : "log2_strength_factor", "-",
          std::string(name == "stiffness_scale" ? "the particle's moduli and bond stiffness" : "every bond's strengths") + " x 2^theta",
           "Potyondy & Cundall 2004, Int. J. Rock Mech. Min. Sci. 41, 1329, sec. 3.1", true);
    } else if (name == "bond_flaws") {
      def("inverse_weibull_modulus", "-", "each bond's strengths x a Weibull factor of mean 1 and modulus m = 1 / theta", "Weibull 1951", true);
    } else if (name == "comminution") {
      def("inverse_energy_scale_kg_j", "kg/J", "crushed share 1 - exp(-theta e), e the specific wall-contact loading energy; t10 = 0.3",
           "Narayanan & Whiten 1988, Trans. IMM C 97, 115 (t10 model)", false);
    } else if (name == "velocity_bias") {
      def("velocity_bias", "-", "measured velocity = true (1 + theta)", "Hartley & Zisserman 2004, sec. 6.1", false);
    } else if (name == "fines_lost") {
      def("fines_lost", "-", fmt::format("share theta of the mass passing {:g} mm lost in collection", s.fines_below_mm), "ASTM C136 sec. 8.2", false);
      k.wholesale_at = 1.0;
      k.wholesale_means = fmt::format("every model fragment passing {:g} mm deleted", s.fines_below_mm);
    } else if (name == "sizing_bias") {
      def("sizing_bias", "-", "optical sizes above 4.75 mm x (1 + theta)", "Maerz, Palangio & Franklin 1996 (WipFrag)", false);
    } else {
      r.fail(kv.first, path, "expected one of size_strength, rate_strength, bond_friction, interaction_range, material_scale, stiffness_scale, strength_scale, bond_flaws, "
                   "rate_threshold, comminution, velocity_bias, fines_lost, sizing_bias");
    }
    if (name == "bond_flaws" && k.hi > 1.0) r.fail(n, path + ".hi", "expected hi <= 1 (theta = 1 / m, Weibull modulus m >= 1)");
    if (k.simulated) {
      const bool log_factor = name == "material_scale" || name == "stiffness_scale" || name == "strength_scale" || name == "rate_threshold";
      if (k.lo != 0.0 && !(s.joint.on && log_factor))
        r.fail(n, path + ".lo", s.joint.on ? "expected lo = 0 (only the log factors material_scale, stiffness_scale, strength_scale, rate_threshold may go below the model as given)"
                                           : "expected lo = 0 for a simulated effect (its grid runs above the base model; a joint calibration may range below it)");
      if (!n["grid"] || !n["grid"].IsSequence() || n["grid"].size() == 0) r.fail(n, path + ".grid", "expected the parameter values to run (a simulated effect)");
      for (size_t i = 0; i < n["grid"].size(); ++i) {
        const double g = r.number(n["grid"][i], path + ".grid", nullptr, "");
        if (!(g != 0.0 && g >= k.lo && g <= k.hi)) r.fail(n["grid"][i], path + ".grid", "expected values in [lo, hi] other than 0");
        if (!k.grid.empty() && !(g > k.grid.back())) r.fail(n["grid"][i], path + ".grid", "expected increasing values");
        k.grid.push_back(g);
      }
    } else if (n["grid"]) {
      r.fail(n["grid"], path + ".grid", "expected no grid: a post-run effect is evaluated at any parameter");
    }
    if (const YAML::Node fk = n["keys"]) read_fixed_keys(r, fk, path, s, k);
    s.candidates.push_back(k);
  }
  const auto has = [&s](const char* n) { return std::any_of(s.candidates.begin(), s.candidates.end(), [n](const LoopCandidate& k) { return k.name == n; }); };
  if (has("rate_threshold") && !(s.joint.on && has("rate_strength")))
    r.fail(c["rate_threshold"], "candidates.rate_threshold", "expected it in a joint calibration beside rate_strength (it sets that law's threshold)");
  for (const auto& k : s.candidates)
    for (const auto& [key, value] : k.fixed_keys)
      if (k.name == "rate_strength" && key == "threshold_rate_s" && has("rate_threshold"))
        r.fail(c["rate_strength"]["keys"]["threshold_rate_s"], "candidates.rate_strength.keys.threshold_rate_s", "expected no fixed threshold beside the rate_threshold candidate (it fits it)");
  if (s.joint.on) {
    if (s.candidates.size() > 6) r.fail(root["joint"], "joint", fmt::format("expected at most 6 candidates in a joint calibration (every candidate is one of its parameters; {} given)", s.candidates.size()));
    const int d = static_cast<int>(s.candidates.size());
    if (s.joint.design_points < d + 2) r.fail(root["joint"], "joint.design_points", fmt::format("expected at least {} design points (parameters + 2) for {} parameters", d + 2, d));
    if (!s.design_diameters_m.empty()) r.fail(root["design"], "design", "expected no design grid with a joint calibration (it has no shot to make next)");
  }
  return s;
}

std::vector<std::string> resolution_overrides(const std::filesystem::path& scenario, double scale) {
  if (scale == 1.0) return {};
  const sim::Scenario s = sim::load_scenario(scenario, {}, std::nullopt, false);
  if (!s.particle.present) throw InputError(scenario.string(), 0, "cohesive_particle", "expected a cohesive particle (the loop's model)");
  // The scenario's own resolution key (sub-spheres, discs x s, stiffness per area / s), on top of the file's.
  return {fmt::format("cohesive_particle.resolution_scale={:.17g}", s.particle.spec.resolution_scale * scale)};
}

namespace detail {

using Keys = std::vector<std::pair<std::string, double>>;  // an effect's keys and values

// An effect's override "effects.NAME={...}" with more keys added inside its braces.
std::string with_keys(std::string o, const Keys& keys) {
  if (keys.empty() || o.empty() || o.back() != '}') return o;
  o.pop_back();
  for (const auto& [key, value] : keys) o += fmt::format(", {}: {:.17g}", key, value);
  return o + "}";
}

// The candidate's override at theta, with any extra keys (another candidate's, merged in) and then its
// own fixed ones (candidates.NAME.keys).
std::vector<std::string> overrides_with_keys(const LoopSettings& st, const std::string& name, double theta, const Keys& extra) {
  if (theta == 0.0) return {};
  const auto k = std::find_if(st.candidates.begin(), st.candidates.end(), [&name](const LoopCandidate& c) { return c.name == name; });
  std::vector<std::string> o = candidate_overrides_plain(st, name, theta);
  for (auto& x : o) x = with_keys(with_keys(std::move(x), extra), k == st.candidates.end() ? Keys{} : k->fixed_keys);
  return o;
}

std::vector<std::string> candidate_overrides(const LoopSettings& st, const std::string& name, double theta) {
  return overrides_with_keys(st, name, theta, {});
}

std::vector<std::string> candidate_overrides_plain(const LoopSettings& st, const std::string& name, double theta) {
  if (name == "size_strength")
    return {fmt::format("effects.size_strength={{weibull_modulus: {:.17g}, reference_diameter_m: {:.17g}}}", 3.0 / theta, st.reference_diameter_m)};
  if (name == "rate_strength") return {fmt::format("effects.rate_strength={{slope_per_decade: {:.17g}}}", theta)};
  if (name == "stiffness_scale" || name == "strength_scale") return {fmt::format("effects.{}={{factor: {:.17g}}}", name, std::exp2(theta))};
  if (name == "bond_flaws") return {fmt::format("effects.bond_flaws={{weibull_modulus: {:.17g}}}", 1.0 / theta)};
  if (name == "bond_friction") return {fmt::format("effects.bond_friction={{friction_angle_deg: {:.17g}}}", std::atan(theta) * 180.0 / std::numbers::pi)};
  if (name == "interaction_range") return {fmt::format("effects.interaction_range={{increase: {:.17g}}}", theta)};
  if (name == "material_scale") return {fmt::format("effects.material_scale={{factor: {:.17g}}}", std::exp2(theta))};
  return {};
}

std::vector<std::string> set_overrides(const LoopSettings& st, const std::vector<std::string>& names, const std::vector<double>& thetas) {
  double threshold_log10 = 0.0;
  for (size_t j = 0; j < names.size(); ++j)
    if (names[j] == "rate_threshold") threshold_log10 = thetas[j];
  std::vector<std::string> o;
  for (size_t j = 0; j < names.size(); ++j) {
    // rate_threshold sets rate_strength's threshold (alone it changes nothing; docs/loop.md).
    const bool merge = names[j] == "rate_strength" && threshold_log10 != 0.0;
    for (const auto& x : overrides_with_keys(st, names[j], thetas[j], merge ? Keys{{"threshold_rate_s", 10.0 * std::pow(10.0, threshold_log10)}} : Keys{}))
      o.push_back(x);
  }
  return o;
}

void apply_post(const std::string& name, double theta, PostParams& p) {
  if (theta == 0.0) return;
  if (name == "comminution") {
    p.comminution.on = true;
    p.comminution.threshold_j_kg = 0.0;
    p.comminution.energy_scale_j_kg = 1.0 / theta;
    p.comminution.t10 = 0.3;
  } else if (name == "velocity_bias") {
    p.measurement.velocity_bias = theta;
  } else if (name == "fines_lost") {
    p.measurement.fines_lost = theta;
  } else if (name == "sizing_bias") {
    p.measurement.sizing_bias = theta;
  }
}

PostParams candidate_post(const LoopSettings& st, const std::string& name, double theta) {
  PostParams p;
  p.measurement.fines_below_mm = st.fines_below_mm;
  p.measurement.optical_above_mm = kOpticalAboveMm;
  apply_post(name, theta, p);
  return p;
}

double dynamic_strength_at(const Shot& s, double rate_s) {
  const size_t n = s.dynamic_rate_s.size();
  if (n == 0) throw std::logic_error("loop: a dynamic strength asked of a shot without SHPB runs");
  double mean_x = 0.0, mean_y = 0.0;
  for (size_t i = 0; i < n; ++i) mean_x += std::log10(s.dynamic_rate_s[i]) / static_cast<double>(n), mean_y += s.dynamic_mpa[i] / static_cast<double>(n);
  double sxy = 0.0, sxx = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double dx = std::log10(s.dynamic_rate_s[i]) - mean_x;
    sxy += dx * (s.dynamic_mpa[i] - mean_y), sxx += dx * dx;
  }
  return sxx > 1e-12 ? mean_y + sxy / sxx * (std::log10(rate_s) - mean_x) : mean_y;  // rates equal to rounding: the mean
}

std::string file_text(const std::filesystem::path& f) {
  std::ifstream in(f, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::vector<double> sieve_series(const MeasuredCondition& c) {
  std::vector<double> s = c.sieve_mm.empty() ? sim::sieve_series_mm() : c.sieve_mm;
  if (s.empty() || s.back() != 0.0) s.push_back(0.0);
  return s;
}

double mass_share(const std::vector<double>& sieve_mm, const std::vector<double>& w, double lo_mm, double hi_mm) {
  double share = 0.0;
  for (size_t k = 0; k < sieve_mm.size(); ++k) {
    const double upper = k == 0 ? 1e300 : sieve_mm[k - 1];  // class k holds (sieve_mm[k], upper]
    if (sieve_mm[k] >= lo_mm - 1e-9 && upper <= hi_mm + 1e-9) share += w[k];
  }
  return share;
}

void ratios(const std::vector<double>& sieve_mm, const std::vector<double>& w, double feed_diameter_m, Shot& s) {
  sim::SieveAnalysis a;
  a.sieve_mm = sieve_mm;
  a.retained_mass_fraction = w;
  sim::ratios_from_fractions(a, feed_diameter_m);  // paper eqs. 10, 11
  s.crushing_ratio = a.crushing_ratio;
  s.sand_ratio = a.sand_ratio;
}

sim::SieveAnalysis sieve_shot(const sim::BreakageRecord& r, const MeasuredCondition& c, const PostParams& p) {
  std::vector<sim::SizedMass> pieces;
  std::vector<sim::Progeny> fines;
  sim::comminute(r, p.comminution, pieces, fines);
  sim::SieveAnalysis a;
  measured_psd(sieve_series(c), pieces, fines, r.feed_diameter_m, p.measurement, &a);
  return a;
}

Shot observe_sieved(const sim::SieveAnalysis& a, double feed_diameter_m, double speed_m_s, const MeasuredCondition& c, const PostParams& p) {
  Shot s;
  s.psd = lose_fines(a.sieve_mm, a.retained_mass_fraction, p.measurement);
  s.pieces = a.pieces;
  ratios(a.sieve_mm, s.psd, feed_diameter_m, s);
  s.velocity_mps = measured_velocity(speed_m_s, p.measurement);
  s.mass_share = c.mass_share ? mass_share(a.sieve_mm, s.psd, c.mass_share_lo_mm, c.mass_share_hi_mm) : 0.0;
  return s;
}

Shot observe(const sim::BreakageRecord& r, double speed_m_s, const MeasuredCondition& c, const PostParams& p) {
  return observe_sieved(sieve_shot(r, c, p), r.feed_diameter_m, speed_m_s, c, p);
}

std::string sieve_key(const PostParams& p) {
  const sim::ComminutionEffect& m = p.comminution;
  return fmt::format("{}|{:.17g}|{:.17g}|{:.17g}|{:.17g}|{:.17g}", m.on ? 1 : 0, m.threshold_j_kg, m.energy_scale_j_kg, m.t10,
                     p.measurement.sizing_bias, p.measurement.optical_above_mm);
}

}  // namespace detail
}  // namespace crushlab::loop
