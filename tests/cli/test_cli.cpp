// End-to-end: the crushlab executable on small scenarios (run, campaign, loop); files and exit codes checked.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_util.hpp"

using namespace e2e;

TEST(Cli_Help, EveryCommandHasHelp) {
  const auto top = crushlab("--help");
  EXPECT_EQ(top.code, 0);
  EXPECT_NE(top.output.find("run"), std::string::npos);
  const auto run = crushlab("run --help");
  EXPECT_EQ(run.code, 0);
  EXPECT_NE(run.output.find("--set"), std::string::npos);
  EXPECT_NE(run.output.find("--out"), std::string::npos);
  for (const char* cmd : {"campaign", "render", "calibrate", "size", "validate-sizing", "compare", "score", "effects", "loop", "synth-lab", "material-test"}) {
    const auto h = crushlab(std::string(cmd) + " --help");
    EXPECT_EQ(h.code, 0) << cmd;
    if (std::string(cmd) != "effects") {
      EXPECT_NE(h.output.find("--out"), std::string::npos) << cmd;
    }
  }
}

TEST(Cli_Run, EveryVerificationScenarioWritesSummary) {
  for (const auto& entry : fs::directory_iterator(asset("verification"))) {
    if (entry.path().extension() != ".yaml") continue;
    const auto out = fresh_dir("verif_" + entry.path().stem().string());
    // Long cases are shortened: this checks the command and its files, not the physics.
    const auto r = crushlab("run " + entry.path().string() + " --out " + out.string() + " --quiet --set time.duration_s=2e-5");
    ASSERT_EQ(r.code, 0) << entry.path() << "\n" << r.output;
    std::ifstream in(out / "summary.json");
    ASSERT_TRUE(in) << entry.path();
    const auto j = nlohmann::json::parse(in);
    EXPECT_EQ(j["schema"], 1);
    EXPECT_EQ(j["status"], "complete");
    EXPECT_GT(j["performance"]["particle_steps_per_s"].get<double>(), 0.0);
    EXPECT_GT(j["time"]["step_s"].get<double>(), 0.0);
    EXPECT_TRUE(fs::exists(out / "scenario.yaml"));
    EXPECT_TRUE(fs::exists(out / "energy.csv"));
    for (const auto& [name, p] : j["probes"].items()) EXPECT_TRUE(fs::exists(out / p["csv"].get<std::string>())) << name;
    std::ifstream status(out / "run.status");
    std::string word;
    status >> word;
    EXPECT_EQ(word, "complete");
  }
}

TEST(Cli_Run, ProbeCsvAndSeedOverride) {
  const auto out = fresh_dir("probe");
  const auto r = crushlab("run " + asset("verification/hertz_sphere_plane.yaml") + " --out " + out.string() + " --quiet --seed 5");
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream csv(out / "probe_impact.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("t_s,overlap_m,normal_force_n,tangential_force_n", 0), 0u);
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_GT(rows, 150);  // the whole contact, sampled every step
  const auto j = nlohmann::json::parse(std::ifstream(out / "summary.json"));
  EXPECT_EQ(j["seed"], 5);
  EXPECT_GT(j["probes"]["impact"]["contact_duration_s"].get<double>(), 8e-4);
}

TEST(Cli_Run, UnknownKeyIsRefusedAndNothingWritten) {
  const auto dir = fresh_dir("badkey_src");
  fs::create_directories(dir);
  std::ifstream src(asset("verification/restitution.yaml"));
  std::stringstream ss;
  ss << src.rdbuf();
  std::string text = ss.str();
  text.replace(text.find("gravity_m_s2"), 12, "gravity_ms2");
  { std::ofstream(dir / "bad.yaml") << text; }
  const auto out = fresh_dir("badkey_out");
  const auto r = crushlab("run " + (dir / "bad.yaml").string() + " --out " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("bad.yaml:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("gravity_ms2"), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << "one line: " << r.output;
  EXPECT_FALSE(fs::exists(out));
}

// The UCS test to a small strain: the run directory a user gets; and a zero platen speed refused in one line.
TEST(Cli_MaterialTest, UcsWritesCurvePlotSummaryAndRefusesZeroSpeed) {
  const auto out = fresh_dir("material_ucs");
  const auto r = crushlab("material-test " + asset("material_tests/ucs.yaml") + " --out " + out.string() +
                          " --set loading.max_strain=0.004 --set specimen.length_m=0.012 --no-check --quiet --threads 2");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("complete ucs: peak"), std::string::npos) << r.output;
  for (const char* f : {"stress_strain.csv", "stress_strain.gp", "summary.json", "run.status"}) EXPECT_TRUE(fs::exists(out / f)) << f;
  std::ifstream st(out / "run.status");
  std::string status;
  st >> status;
  EXPECT_EQ(status, "complete");
  const auto again = crushlab("material-test " + asset("material_tests/ucs.yaml") + " --out " + out.string() + " --quiet");
  EXPECT_EQ(again.code, 2) << again.output;  // --out must be new or empty
  const auto bad_out = fresh_dir("material_bad");
  const auto bad = crushlab("material-test " + asset("material_tests/ucs.yaml") + " --out " + bad_out.string() + " --set loading.platen_speed_m_s=0");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.output.find("loading.platen_speed_m_s"), std::string::npos) << bad.output;
  EXPECT_EQ(std::count(bad.output.begin(), bad.output.end(), '\n'), 1) << "one line: " << bad.output;
  EXPECT_FALSE(fs::exists(bad_out));
}

TEST(Cli_Run, MissingFileAndBadOverrideAreRefused) {
  const auto out = fresh_dir("missing_out");
  auto r = crushlab("run /nonexistent/scenario.yaml --out " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("/nonexistent/scenario.yaml"), std::string::npos);
  r = crushlab("run " + asset("verification/restitution.yaml") + " --out " + out.string() + " --set pairs.0.restitution=7");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--set"), std::string::npos);
  EXPECT_NE(r.output.find("pairs.0.restitution"), std::string::npos);
  r = crushlab("run " + asset("verification/restitution.yaml") + " --out " + out.string() + " --set time.step_s=1");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("stability bound"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Cli_Run, ThreadCountDoesNotChangeResults) {
  nlohmann::json res[2];
  for (int t = 1; t <= 2; ++t) {
    const auto out = fresh_dir("threads" + std::to_string(t));
    const auto r = crushlab("run " + asset("scenarios/default.yaml") + " --out " + out.string() +
                            " --quiet --set time.duration_s=3e-5 --threads " + std::to_string(t));
    ASSERT_EQ(r.code, 0) << r.output;
    res[t - 1] = nlohmann::json::parse(std::ifstream(out / "summary.json"));
    EXPECT_EQ(res[t - 1]["performance"]["threads"], t);
    res[t - 1].erase("performance");
  }
  EXPECT_EQ(res[0], res[1]);
}

TEST(Cli_Run, InterruptLeavesMarkedPartialResult) {
  const auto out = fresh_dir("interrupt");
  // SIGINT after one second of a run that would take far longer.
  const auto r = shell("timeout --preserve-status -s INT 1 " + bin() + " run " +
                       asset("scenarios/default.yaml") + " --out " + out.string() + " --quiet --set time.duration_s=1.0");
  EXPECT_EQ(r.code, 130) << r.output;
  std::ifstream status(out / "run.status");
  std::string word;
  status >> word;
  EXPECT_EQ(word, "interrupted");
  const auto j = nlohmann::json::parse(std::ifstream(out / "summary.json"));
  EXPECT_EQ(j["status"], "interrupted");
  EXPECT_LT(j["time"]["end_time_s"].get<double>(), 1.0);
  for (const auto& e : fs::directory_iterator(out)) EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
}

namespace {
nlohmann::json without_timing(nlohmann::json j) {
  j.erase("performance");
  j.erase("plots");
  for (auto& r : j["runs"]) r.erase("wall_s");
  return j;
}
}  // namespace

TEST(Cli_Run, ImpactWritesFragmentsAndPsd) {
  const auto out = fresh_dir("impact");
  const auto r = crushlab("run " + asset("scenarios/impact.yaml") + " --out " + out.string() +
                          " --quiet --set output.vtk_every_s=2e-4");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = nlohmann::json::parse(std::ifstream(out / "summary.json"));
  // ParaView: a .pvd naming sphere and bond files per frame, each a PolyData with the documented arrays.
  ASSERT_TRUE(j.contains("paraview"));
  const int frames = j["paraview"]["frames"].get<int>();
  EXPECT_GE(frames, 3);
  std::ifstream pvd(out / "run.pvd");
  std::stringstream pss;
  pss << pvd.rdbuf();
  const std::string pvd_text = pss.str();
  EXPECT_EQ(static_cast<int>(std::count(pvd_text.begin(), pvd_text.end(), '\n')), 2 * frames + 5) << pvd_text;
  std::ifstream vtp(out / "vtk/spheres_0001.vtp");
  std::stringstream vss;
  vss << vtp.rdbuf();
  for (const char* a : {"NumberOfPoints=\"", "Name=\"fragment\"", "Name=\"part\"", "Name=\"type\"", "Name=\"radius_m\""})
    EXPECT_NE(vss.str().find(a), std::string::npos) << a;
  std::ifstream bvtp(out / "vtk/bonds_0001.vtp");
  std::stringstream bss;
  bss << bvtp.rdbuf();
  for (const char* a : {"Name=\"bond_class\"", "Name=\"broken\"", "NumberOfLines=\""}) EXPECT_NE(bss.str().find(a), std::string::npos) << a;
  for (const char* f : {"particle_spheres.csv", "particle_bonds.csv"}) EXPECT_TRUE(fs::exists(out / f)) << f;
  for (const char* key : {"crushing_ratio", "sand_ratio", "pieces", "mass_initial_kg", "mass_fragments_kg", "bonds_broken"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["psd"]["sieve_mm"].size(), 13u);
  EXPECT_EQ(j["psd"]["retained_mass_fraction"].size(), 13u);
  EXPECT_NEAR(j["mass_fragments_kg"].get<double>(), j["mass_initial_kg"].get<double>(), 1e-9 * j["mass_initial_kg"].get<double>());
  EXPECT_EQ(j["end_reason"], "settled");
  for (const char* f : {"fragments.csv", "psd.csv", "bonds_broken.csv"}) EXPECT_TRUE(fs::exists(out / f)) << f;
}

TEST(Cli_Run, ImpactSummaryIsThreadIndependent) {
  nlohmann::json res[2];
  for (int t = 1; t <= 2; ++t) {
    const auto out = fresh_dir("impact_threads" + std::to_string(t));
    const auto r = crushlab("run " + asset("scenarios/impact.yaml") + " --out " + out.string() +
                            " --quiet --set time.duration_s=2e-4 --threads " + std::to_string(t));
    ASSERT_EQ(r.code, 0) << r.output;
    res[t - 1] = nlohmann::json::parse(std::ifstream(out / "summary.json"));
    res[t - 1].erase("performance");
    res[t - 1]["particle"].erase("build_s");
  }
  EXPECT_GT(res[0]["bonds_broken"].get<int>(), 0);
  EXPECT_EQ(res[0], res[1]);
}

TEST(Cli_Campaign, PaperCampaignWithPlotsAndComparison) {
  const auto out = fresh_dir("campaign");
  const auto r = crushlab("campaign " + asset("campaigns/paper.yaml") + " --out " + out.string() + " --repeats 1 --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = nlohmann::json::parse(std::ifstream(out / "campaign.json"));
  EXPECT_EQ(j["status"], "complete");
  EXPECT_EQ(j["conditions"].size(), 8u);
  EXPECT_EQ(j["runs"].size(), 8u);
  for (const char* f : {"campaign.csv", "paper_comparison.json", "paper_comparison.md", "plots/psd.png",
                        "plots/ratios_velocity.png", "plots/ratios_size.png"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  // A campaign run is the run `crushlab run` makes of its condition and seed, and the condition's
  // statistics are its runs' (one repeat: the run's own numbers).
  const nlohmann::json* rec = nullptr;
  for (const auto& run : j["runs"])
    if (run["condition"] == "d15_v40") rec = &run;
  ASSERT_NE(rec, nullptr);
  const auto one = fresh_dir("campaign_one_run");
  const auto r1 = crushlab("run " + asset("scenarios/impact.yaml") + " --out " + one.string() + " --quiet --seed " + std::to_string((*rec)["seed"].get<long>()) +
                           " --set cohesive_particle.diameter_m=0.015 --set impact.speed_m_s=40");
  ASSERT_EQ(r1.code, 0) << r1.output;
  const auto solo = nlohmann::json::parse(std::ifstream(one / "summary.json"));
  for (const char* k : {"pieces", "bonds_broken", "fragments", "crushing_ratio", "sand_ratio"}) EXPECT_EQ((*rec)[k], solo[k]) << k;
  EXPECT_EQ((*rec)["psd_retained_mass_fraction"], solo["psd"]["retained_mass_fraction"]);
  for (const auto& c : j["conditions"])
    if (c["name"] == "d15_v40") {
      EXPECT_EQ(c["pieces"]["mean"].get<double>(), solo["pieces"].get<double>());
      EXPECT_EQ(c["crushing_ratio"]["mean"].get<double>(), solo["crushing_ratio"].get<double>());
    }
  const auto cmp = nlohmann::json::parse(std::ifstream(out / "paper_comparison.json"));
  ASSERT_GE(cmp["checks"].size(), 10u);
  for (const auto& c : cmp["checks"])
    for (const char* k : {"name", "expected", "simulated", "met"}) EXPECT_TRUE(c.contains(k)) << k;
  // Under mpirun with 2 ranks the results are the same.
  const auto out2 = fresh_dir("campaign_mpi");
  const auto m = shell("OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe -np 2 " +
                       bin() + " campaign " + asset("campaigns/paper.yaml") + " --out " + out2.string() +
                       " --repeats 1 --threads 1 --quiet");
  ASSERT_EQ(m.code, 0) << m.output;
  const auto j2 = nlohmann::json::parse(std::ifstream(out2 / "campaign.json"));
  EXPECT_EQ(j2["performance"]["mpi_ranks"], 2);
  EXPECT_EQ(without_timing(j), without_timing(j2));
}

TEST(Cli_Campaign, BadCampaignIsRefused) {
  const auto dir = fresh_dir("badcampaign");
  fs::create_directories(dir);
  { std::ofstream(dir / "c.yaml") << "schema: 1\nscenario: " << asset("scenarios/impact.yaml")
                                   << "\nconditions:\n  - {name: a, set: {impact.sped_m_s: 3}}\n"; }
  const auto r = crushlab("campaign " + (dir / "c.yaml").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("impact.sped_m_s"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
  // --scenario replaces the file's scenario (a loop's fitted_scenario.yaml): a missing one is refused,
  // an existing one is the one run (its seed and conditions from the campaign).
  { std::ofstream(dir / "ok.yaml") << "schema: 1\nscenario: " << asset("scenarios/impact.yaml") << "\nrepeats: 1\n"
                                    << "conditions:\n  - {name: a, set: {cohesive_particle.diameter_m: 0.01, impact.speed_m_s: 20}}\n"; }
  const auto missing = crushlab("campaign " + (dir / "ok.yaml").string() + " --scenario " + (dir / "none.yaml").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(missing.code, 2) << missing.output;
  EXPECT_NE(missing.output.find("none.yaml"), std::string::npos) << missing.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
  {
    std::ifstream in(asset("scenarios/impact.yaml"));
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text.replace(text.find("../meshes/"), 10, asset("meshes/"));  // the copy lives elsewhere
    std::ofstream(dir / "other.yaml") << text << "effects: {material_scale: {factor: 2}}\n";
  }
  const auto other = crushlab("campaign " + (dir / "ok.yaml").string() + " --scenario " + (dir / "other.yaml").string() + " --out " + (dir / "out").string() + " --quiet");
  ASSERT_EQ(other.code, 0) << other.output;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "out" / "campaign.json"));
  EXPECT_EQ(j["scenario"], (dir / "other.yaml").string());
}

TEST(Cli_Loop, SameAnswerUnderMpiAndBadInputRefused) {
  // One measured condition, quick sizes: the loop's outcome and numbers are the same on 1 rank with
  // 2 threads and on 2 ranks with 1 thread each (every rank gathers every run).
  const auto dir = fresh_dir("loop_cli");
  fs::create_directories(dir);
  { std::ofstream(dir / "m.yaml") << "schema: 2\nconditions:\n  - {name: d10_v20, diameter_m: 0.01, speed_m_s: 20, repeats: 3, "
                                     "pieces: [1, 0, 1], velocity_mps: [21.9, 22.1, 22.0], sand_ratio: [0.8, 0.9, 0.85]}\n"; }
  const auto r = crushlab("loop --measured " + (dir / "m.yaml").string() + " --out " + (dir / "a").string() + " --quick --threads 2 --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  auto a = nlohmann::json::parse(std::ifstream(dir / "a" / "loop.json"));
  EXPECT_EQ(a["effect"], "velocity_bias");  // 10 % fast against the set 20 m/s
  EXPECT_NEAR(a["parameters"]["velocity_bias"]["value"].get<double>(), 0.10, 0.01);
  for (const char* f : {"report.md", "residuals.csv", "plots/observables.png"}) EXPECT_TRUE(fs::exists(dir / "a" / f)) << f;
  // The resolution floors from the settings' floor seeds (10 at quick), paired at both resolutions.
  EXPECT_EQ(a["resolution_floors"]["seeds"].get<int>(), 10);
  EXPECT_TRUE(fs::exists(dir / "a" / "runs" / "floor_base" / "d10_v20_r9" / "summary.json"));
  EXPECT_TRUE(fs::exists(dir / "a" / "runs" / "floor_reference" / "d10_v20_r9" / "summary.json"));
  // One slow condition cannot reveal comminution (the walls' loading energy at 20 m/s is below what it
  // needs): the loop says so and names a faster shot of its design grid where its signature exceeds the
  // threshold. (The floors are those the null data measured: wider than the settings' here — x3.1 with
  // the measured resolution floors, where the x1.5 model and its x1.3 reference differ at this shot by
  // more than the settings' floors; still above 1 with the resolution correction of loop.yaml's quick mode.)
  const auto& unseen = a["not_identifiable_at_these_conditions"];
  ASSERT_NE(std::find(unseen.begin(), unseen.end(), "comminution"), unseen.end()) << a["reason"];
  EXPECT_GT(a["null"]["floor_scale"].get<double>(), 1.0);
  EXPECT_NE(a["reason"].get<std::string>().find("comminution: not identifiable at these conditions"), std::string::npos);
  EXPECT_TRUE(a["next_shot"]["comminution"]["reveals"].get<bool>());
  EXPECT_GT(a["next_shot"]["comminution"]["speed_m_s"].get<double>(), 20.0);
  // loop.yaml's quick mode corrects the model by the base model's paired difference from x1.3; with the
  // correction off (the same runs) the measured floors apply instead, and the answer is the same.
  ASSERT_TRUE(a["resolution_floors"].contains("correction")) << a["resolution_floors"].dump();
  EXPECT_TRUE(a["resolution_floors"]["correction"]["applied"].get<bool>());
  {
    std::ifstream in(asset("loop/loop.yaml"));
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string on = "floor_repeats: 10, resolution_correction: true}";
    ASSERT_NE(text.find(on), std::string::npos) << "loop.yaml's quick mode changed";
    text.replace(text.find(on), on.size(), "floor_repeats: 10, resolution_correction: false}");
    std::ofstream(dir / "floors.yaml") << text;
  }
  const auto f = crushlab("loop --measured " + (dir / "m.yaml").string() + " --settings " + (dir / "floors.yaml").string() + " --out " + (dir / "f").string() +
                          " --cache " + (dir / "a" / "cache").string() + " --quick --threads 2 --quiet");
  ASSERT_EQ(f.code, 0) << f.output;
  const auto fl = nlohmann::json::parse(std::ifstream(dir / "f" / "loop.json"));
  EXPECT_FALSE(fl["resolution_floors"].contains("correction"));
  EXPECT_TRUE(fl["resolution_floors"]["measured"].get<bool>());
  EXPECT_EQ(fl["runs"]["simulated_or_cached"], a["runs"]["simulated_or_cached"]);  // no run more: the same runs, read two ways
  EXPECT_EQ(fl["effect"], "velocity_bias");
  EXPECT_NEAR(fl["parameters"]["velocity_bias"]["value"].get<double>(), 0.10, 0.01);
  int moved = 0;  // the correction moves the model's numbers themselves, not only their errors
  for (size_t k = 0; k < a["conditions"].size(); ++k)
    for (size_t i = 0; i < a["conditions"][k]["observables"].size(); ++i)
      moved += std::abs(a["conditions"][k]["observables"][i]["model_before"].get<double>() - fl["conditions"][k]["observables"][i]["model_before"].get<double>()) > 1e-12;
  EXPECT_GT(moved, 0);
  // The same under MPI, on a smaller candidate set (one simulated effect beside two measurement
  // effects: a pair of small loops, not of full ones), resolution-corrected from 5 paired seeds: 1 rank
  // with 2 threads and 2 ranks with 1 thread each, both from an empty cache.
  { std::ofstream(dir / "mpi.yaml") << "schema: 1\nmodes: {quick: {resolution_scale: 1.5, repeats: 3, seed_base: 1000, reference_scale: 1.3, floor_repeats: 5, "
                                       "resolution_correction: true}}\n"
                                       "candidates: {material_scale: {lo: 0, hi: 6, grid: [1, 2]}, velocity_bias: {lo: -0.2, hi: 0.2}, "
                                       "fines_lost: {lo: 0, hi: 1}}\n"; }
  const std::string small = " loop --measured " + (dir / "m.yaml").string() + " --settings " + (dir / "mpi.yaml").string() + " --quick --quiet --out ";
  const auto ranks1 = crushlab(small + (dir / "b1").string() + " --threads 2");
  ASSERT_EQ(ranks1.code, 0) << ranks1.output;
  const auto ranks2 = shell("OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe -np 2 " + bin() + small +
                            (dir / "b2").string() + " --threads 1");
  ASSERT_EQ(ranks2.code, 0) << ranks2.output;
  auto b1 = nlohmann::json::parse(std::ifstream(dir / "b1" / "loop.json")), b2 = nlohmann::json::parse(std::ifstream(dir / "b2" / "loop.json"));
  EXPECT_GT(b1["runs"]["simulated_or_cached"].get<int>(), 1) << "the pair must run the model";
  EXPECT_EQ(b1["runs"]["simulated_or_cached"], b2["runs"]["simulated_or_cached"]);
  for (auto* j : {&b1, &b2}) {
    j->erase("performance");
    j->erase("runs");
    j->erase("plots");
  }
  EXPECT_EQ(b1, b2);
  // Honest verdicts (the same runs, from the cache): the velocity bias's range ending at +5 % leaves it
  // at its bound — partial, the bound named; no fines in the measured sand ratio drive fines_lost to 1,
  // deleting every model fine — partial, a model discrepancy, not a lab effect.
  { std::ofstream(dir / "bounded.yaml") << "schema: 1\ndesign: {diameters_m: [0.01], speeds_m_s: [20]}\n"
                                           "candidates: {velocity_bias: {lo: -0.2, hi: 0.05}, fines_lost: {lo: 0, hi: 1}}\n"; }
  auto honest = [&](const std::string& measured, const std::string& out) {
    const auto h = crushlab("loop --measured " + measured + " --settings " + (dir / "bounded.yaml").string() + " --out " + (dir / out).string() + " --cache " +
                            (dir / "a" / "cache").string() + " --quick --quiet");
    EXPECT_EQ(h.code, 0) << h.output;
    return nlohmann::json::parse(std::ifstream(dir / out / "loop.json"));
  };
  const auto bound = honest((dir / "m.yaml").string(), "bound");
  EXPECT_EQ(bound["effect"], "partial") << bound["reason"];
  EXPECT_NEAR(bound["parameters"]["velocity_bias"]["value"].get<double>(), 0.05, 5e-4);
  EXPECT_TRUE(bound["parameters"]["velocity_bias"]["at_bound"].get<bool>());
  EXPECT_NE(bound["reason"].get<std::string>().find("at its range's bound"), std::string::npos) << bound["reason"];
  { std::ofstream(dir / "nofines.yaml") << "schema: 2\nconditions:\n  - {name: d10_v20, diameter_m: 0.01, speed_m_s: 20, repeats: 3, "
                                           "pieces: [1, 0, 1], sand_ratio: [0, 0, 0]}\n"; }
  // The floors measured on null data: f scales every floor so the null sets' median chi2 is chi2_N's
  // (narrowing allowed here: min_floor_scale 0). chi2 depends on the floors only through f x floor, so
  // floors ten times wider give f ten times smaller (no reference resolution here: no measured floor
  // beside the settings'); p is calibrated.
  { std::ofstream(dir / "wide.yaml") << "schema: 1\ndesign: {diameters_m: [0.01], speeds_m_s: [20]}\n"
                                        "floors: {psd_abs: 0.03, psd_rel: 0.5, pieces: 5, crushing_ratio_rel: 0.5, sand_ratio: 0.1, velocity_rel: 0.03, mass_share: 0.2, material_rel: 0.5}\n"
                                        "null_calibration: {min_floor_scale: 0}\n"
                                        "candidates: {velocity_bias: {lo: -0.2, hi: 0.05}, fines_lost: {lo: 0, hi: 1}}\n"; }
  { std::ofstream(dir / "narrow.yaml") << "schema: 1\ndesign: {diameters_m: [0.01], speeds_m_s: [20]}\n"
                                          "floors: {psd_abs: 0.003, psd_rel: 0.05, pieces: 0.5, crushing_ratio_rel: 0.05, sand_ratio: 0.01, velocity_rel: 0.003, mass_share: 0.02, material_rel: 0.05}\n"
                                          "null_calibration: {min_floor_scale: 0}\n"
                                          "candidates: {velocity_bias: {lo: -0.2, hi: 0.05}, fines_lost: {lo: 0, hi: 1}}\n"; }
  auto null_of = [&](const char* settings, const std::string& out) {
    const auto h = crushlab("loop --measured " + (dir / "m.yaml").string() + " --settings " + (dir / settings).string() + " --out " + (dir / out).string() + " --cache " +
                            (dir / "a" / "cache").string() + " --quick --quiet");
    EXPECT_EQ(h.code, 0) << h.output;
    return nlohmann::json::parse(std::ifstream(dir / out / "loop.json"))["null"];
  };
  const auto wide = null_of("wide.yaml", "wide"), narrow = null_of("narrow.yaml", "narrow");
  ASSERT_TRUE(wide["calibrated"].get<bool>());
  const double fw = wide["floor_scale"], fn = narrow["floor_scale"];
  ASSERT_GT(fn, 0.0);
  ASSERT_LT(fn, 10.0);
  EXPECT_NEAR(fw * 10.0, fn, 1e-6 * fn) << wide.dump() << narrow.dump();
  EXPECT_NEAR(wide["chi2_observed"].get<double>(), narrow["chi2_observed"].get<double>(), 1e-6 * narrow["chi2_observed"].get<double>());
  EXPECT_EQ(narrow["decision_sets"], 50);
  EXPECT_GE(narrow["p_calibrated"].get<double>(), 1.0 / 201.0);
  const auto fines = honest((dir / "nofines.yaml").string(), "fines");
  EXPECT_EQ(fines["effect"], "partial") << fines["reason"];
  ASSERT_EQ(fines["model_discrepancies"].size(), 1u) << fines["reason"];
  EXPECT_NE(fines["model_discrepancies"][0].get<std::string>().find("fines_lost"), std::string::npos);
  // A coherent shift: three conditions (the same cached runs under three names) whose velocities are
  // each 2 sigma fast — chi2 within the noise, but a shift of every number that chi2 has little power
  // against; with no candidate that can explain it (velocity_bias left out) the outcome is unexplained.
  { std::ofstream(dir / "shift.yaml") << "schema: 1\ndesign: {diameters_m: [0.01], speeds_m_s: [20]}\ncandidates: {fines_lost: {lo: 0, hi: 1}}\n"; }
  {
    std::ofstream mf(dir / "shifted.yaml");
    mf << "schema: 2\nconditions:\n";
    for (const char* n : {"a", "b", "c"})
      mf << "  - {name: " << n << ", diameter_m: 0.01, speed_m_s: 20, repeats: 3, pieces: [1, 0, 1], sand_ratio: [0.85, 0.95, 0.9], "
        << "velocity_mps: {mean: 20.37, std: 0.3, n: 3}}\n";
  }
  const auto sh = crushlab("loop --measured " + (dir / "shifted.yaml").string() + " --settings " + (dir / "shift.yaml").string() + " --out " + (dir / "shift").string() +
                           " --cache " + (dir / "a" / "cache").string() + " --quick --quiet");
  ASSERT_EQ(sh.code, 0) << sh.output;
  const auto shift = nlohmann::json::parse(std::ifstream(dir / "shift" / "loop.json"));
  EXPECT_GT(shift["p_before"].get<double>(), 0.01) << shift["reason"];
  EXPECT_EQ(shift["effect"], "unexplained") << shift["reason"];
  ASSERT_EQ(shift["coherent_shifts"].size(), 1u) << shift["reason"];
  EXPECT_EQ(shift["coherent_shifts"][0]["observable"], "velocity");
  EXPECT_LT(shift["coherent_shifts"][0]["mean_z"].get<double>(), -1.0);  // z = (model - measured) / sd: the model slow
  // Its p from the null sets' location and spread of t = sqrt(n) mean z, not the independent normal's.
  {
    const auto& s = shift["coherent_shifts"][0];
    ASSERT_TRUE(s["calibrated_on_null"].get<bool>()) << s.dump();
    const auto& nt = shift["null"]["coherent_shift_null"]["velocity"];
    EXPECT_EQ(nt["t_mean"].get<double>(), s["null_t"]["mean"].get<double>());
    ASSERT_GT(nt["t_sd"].get<double>(), 0.0);
    const double t = s["mean_z"].get<double>() * std::sqrt(s["numbers"].get<double>());
    EXPECT_NEAR(s["p"].get<double>(), std::erfc(std::abs((t - nt["t_mean"].get<double>()) / nt["t_sd"].get<double>()) / std::sqrt(2.0)), 1e-12);
    EXPECT_NEAR(s["p_independent"].get<double>(), std::erfc(std::abs(t) / std::sqrt(2.0)), 1e-12);
  }
  // A measured file with a misspelt key: file, line and key, exit code 2.
  { std::ofstream(dir / "bad.yaml") << "schema: 2\nconditions:\n  - name: x\n    diameter_m: 0.01\n    speed_m_s: 20\n    peices: [1]\n"; }
  const auto bad = crushlab("loop --measured " + (dir / "bad.yaml").string() + " --out " + (dir / "c").string() + " --quick");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.output.find("bad.yaml:6"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("peices"), std::string::npos) << bad.output;
  // A condition with no informative number (only a velocity given exactly as set, which the model takes
  // as given): refused with its line and key, no outputs.
  { std::ofstream(dir / "flat.yaml") << "schema: 2\nconditions:\n  - {name: d10_v20, diameter_m: 0.01, speed_m_s: 20, repeats: 3, pieces: [1, 0, 1]}\n"
                                        "  - {name: given, diameter_m: 0.01, speed_m_s: 20, repeats: 3, velocity_mps: [20, 20, 20]}\n"; }
  const auto flat = crushlab("loop --measured " + (dir / "flat.yaml").string() + " --out " + (dir / "d").string() + " --cache " + (dir / "a" / "cache").string() + " --quick");
  EXPECT_EQ(flat.code, 2) << flat.output;
  EXPECT_NE(flat.output.find("flat.yaml:4"), std::string::npos) << flat.output;
  EXPECT_NE(flat.output.find("conditions.1"), std::string::npos) << flat.output;
  EXPECT_FALSE(fs::exists(dir / "d" / "loop.json"));
  const auto list = crushlab("synth-lab --list-effects");
  EXPECT_EQ(list.code, 0);
  EXPECT_NE(list.output.find("comminution\n"), std::string::npos) << list.output;
  EXPECT_NE(crushlab("synth-lab --effect moisture --out " + (dir / "s.yaml").string()).code, 0);
}

namespace {

// A small UCS cylinder of the impact model's material (8 x 16 mm) as DIR/STEM.yaml, named NAME, its loading LOADING.
void write_small_ucs(const fs::path& dir, const std::string& stem = "ucs", const std::string& name = "ucs_small",
                     const std::string& loading = "{platen_speed_m_s: 0.05, max_strain: 0.06}") {
  std::ofstream(dir / (stem + ".yaml")) << "schema: 1\nname: " << name << "\ntest: ucs\nmaterial_from: " << asset("scenarios/impact.yaml")
                                        << "\nspecimen: {diameter_m: 0.008, length_m: 0.016}\nloading: " << loading << "\n"
                                        << "platens: {file: " << asset("meshes/plate.obj") << ", scale: 0.001, material: steel}\n";
}

// The loop (DIR/SETTINGS) on one rock condition of DIR/ucs.yaml measured at `values` (each 2 % wide): its loop.json.
nlohmann::json rock_loop(const fs::path& dir, const std::string& settings, const std::string& out, const std::vector<std::pair<std::string, double>>& values) {
  {
    std::ofstream m(dir / "rock.yaml");
    m << "schema: 2\nconditions:\n  - name: rock\n    material_tests: {ucs: ucs.yaml}\n";
    for (const auto& [key, v] : values) m << "    " << key << ": {mean: " << v << ", std: " << 0.02 * v << ", n: 1}\n";
  }
  const auto r = crushlab("loop --measured " + (dir / "rock.yaml").string() + " --settings " + (dir / settings).string() + " --out " + (dir / out).string() +
                          " --cache " + (dir / "cache").string() + " --quick --threads 2 --quiet");
  EXPECT_EQ(r.code, 0) << r.output;
  return nlohmann::json::parse(std::ifstream(dir / out / "loop.json"));
}

// A number of the rock condition in loop.json: `when` model_before or model_after; -1 when absent.
double rock_model(const nlohmann::json& j, const char* obs, const char* when) {
  for (const auto& o : j["conditions"][0]["observables"])
    if (o["observable"] == obs) return o[when].get<double>();
  return -1.0;
}

}  // namespace

TEST(Cli_Loop, ShpbTestsBeyondTheModelsRatesAtFailureAreListed) {
  // A small SHPB specimen of the Savonnieres material (8 x 8 mm, x1.5, 3 seeds; about a second): its
  // pulse rises over 60 us, so at 400 /s nominal it fails during the rise, near 250 /s. A measured test
  // at 390 /s is inside the nominal rates (accepted) but beyond the model's rates at failure: its
  // strength is extrapolated, and loop.json and report.md say so; the test at 60 /s is covered.
  const auto dir = fresh_dir("loop_shpb_rates");
  fs::create_directories(dir);
  std::ofstream(dir / "shpb.yaml") << "schema: 1\nname: shpb_small\ntest: shpb\nmaterial_from: " << asset("scenarios/savonnieres.yaml")
                                   << "\nspecimen: {diameter_m: 0.008, length_m: 0.008, packing: random}\n"
                                      "loading: {strain_rates_s: [50, 400], static_rate_s: 2, ramp_s: 6.0e-5, stop_below_peak: 0.7, max_strain: 0.08, samples: 200}\n"
                                      "platens: {file: " << asset("meshes/plate.obj") << ", scale: 0.001, material: steel}\n";
  std::ofstream(dir / "rock.yaml") << "schema: 2\nconditions:\n  - name: rock\n    material_tests: {shpb: shpb.yaml}\n    specimen_scatter_rel: 0.1\n"
                                      "    dynamic_strength_mpa:\n"
                                      "      - {test: slow, strain_rate_s: 60, strain_rate_sd_s: 5, strength_mpa: 22, strength_sd_mpa: 0.1}\n"
                                      "      - {test: fast, strain_rate_s: 390, strain_rate_sd_s: 20, strength_mpa: 30, strength_sd_mpa: 0.1}\n";
  std::ofstream(dir / "loop.yaml") << "schema: 1\nmodes: {quick: {resolution_scale: 1.5, repeats: 3, seed_base: 1000}}\n"
                                      "design: {diameters_m: [0.01], speeds_m_s: [20]}\ncandidates: {velocity_bias: {lo: -0.2, hi: 0.2}}\n";
  const auto r = crushlab("loop --measured " + (dir / "rock.yaml").string() + " --settings " + (dir / "loop.yaml").string() + " --model " +
                          asset("scenarios/savonnieres.yaml") + " --out " + (dir / "out").string() + " --cache " + (dir / "cache").string() + " --quick --threads 2 --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "out" / "loop.json"));
  const auto& rates = j["shpb_rates"];
  ASSERT_EQ(rates["conditions"].size(), 1u) << rates.dump();
  const double lo = rates["conditions"][0]["model_rates_at_failure_s"][0], hi = rates["conditions"][0]["model_rates_at_failure_s"][1];
  EXPECT_LT(lo, 60.0);
  EXPECT_LT(hi, 390.0);  // failed during the rise, below the nominal 400 /s
  EXPECT_GT(hi, 60.0);
  ASSERT_EQ(rates["extrapolated"].size(), 1u) << rates.dump();
  EXPECT_EQ(rates["extrapolated"][0]["test"], "fast");
  EXPECT_NEAR(rates["extrapolated"][0]["decades_beyond"].get<double>(), std::log10(390.0 / hi), 1e-12);
  std::ifstream md(dir / "out" / "report.md");
  const std::string report((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(report.find("SHPB tests beyond the model's rates at failure"), std::string::npos) << report;
  EXPECT_NE(report.find("fast at 390 /s"), std::string::npos) << report;
}

TEST(Cli_Loop, RockTestsAsMeasuredDataHoldTheMaterial) {
  // A material condition alone: the model's material in a small UCS cylinder (8 x 16 mm, resolution
  // x1.2, 3 seeds), a new specimen per seed. Measured at the base model's own UCS and E the loop finds
  // nothing to explain; with the UCS twice as high and E as it is, it names bond friction (which
  // raises the compressive strength, the modulus unchanged) and the refit matches both numbers.
  const auto dir = fresh_dir("loop_rock");
  fs::create_directories(dir);
  write_small_ucs(dir);
  { std::ofstream(dir / "loop.yaml") << "schema: 1\nmodes: {quick: {resolution_scale: 1.2, repeats: 3, seed_base: 1000}}\n"
                                        "design: {diameters_m: [0.01], speeds_m_s: [20]}\n"
                                        "candidates: {bond_friction: {lo: 0, hi: 1.2, grid: [0.6, 1.2]}, velocity_bias: {lo: -0.2, hi: 0.2}}\n"; }
  auto loop = [&](const std::string& out, double ucs_mpa, double young_gpa) {
    return rock_loop(dir, "loop.yaml", out, {{"ucs_mpa", ucs_mpa}, {"young_gpa", young_gpa}});
  };
  const auto model = rock_model;
  const auto probe = loop("probe", 1.0, 1.0);  // any values: the model's own come back in loop.json
  const double ucs = model(probe, "ucs_mpa", "model_before"), e = model(probe, "young_gpa", "model_before");
  ASSERT_GT(ucs, 0.5);
  ASSERT_GT(e, 0.05);
  EXPECT_EQ(probe["conditions"][0]["material_tests"]["ucs"], (dir / "ucs.yaml").string());
  EXPECT_EQ(loop("own", ucs, e)["effect"], "none");
  // A test written with too short a strain limit for this material: the loop's runs are made again to
  // twice and four times the limit (the same strain per row), and its numbers are the full test's to
  // the sampling (the peak between rows); past four times it is refused with the key, nothing written.
  // (The refusal below shows a curve still rising at 0.008: the first test, written to 0.008, was extended.)
  { std::ofstream(dir / "post.yaml") << "schema: 1\nmodes: {quick: {resolution_scale: 1.2, repeats: 3, seed_base: 1000}}\n"
                                        "design: {diameters_m: [0.01], speeds_m_s: [20]}\ncandidates: {velocity_bias: {lo: -0.2, hi: 0.2}}\n"; }
  auto short_test = [&](const std::string& name, double max_strain) {
    std::ostringstream loading;
    loading << "{platen_speed_m_s: 0.05, max_strain: " << max_strain << ", samples: " << std::lround(500 * max_strain / 0.06) << "}";
    write_small_ucs(dir, name, name, loading.str());
    std::ofstream(dir / (name + "_rock.yaml")) << "schema: 2\nconditions:\n  - name: rock\n    material_tests: {ucs: " << name << ".yaml}\n"
                                               << "    ucs_mpa: {mean: " << ucs << ", std: " << 0.02 * ucs << ", n: 1}\n";
    return crushlab("loop --measured " + (dir / (name + "_rock.yaml")).string() + " --settings " + (dir / "post.yaml").string() + " --out " +
                    (dir / name).string() + " --cache " + (dir / "cache").string() + " --quick --threads 2 --quiet");
  };
  const auto extended = short_test("ucs_short", 0.008);
  ASSERT_EQ(extended.code, 0) << extended.output;
  const auto ext = nlohmann::json::parse(std::ifstream(dir / "ucs_short" / "loop.json"));
  EXPECT_NEAR(model(ext, "ucs_mpa", "model_before"), ucs, 0.01 * ucs);
  const auto refused = short_test("ucs_too_short", 0.002);
  EXPECT_EQ(refused.code, 2) << refused.output;
  EXPECT_NE(refused.output.find("ucs_too_short.yaml:6"), std::string::npos) << refused.output;
  EXPECT_NE(refused.output.find("loading.max_strain"), std::string::npos) << refused.output;
  EXPECT_NE(refused.output.find("still rises at 0.002, and run again to 0.008"), std::string::npos) << refused.output;
  EXPECT_FALSE(fs::exists(dir / "ucs_too_short" / "loop.json"));
  const auto stronger = loop("stronger", 2.0 * ucs, e);
  EXPECT_EQ(stronger["effect"], "bond_friction") << stronger["reason"];
  EXPECT_NEAR(model(stronger, "ucs_mpa", "model_after"), 2.0 * ucs, 0.08 * 2.0 * ucs);
  EXPECT_NEAR(model(stronger, "young_gpa", "model_after"), e, 0.08 * e);
  // The fitted model as a file: the material test on it (at the loop's resolution x1.2, its first seed)
  // gives the fitted strength within the repeats' scatter; its provenance names the effect and value.
  const fs::path fitted = dir / "stronger" / "fitted_scenario.yaml";
  ASSERT_TRUE(fs::exists(fitted));
  std::ifstream fitted_in(fitted);
  const std::string text((std::istreambuf_iterator<char>(fitted_in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("# In this file (effects): bond_friction tan_friction_angle = "), std::string::npos) << text;
  EXPECT_NE(text.find("\n  bond_friction: {friction_angle_deg: "), std::string::npos) << text;
  const auto mt = crushlab("material-test " + (dir / "ucs.yaml").string() + " --material " + fitted.string() +
                           " --material-set cohesive_particle.resolution_scale=1.2 --seed 1000 --no-check --quiet --out " + (dir / "fitted_ucs").string());
  ASSERT_EQ(mt.code, 0) << mt.output;
  const auto ms = nlohmann::json::parse(std::ifstream(dir / "fitted_ucs" / "summary.json"));
  EXPECT_NEAR(1e-6 * ms["macro"]["ucs_pa"].get<double>(), model(stronger, "ucs_mpa", "model_after"), 0.1 * model(stronger, "ucs_mpa", "model_after")) << ms.dump();
  // Impact observables in a material condition are refused with their key.
  { std::ofstream(dir / "bad.yaml") << "schema: 2\nconditions:\n  - name: rock\n    material_tests: {ucs: ucs.yaml}\n    pieces: [2]\n"; }
  const auto bad = crushlab("loop --measured " + (dir / "bad.yaml").string() + " --out " + (dir / "bad").string() + " --quick");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.output.find("bad.yaml:5"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("conditions.0.pieces"), std::string::npos) << bad.output;
}

// The joint calibration (assets/loop/joint.yaml's keys): two simulated effects hidden together. The
// "rock" is the model's own material with every bond's strength x1.6 and the stiffness x0.7, tested on
// specimens the loop never sees (seeds 2000-2002, at the loop's resolution): its UCS, E and nu as the
// mean and scatter of the three. One factor moves both UCS and E (the stepwise selection fits one
// simulated effect per set); on a design of joint runs and an emulator the loop names both, each 95 %
// interval (1.96 x the profile likelihood's half-width) holds its hidden value, and the fit run (the
// model at the fitted values) matches the data.
TEST(Cli_Loop, JointCalibrationFindsTwoHiddenFactorsWithIntervalsHoldingThem) {
  const auto dir = fresh_dir("loop_joint");
  fs::create_directories(dir);
  write_small_ucs(dir);
  const double strength_factor = 1.6, stiffness_factor = 0.7;
  std::map<std::string, std::vector<double>> hidden;
  for (int seed = 2000; seed < 2003; ++seed) {
    const fs::path out = dir / ("hidden_" + std::to_string(seed));
    const auto mt = crushlab("material-test " + (dir / "ucs.yaml").string() + " --material-set cohesive_particle.resolution_scale=1.2" +
                             " --material-set 'effects.strength_scale={factor: " + std::to_string(strength_factor) + "}'" +
                             " --material-set 'effects.stiffness_scale={factor: " + std::to_string(stiffness_factor) + "}'" +
                             " --seed " + std::to_string(seed) + " --no-check --quiet --out " + out.string());
    ASSERT_EQ(mt.code, 0) << mt.output;
    const auto m = nlohmann::json::parse(std::ifstream(out / "summary.json"))["macro"];
    ASSERT_FALSE(m["peak_is_last_row"].get<bool>()) << seed << ": the hidden rock's peak beyond the test's strain limit";
    hidden["ucs_mpa"].push_back(1e-6 * m["ucs_pa"].get<double>());
    hidden["young_gpa"].push_back(1e-9 * m["young_modulus_pa"].get<double>());
    hidden["poisson_ratio"].push_back(m["poisson_ratio"].get<double>());
  }
  {
    std::ofstream m(dir / "rock.yaml");
    m.precision(10);
    m << "schema: 2\nconditions:\n  - name: rock\n    material_tests: {ucs: ucs.yaml}\n";
    for (const auto& [key, v] : hidden) {
      const double mean = (v[0] + v[1] + v[2]) / 3.0;
      const double sd = std::sqrt(((v[0] - mean) * (v[0] - mean) + (v[1] - mean) * (v[1] - mean) + (v[2] - mean) * (v[2] - mean)) / 2.0);
      m << "    " << key << ": {mean: " << mean << ", std: " << sd << ", n: 3}\n";
    }
  }
  const std::string modes = "schema: 1\nmodes: {quick: {resolution_scale: 1.2, repeats: 2, seed_base: 1000}}\n";
  { std::ofstream(dir / "joint.yaml") << modes << "joint: {design_points: 6, waves: 1, wave_points: 3, validation_points: 2, seed: 11}\n"
                                          "candidates: {strength_scale: {lo: -0.5, hi: 1.2, grid: [0.5, 1.2]}, stiffness_scale: {lo: -1.0, hi: 0.5, grid: [0.5]}}\n"; }
  const auto run = crushlab("loop --measured " + (dir / "rock.yaml").string() + " --settings " + (dir / "joint.yaml").string() + " --out " + (dir / "joint").string() +
                            " --cache " + (dir / "cache").string() + " --quick --threads 2 --quiet");
  ASSERT_EQ(run.code, 0) << run.output;
  const auto r = nlohmann::json::parse(std::ifstream(dir / "joint" / "loop.json"));
  const auto model = rock_model;
  const std::vector<std::string> effects = r["effects"];
  EXPECT_EQ(effects.size(), 2u) << r["effect"] << ": " << r["reason"];
  EXPECT_NE(std::find(effects.begin(), effects.end(), "strength_scale"), effects.end()) << r["reason"];
  EXPECT_NE(std::find(effects.begin(), effects.end(), "stiffness_scale"), effects.end()) << r["reason"];
  for (const auto& [parameter, truth] : {std::pair{"log2_strength_factor", std::log2(strength_factor)}, std::pair{"log2_stiffness_factor", std::log2(stiffness_factor)}}) {
    ASSERT_TRUE(r["parameters"].contains(parameter)) << r["parameters"].dump();
    const auto& p = r["parameters"][parameter];
    EXPECT_GT(p["uncertainty"].get<double>(), 0.0) << p.dump();
    EXPECT_LT(p["uncertainty"].get<double>(), 0.15) << p.dump();  // resolved: not a flat profile passing by its width
    EXPECT_TRUE(p["identifiable"].get<bool>()) << p.dump();
    EXPECT_FALSE(p.contains("at_range_limit")) << p.dump();
    EXPECT_LE(std::abs(p["value"].get<double>() - truth), 1.96 * p["uncertainty"].get<double>()) << parameter << ": hidden " << truth << ", " << p.dump();
  }
  const auto& j = r["joint"];
  EXPECT_EQ(j["configurations"].get<int>(), 1 + 6 + 3);
  std::vector<double> theta = j["fit_run"]["theta"];
  ASSERT_EQ(theta.size(), 2u);
  // The fit run: the model at the fitted values, its chi2 within the noise as the emulator said.
  EXPECT_LT(j["fit_run"]["chi2_simulated"].get<double>(), 9.2);
  for (const char* key : {"ucs_mpa", "young_gpa"}) {
    const double measured = (hidden[key][0] + hidden[key][1] + hidden[key][2]) / 3.0;
    EXPECT_NEAR(model(r, key, "model_after"), measured, 0.08 * measured) << key;
  }
  EXPECT_GT(j["leave_one_out"]["numbers"].get<int>(), 0);
  // The validation points: predicted, run and scored, never trained on (the configurations above
  // count only the base, the design and the wave: 12 if the two had stayed in the design).
  EXPECT_EQ(j["validation"]["points"].get<int>(), 2);
  EXPECT_GT(j["validation"]["numbers"].get<int>(), 0);
  EXPECT_LE(j["validation"]["numbers"].get<int>(), 2 * 3);  // UCS, E and nu at each point
  // Each validation point scored on its own, its worst number named: the shares add up to the whole.
  ASSERT_EQ(j["validation"]["each_point"].size(), 2u);
  int numbers = 0, within = 0;
  for (const auto& q : j["validation"]["each_point"]) {
    numbers += q["numbers"].get<int>(), within += q["within_95"].get<int>();
    EXPECT_EQ(q["theta"].size(), 2u);
    ASSERT_TRUE(q["worst"].is_object()) << q.dump();
    EXPECT_EQ(std::abs(q["worst"]["z"].get<double>()) <= 1.959964, q["within_95"] == q["numbers"]) << q.dump();
  }
  EXPECT_EQ(numbers, j["validation"]["numbers"].get<int>());
  EXPECT_DOUBLE_EQ(static_cast<double>(within) / numbers, j["validation"]["coverage_95"].get<double>());
  // ... and report.md says it in words: the validation's share of its numbers.
  std::stringstream report;
  report << std::ifstream(dir / "joint" / "report.md").rdbuf();
  char said[96];
  std::snprintf(said, sizeof said, "%.0f %% of %d numbers at 2 validation points never trained on", 100.0 * within / numbers, numbers);
  EXPECT_NE(report.str().find(said), std::string::npos) << said << "\n" << report.str();
  // Bad joint settings are refused with file, line and key.
  { std::ofstream(dir / "bad.yaml") << modes << "joint: {design_points: 2}\ncandidates: {strength_scale: {lo: 0, hi: 1, grid: [1]}, stiffness_scale: {lo: 0, hi: 1, grid: [1]}}\n"; }
  const auto bad = crushlab("loop --measured " + (dir / "rock.yaml").string() + " --settings " + (dir / "bad.yaml").string() + " --out " + (dir / "bad").string() + " --quick");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.output.find("joint.design_points"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "bad" / "loop.json"));
}

TEST(Cli_Loop, RawFramesAndTrayPhotoAreMeasuredByImaging) {
  // A condition given as raw data: the loop measures the velocity on the flight frames and the PSD on
  // the tray photo (imaging/, with the camera files beside them) before it compares.
  const auto dir = fresh_dir("loop_raw");
  const std::string run = (dir / "run").string();
  ASSERT_EQ(crushlab("run " + asset("scenarios/impact.yaml") + " --out " + run +
                     " --set cohesive_particle.diameter_m=0.01 --set impact.speed_m_s=20 --quiet").code, 0);
  ASSERT_EQ(crushlab("render " + run + " --out " + (dir / "flight").string() + " --fps 10000 --to 0 --look dem").code, 0);
  // The lab chain: the fraction retained on 4.75 mm photographed on a tray, the classes sieved (here the run's own).
  ASSERT_EQ(crushlab("render " + run + " --out " + (dir / "tray").string() + " --scene tray --min-sieve-mm 4.75").code, 0);
  const auto summary = nlohmann::json::parse(std::ifstream(fs::path(run) / "summary.json"));
  auto list = [](const nlohmann::json& a) {
    std::string s = "[";
    for (const auto& x : a) {
      std::ostringstream o;
      o.precision(17);
      o << x.get<double>();
      s += (s.size() > 1 ? ", " : "") + o.str();
    }
    return s + "]";
  };
  const std::string psd = "{sieve_mm: " + list(summary["psd"]["sieve_mm"]) + ", retained_fraction_mean: " + list(summary["psd"]["retained_mass_fraction"]) + "}";
  { std::ofstream(dir / "m.yaml") << "schema: 2\nconditions:\n  - {name: d10_v20, diameter_m: 0.01, speed_m_s: 20, frames: flight, tray_photo: tray/tray.png}\n"; }
  {  // a tray photo without the sieved classes is refused: it shows only the coarse fraction
    const auto bad = crushlab("loop --measured " + (dir / "m.yaml").string() + " --out " + (dir / "bad").string() + " --quick --quiet");
    EXPECT_EQ(bad.code, 2) << bad.output;
    EXPECT_NE(bad.output.find("conditions.0.psd"), std::string::npos) << bad.output;
  }
  { std::ofstream(dir / "m.yaml") << "schema: 2\nconditions:\n  - {name: d10_v20, diameter_m: 0.01, speed_m_s: 20, frames: flight, tray_photo: tray/tray.png, psd: " << psd << "}\n"; }
  const auto r = crushlab("loop --measured " + (dir / "m.yaml").string() + " --out " + (dir / "loop").string() + " --quick --threads 2 --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "loop" / "loop.json"));
  int psd_classes = 0;
  double velocity = 0.0, sand = 0.0;
  for (const auto& o : j["conditions"][0]["observables"]) {
    if (o["observable"] == "psd") ++psd_classes;
    if (o["observable"] == "velocity") velocity = o["measured"].get<double>();
    if (o["observable"] == "psd" && !o["class"].is_null() && o["class"].get<double>() < 4.75) sand += o["measured"].get<double>();
  }
  EXPECT_GT(psd_classes, 3);
  EXPECT_NEAR(velocity, 20.0, 0.5);  // measured on the frames
  EXPECT_GT(sand, 0.0);  // the sieved classes below 4.75 mm are kept beside the photo's coarse split
  EXPECT_TRUE(fs::exists(dir / "loop" / "measured" / "d10_v20" / "tray" / "psd.csv"));
}
