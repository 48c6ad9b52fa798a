// `crushlab synth-lab`: a lab in software with an effect hidden in it. Each shot is simulated finer
// than the loop's model and with other seeds (no inverse crime), the hidden effect on; the gas gun's
// speed scatters by 2 % from shot to shot; the velocity is measured from rendered flight frames by
// imaging/, the coarse fraction (retained on 4.75 mm) weighed and split over its classes by the
// sizes measured on its rendered tray photo, the finer classes weighed from the sieves (scale
// precision 2 mg per class). The measured file names no effect; the truth goes to a file of its own.
#include <fmt/format.h>
#include <omp.h>

#include <atomic>
#include <cmath>
#include <exception>
#include <fstream>
#include <optional>
#include <random>

#include "crushlab/imaging.hpp"
#include "crushlab/loop/model_loop.hpp"
#include "crushlab/render.hpp"
#include "crushlab/sim.hpp"
#include "loop_model.hpp"

namespace crushlab::loop {

namespace fs = std::filesystem;

namespace {

using imaging::kLabSieveMm;
constexpr double kSpeedScatter = 0.02;     // relative, per shot (gas gun)
constexpr double kScalePrecisionKg = 2e-6; // per weighed class

// Portable uniform and normal deviates (the standard library's distributions differ between
// implementations; mt19937_64's output does not).
struct Rng {
  std::mt19937_64 g;
  explicit Rng(std::uint64_t seed) : g(seed) {}
  double uniform() { return static_cast<double>(g() >> 11) * 0x1.0p-53; }
  double normal() {  // Box & Muller 1958
    const double u = 1.0 - uniform(), v = uniform();
    return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * M_PI * v);
  }
  double between(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double sign() { return uniform() < 0.5 ? -1.0 : 1.0; }
};

struct Hidden {
  std::string effect, parameter, unit;
  double value = 0.0;
};

// The hidden effect's parameter: given (NAME=VALUE), or random in a range where it moves the
// observables beyond their noise.
Hidden draw(const std::string& effect, const std::optional<double>& given, Rng& rng, const LoopSettings& st) {
  Hidden h{effect, "", "-", 0.0};
  if (given && (effect == "batch_strength" || effect == "bond_stiffness") && !(std::abs(*given) <= 2.0))
    throw InputError("--effect", 0, effect, "expected a log factor in [-2, 2]");
  if (effect == "batch_strength") {
    h.parameter = "log_strength_factor";
    h.value = given ? *given : rng.between(0.4, 0.6);
    return h;
  }
  if (effect == "bond_stiffness") {
    h.parameter = "log_stiffness_factor";
    h.value = given ? *given : rng.between(0.5, 0.8);
    return h;
  }
  const LoopCandidate* lib = nullptr;
  for (const auto& c : st.candidates)
    if (c.name == effect) lib = &c, h.parameter = c.parameter, h.unit = c.unit;
  if (given && lib && !(*given >= lib->lo && *given <= lib->hi))
    throw InputError("--effect", 0, effect, fmt::format("expected a value in the candidate's range [{:g}, {:g}] (assets/loop/loop.yaml)", lib->lo, lib->hi));
  if (effect == "size_strength") h.value = rng.between(0.6, 1.1);
  else if (effect == "rate_strength") h.value = rng.between(0.3, 0.8);
  else if (effect == "bond_friction") h.value = rng.between(0.4, 1.0);
  else if (effect == "interaction_range") h.value = rng.between(0.1, 0.25);
  else if (effect == "material_scale") h.value = rng.between(1.5, 3.5);
  else if (effect == "comminution") h.value = rng.between(0.004, 0.012);
  else if (effect == "velocity_bias") h.value = rng.sign() * rng.between(0.05, 0.15);
  else if (effect == "fines_lost") h.value = rng.between(0.5, 0.9);
  else if (effect == "sizing_bias") h.value = rng.sign() * rng.between(0.12, 0.25);
  else throw InputError("--effect", 0, "", "expected none or NAME[=VALUE][+NAME[=VALUE]...] with NAME one of: " + fmt::format("{}", fmt::join(synth_effect_names(), ", ")));
  if (given) h.value = *given;
  return h;
}

// "none" or NAME[=VALUE][+NAME[=VALUE]...]; each effect draws from a stream of its own (the seed and
// its name), so its value does not depend on the others or their order.
std::vector<Hidden> parse_effects(const std::string& spec, std::uint64_t seed, const LoopSettings& st) {
  std::vector<Hidden> out;
  if (spec == "none") return out;
  size_t at = 0;
  while (at <= spec.size()) {
    const size_t plus = std::min(spec.find('+', at), spec.size());
    const std::string term = spec.substr(at, plus - at);
    const size_t eq = term.find('=');
    std::optional<double> given;
    if (eq != std::string::npos) {
      const std::string v = term.substr(eq + 1);
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      if (v.empty() || end != v.c_str() + v.size() || !std::isfinite(x)) throw InputError("--effect", 0, term, "expected NAME=VALUE with a number as VALUE");
      given = x;
    }
    const std::string name = term.substr(0, eq);
    for (const auto& h : out)
      if (h.effect == name) throw InputError("--effect", 0, name, "expected each effect once");
    std::uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a of the name (portable, unlike std::hash)
    for (unsigned char ch : name) h = (h ^ ch) * 0x100000001b3ULL;
    Rng rng(0xeffec7000ULL + seed + h);
    out.push_back(draw(name, given, rng, st));
    at = plus + 1;
  }
  return out;
}

struct Cond {
  std::string name;
  double diameter_m, speed_m_s;
};

std::vector<Cond> lab_conditions(bool quick) {
  if (quick) return {{"d15_v15", 0.015, 15}, {"d10_v20", 0.010, 20}, {"d20_v20", 0.020, 20}, {"d15_v25", 0.015, 25}, {"d15_v30", 0.015, 30}};
  return {{"d15_v20", 0.015, 20}, {"d15_v30", 0.015, 30}, {"d15_v40", 0.015, 40}, {"d15_v50", 0.015, 50},
          {"d10_v45", 0.010, 45}, {"d14_v45", 0.014, 45}, {"d18_v45", 0.018, 45}, {"d22_v45", 0.022, 45}};
}

std::string list(const std::vector<double>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += fmt::format("{}{:.6g}", i ? ", " : "", v[i]);
  return s + "]";
}

}  // namespace

std::vector<std::string> synth_effect_names() {
  return {"size_strength", "rate_strength", "bond_friction", "interaction_range", "material_scale", "comminution", "velocity_bias", "fines_lost", "sizing_bias",
          "batch_strength", "bond_stiffness"};
}

namespace {

// What the lab measured of one shot before any hidden measurement effect: the breakage record, the
// velocity from the flight frames, and the fragments its tray photo shows (sizes and masses).
struct LabShot {
  nlohmann::json breakage_record;
  bool velocity_measured = false;
  double velocity_mps = 0.0;
  std::vector<imaging::Particle> photo;
};

nlohmann::json to_json(const LabShot& s) {
  nlohmann::json photo = nlohmann::json::array();
  for (const auto& q : s.photo) photo.push_back({q.sieve_mm, q.mass_kg});
  return {{"breakage_record", s.breakage_record}, {"velocity_measured", s.velocity_measured}, {"velocity_mps", s.velocity_mps}, {"photo", photo}};
}

LabShot from_json(const nlohmann::json& j) {
  LabShot s;
  s.breakage_record = j.at("breakage_record");
  s.velocity_measured = j.at("velocity_measured").get<bool>();
  s.velocity_mps = j.at("velocity_mps").get<double>();
  for (const auto& q : j.at("photo")) {
    imaging::Particle p;
    p.sieve_mm = q.at(0).get<double>();
    p.mass_kg = q.at(1).get<double>();
    s.photo.push_back(p);
  }
  return s;
}

// Renders and measures a simulated shot: its flight frames (velocity) and, when it left fragments
// retained on the lab sieve, its tray photo.
LabShot measure_shot(const fs::path& run, const nlohmann::json& sum, const SynthOptions& opt) {
  LabShot out;
  out.breakage_record = sum["breakage_record"];
  render::RenderRunOptions fo;
  fo.run_dir = run;
  fo.out_dir = run / "flight";
  fo.rig = render::load_camera_rig(opt.flight_camera);
  fo.fps = fo.rig->fps;
  fo.to_us = 0.0;
  fo.threads = opt.threads;
  fo.replace_outputs = true;  // the shot owns its folders
  render::render_run(fo);
  const sim::Scenario s = sim::load_scenario(run / "scenario.yaml", {}, std::nullopt, false);
  const imaging::FlightVelocity fv = imaging::measure_flight(fo.out_dir, run / "flight_size", opt.sizing_file, opt.threads,
                                                             cv::Vec3d(s.particle.centre_m.x(), s.particle.centre_m.y(), s.particle.centre_m.z()));
  out.velocity_measured = fv.measured;
  out.velocity_mps = fv.velocity_mps;
  const sim::BreakageRecord rec = sim::breakage_record_from_json(out.breakage_record);
  bool coarse = false;
  for (const auto& f : rec.fragments) coarse = coarse || imaging::retained_on_lab_sieve(1e3 * f.sieve_size_m);
  if (!coarse) return out;
  render::RenderRunOptions to;
  to.run_dir = run;
  to.out_dir = run / "tray_coarse";
  to.rig = render::load_camera_rig(opt.tray_camera);
  to.scene = "tray";
  to.min_sieve_mm = kLabSieveMm;
  to.threads = opt.threads;
  to.replace_outputs = true;
  render::render_run(to);
  out.photo = imaging::size_tray_photo(to.out_dir / "tray.png", run / "tray_coarse_size", opt.sizing_file, opt.threads).particles;
  return out;
}

// The shots: simulated (hidden simulated effects on) and measured, or read from the lab cache.
std::vector<LabShot> lab_shots(const std::vector<sim::RunJob>& jobs, const fs::path& work, const SynthOptions& opt) {
  std::vector<LabShot> shots(jobs.size());
  std::vector<fs::path> cached(jobs.size());
  std::vector<sim::RunJob> todo;
  std::vector<size_t> where;
  sim::PackCache packs;  // the key check below builds each scenario; the runs reuse its packing
  const std::string rigs = detail::file_text(opt.flight_camera) + detail::file_text(opt.tray_camera) + detail::file_text(opt.sizing_file);
  for (size_t i = 0; i < jobs.size(); ++i) {
    if (!opt.cache_dir.empty()) {
      const sim::Scenario s = sim::load_scenario(jobs[i].scenario, jobs[i].overrides, jobs[i].seed, true, {}, &packs);
      cached[i] = opt.cache_dir / ("lab_" + sim::scenario_key(sim::run_cache_text(s) + "\n# synth-lab shot\n" + rigs) + ".json");
      if (fs::is_regular_file(cached[i])) {
        shots[i] = from_json(nlohmann::json::parse(detail::file_text(cached[i])));
        continue;
      }
    }
    todo.push_back(jobs[i]);
    where.push_back(i);
  }
  if (todo.empty()) return shots;
  sim::JobOptions jo;
  jo.out_dir = work;
  jo.threads = opt.threads;
  jo.breakage_record = true;
  jo.end_state = true;  // measure_shot renders the tray from the run's end
  jo.packs = &packs;
  if (opt.progress) jo.progress = [&](int d, int t) { return opt.progress("shots", d, t); };
  const std::vector<nlohmann::json> sums = sim::run_jobs(todo, jo);
  for (size_t q = 0; q < todo.size(); ++q)
    if (sums[q].is_null() || sums[q].value("status", "complete") != "complete")
      throw std::runtime_error("synth-lab: shot " + (work / todo[q].dir).string() + " did not complete");
  if (!opt.cache_dir.empty()) fs::create_directories(opt.cache_dir);
  // One shot per thread, each rendered in its own OSMesa context and sized with one thread (a shot's
  // measurement does not depend on which thread makes it, nor on the order).
  SynthOptions one = opt;
  one.threads = 1;
  std::atomic<int> done{0};
  std::exception_ptr first_error;
#pragma omp parallel for schedule(dynamic, 1) num_threads(std::max(1, opt.threads))
  for (int q = 0; q < static_cast<int>(todo.size()); ++q) {
    try {
      shots[where[q]] = measure_shot(work / todo[q].dir, sums[q], one);
      if (!opt.cache_dir.empty()) write_json_atomic(cached[where[q]], to_json(shots[where[q]]));
    } catch (...) {
#pragma omp critical(crushlab_synth_error)
      if (!first_error) first_error = std::current_exception();
    }
    const int d = ++done;
    if (opt.progress && omp_get_thread_num() == 0) opt.progress("measurements", d, static_cast<int>(todo.size()));
  }
  if (first_error) std::rethrow_exception(first_error);
  return shots;
}

}  // namespace

nlohmann::json synth_lab(const SynthOptions& opt) {
  const LoopSettings st = load_loop_settings(opt.settings);
  const ModeSettings lab = opt.quick ? st.lab_quick : st.lab_full;
  // The shots (speeds, noise) draw from a stream of their own, apart from the hidden parameters', so
  // that data sets with different measurement effects and the same seed share their shots (and the
  // lab cache).
  Rng rng(0x5eed0000ULL + opt.seed);
  const std::vector<Hidden> hidden = parse_effects(opt.effect, opt.seed, st);
  const std::vector<Cond> conds = lab_conditions(opt.quick);
  const fs::path work = opt.work_dir.empty() ? opt.out_file.parent_path() / (opt.out_file.stem().string() + "_lab") : opt.work_dir;
  fs::create_directories(work);
  const std::vector<std::string> res = resolution_overrides(opt.model, lab.resolution_scale);
  const sim::Scenario model0 = sim::load_scenario(opt.model, {}, std::nullopt, false);
  const sim::Scenario lab_model = sim::load_scenario(opt.model, res, std::nullopt, false);  // at the lab's resolution
  detail::PostParams post = detail::candidate_post(st, "", 0.0);
  for (const auto& h : hidden) detail::apply_post(h.effect, h.value, post);

  // The shots: the simulation of each, with its scattered speed and the hidden simulated effects.
  std::vector<sim::RunJob> jobs;
  std::vector<double> speeds;
  for (size_t k = 0; k < conds.size(); ++k) {
    const double sign = k % 2 == 0 ? 1.0 : -1.0;  // batch_strength: alternate batches, stronger and weaker
    for (int r = 0; r < lab.repeats; ++r) {
      sim::RunJob j;
      j.scenario = opt.model;
      j.overrides = res;
      const double v = conds[k].speed_m_s * (1.0 + kSpeedScatter * rng.normal());
      speeds.push_back(v);
      j.overrides.push_back(fmt::format("cohesive_particle.diameter_m={:.17g}", conds[k].diameter_m));
      j.overrides.push_back(fmt::format("impact.speed_m_s={:.17g}", v));
      for (const auto& h : hidden) {
        for (const auto& o : detail::candidate_overrides(st, h.effect, h.value)) j.overrides.push_back(o);
        if (h.effect == "batch_strength")
          for (const auto& b : model0.bond_classes) {
            const double f = std::exp(sign * h.value);
            j.overrides.push_back(fmt::format("bond_classes.{}.normal_strength_pa={:.17g}", b.name, f * b.normal_strength_pa));
            j.overrides.push_back(fmt::format("bond_classes.{}.shear_strength_pa={:.17g}", b.name, f * b.shear_strength_pa));
          }
        if (h.effect == "bond_stiffness")  // after the resolution overrides: the last value of a key holds
          for (const auto& b : lab_model.bond_classes) {
            const double f = std::exp(h.value);
            j.overrides.push_back(fmt::format("bond_classes.{}.normal_stiffness_n_m3={:.17g}", b.name, f * b.normal_stiffness_n_m3));
            j.overrides.push_back(fmt::format("bond_classes.{}.shear_stiffness_n_m3={:.17g}", b.name, f * b.shear_stiffness_n_m3));
          }
      }
      j.seed = lab.seed_base + 1000 * opt.seed + 10 * k + r;
      j.dir = fmt::format("shots/{}_r{}", conds[k].name, r);
      j.cost = std::pow(conds[k].diameter_m, 3) * v;
      jobs.push_back(j);
    }
  }
  const std::vector<LabShot> shots = lab_shots(jobs, work, opt);

  // The measurement chain per shot, the hidden measurement effects on.
  std::string yaml = fmt::format("# Made by `crushlab synth-lab` (seed {}{}): simulated shots measured through the render -> imaging chain.\n"
                                 "schema: 2\nname: synth_lab_{}\nmaterial: limestone\nconditions:\n",
                                 opt.seed, opt.quick ? ", quick" : "", opt.seed);
  nlohmann::json truth_shots = nlohmann::json::array();
  int shot = 0;
  for (size_t k = 0; k < conds.size(); ++k) {
    MeasuredCondition mc;  // the default sieve series
    const std::vector<double> series = detail::sieve_series(mc);
    const std::vector<double> apertures(series.begin(), series.end() - 1);
    std::vector<std::vector<double>> psd;
    std::vector<double> pieces, cr, sand, vel;
    for (int r = 0; r < lab.repeats; ++r, ++shot) {
      const LabShot& ls = shots[shot];
      const sim::BreakageRecord rec = sim::breakage_record_from_json(ls.breakage_record);
      if (ls.velocity_measured) vel.push_back(measured_velocity(ls.velocity_mps, post.measurement));
      // The fragments after the (hidden) comminution: the coarse ones weighed and photographed, the rest sieved.
      std::vector<sim::SizedMass> frags, fine_pieces;
      std::vector<sim::Progeny> fines;
      sim::comminute(rec, post.comminution, frags, fines);
      double coarse_kg = 0.0;
      for (const auto& f : frags)
        if (imaging::retained_on_lab_sieve(1e3 * f.sieve_size_m)) coarse_kg += f.mass_kg;
        else if (f.mass_kg > 0.0) fine_pieces.push_back(f);
      const sim::SieveAnalysis sieved = sim::sieve_analysis(fine_pieces, fines, rec.feed_diameter_m, kLabSieveMm, series);
      std::vector<double> kg = sieved.retained_mass_kg;
      for (double& w : kg) w = std::max(0.0, w + (w > 0.0 ? kScalePrecisionKg * rng.normal() : 0.0));
      int n_pieces = 0;
      if (coarse_kg > 0.0) {
        std::vector<imaging::Particle> det = ls.photo;
        for (auto& q : det) {
          q.sieve_mm *= 1.0 + post.measurement.sizing_bias;  // the (hidden) image-sizing bias
          if (imaging::retained_on_lab_sieve(q.sieve_mm)) ++n_pieces;
        }
        const double weighed = coarse_kg + kScalePrecisionKg * rng.normal();
        kg = imaging::lab_psd_kg(apertures, kg, weighed, det);
      }
      std::vector<double> w = lose_fines(series, imaging::mass_shares(kg), post.measurement);
      detail::Shot sh;
      detail::ratios(series, w, rec.feed_diameter_m, sh);
      psd.push_back(w);
      pieces.push_back(n_pieces);
      cr.push_back(sh.crushing_ratio);
      sand.push_back(sh.sand_ratio);
      truth_shots.push_back({{"condition", conds[k].name}, {"repeat", r}, {"seed", jobs[shot].seed}, {"speed_m_s", speeds[shot]},
                             {"velocity_measured", ls.velocity_measured}, {"fragments", rec.fragments.size()}, {"run", (work / jobs[shot].dir).string()}});
    }
    yaml += fmt::format("  - name: {}\n    diameter_m: {:g}\n    speed_m_s: {:g}\n    repeats: {}\n", conds[k].name, conds[k].diameter_m, conds[k].speed_m_s, lab.repeats);
    yaml += fmt::format("    pieces: {}\n    crushing_ratio: {}\n    sand_ratio: {}\n", list(pieces), list(cr), list(sand));
    if (vel.size() >= 2) yaml += fmt::format("    velocity_mps: {}\n", list(vel));
    yaml += fmt::format("    psd:\n      sieve_mm: {}\n      retained_fraction:\n", list(apertures));
    for (const auto& p : psd) yaml += fmt::format("        - {}\n", list(p));
  }
  write_file_atomic(opt.out_file, yaml);
  nlohmann::json effects = nlohmann::json::array();
  std::vector<std::string> names;
  for (const auto& h : hidden) {
    effects.push_back({{"effect", h.effect}, {"parameter", h.parameter}, {"value", h.value}, {"unit", h.unit}});
    names.push_back(h.effect);
  }
  nlohmann::json truth = {{"schema", 2},
                          {"measured", opt.out_file.string()},
                          {"effect", names.empty() ? std::string("none") : fmt::format("{}", fmt::join(names, "+"))},
                          {"effects", effects},
                          {"seed", opt.seed},
                          {"mode", opt.quick ? "quick" : "full"},
                          {"resolution_scale", lab.resolution_scale},
                          {"shots_per_condition", lab.repeats},
                          {"speed_scatter_rel", kSpeedScatter},
                          {"scale_precision_kg", kScalePrecisionKg},
                          {"model", opt.model.string()},
                          {"shots", truth_shots}};
  if (hidden.size() == 1) truth["parameter"] = hidden[0].parameter, truth["value"] = hidden[0].value, truth["unit"] = hidden[0].unit;
  if (names.empty()) truth["value"] = 0.0;
  for (const auto& h : hidden)
    if (h.effect == "batch_strength") truth["note"] = "outside the loop's library: bond strengths x exp(+-value), alternating over the conditions in file order";
    else if (h.effect == "bond_stiffness") truth["note"] = "outside the loop's library: bond stiffnesses x exp(value) (a stiffer rock, the strengths kept)";
  fs::path tf = opt.out_file;
  tf.replace_extension(".truth.json");
  write_json_atomic(tf, truth);
  return truth;
}

}  // namespace crushlab::loop
