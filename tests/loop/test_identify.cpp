// The loop on data with an undeclared effect (`synth-lab`, quick sizes): for hidden effects from the
// library it must name the effect and at least halve the error; with none hidden it must answer
// `none`; with an effect outside the library (batch_strength) `unexplained`, not a wrong name.
// The loops share one run cache (the model's runs do not depend on the data), so only the first
// one simulates the model; each test makes its own lab data (finer resolution, other seeds).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "crushlab/loop.hpp"

using namespace crushlab;
namespace fs = std::filesystem;

namespace {

const std::string kAssets = CRUSHLAB_ASSETS_DIR;

int threads() {
  const char* t = std::getenv("CRUSHLAB_TEST_THREADS");
  return t ? std::max(1, std::atoi(t)) : 2;
}

nlohmann::json synth_and_loop(const std::string& effect, std::uint64_t seed, nlohmann::json& truth) {
  const fs::path dir = fs::path(CRUSHLAB_TEST_WORK_DIR) / ("identify_" + effect);
  fs::remove_all(dir);
  fs::create_directories(dir);
  loop::SynthOptions so;
  so.effect = effect;
  so.seed = seed;
  so.quick = true;
  so.out_file = dir / "measured.yaml";
  so.model = kAssets + "/scenarios/impact.yaml";
  so.settings = kAssets + "/loop/loop.yaml";
  so.flight_camera = kAssets + "/cameras/highspeed.yaml";
  so.tray_camera = kAssets + "/cameras/tray.yaml";
  so.sizing_file = kAssets + "/imaging/sizing.yaml";
  so.threads = threads();
  truth = loop::synth_lab(so);
  loop::LoopOptions lo;
  lo.measured = so.out_file;
  lo.out_dir = dir / "loop";
  lo.model = so.model;
  lo.settings = so.settings;
  lo.cache_dir = fs::path(CRUSHLAB_TEST_WORK_DIR) / "loop_cache";
  lo.quick = true;
  lo.threads = threads();
  const nlohmann::json r = loop::run_loop(lo);
  std::printf("[identify] hidden %s = %.4g -> loop says %s; error %.3f -> %.3f (held out %.3f); %s\n", effect.c_str(), truth["value"].get<double>(),
              r["effect"].get<std::string>().c_str(), r["error_before"].get<double>(), r["error_after"].get<double>(),
              r["error_after_held_out"].get<double>(), r["reason"].get<std::string>().c_str());
  for (const auto& c : r["candidates"])
    if (c["fitted"].get<bool>())
      std::printf("[identify]   %-14s share %.2f  theta %.4g  error in sample %.3f held out %.3f\n", c["name"].get<std::string>().c_str(),
                  c["residual_share"].get<double>(), c["parameters"][c["parameter"].get<std::string>()]["value"].get<double>(),
                  c["error_in_sample"].get<double>(), c["error_held_out"].get<double>());
  EXPECT_TRUE(fs::exists(lo.out_dir / "loop.json"));
  EXPECT_TRUE(fs::exists(lo.out_dir / "report.md"));
  // The measured file names no effect.
  std::ifstream in(so.out_file);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text.find(effect == "none" ? "no_such_word" : effect), std::string::npos);
  return r;
}

class Loop_Identify : public ::testing::TestWithParam<const char*> {};

TEST_P(Loop_Identify, NamesTheHiddenEffectAndHalvesTheError) {
  nlohmann::json truth;
  const nlohmann::json r = synth_and_loop(GetParam(), 1, truth);
  EXPECT_EQ(r["effect"], GetParam());
  EXPECT_LE(r["error_after"].get<double>(), 0.5 * r["error_before"].get<double>());
  ASSERT_EQ(r["parameters"].size(), 1u);
  const auto& p = r["parameters"].begin().value();
  std::printf("[identify] %s: fitted %.4g (%.4g .. %.4g), hidden %.4g\n", GetParam(), p["value"].get<double>(), p["lo"].get<double>(), p["hi"].get<double>(),
              truth["value"].get<double>());
}

INSTANTIATE_TEST_SUITE_P(HiddenEffects, Loop_Identify, ::testing::Values("velocity_bias", "fines_lost", "comminution", "size_strength"),
                         [](const ::testing::TestParamInfo<const char*>& p) { return std::string(p.param); });

TEST(Loop_Identify, AnswersNoneWithoutAHiddenEffect) {
  nlohmann::json truth;
  const nlohmann::json r = synth_and_loop("none", 1, truth);
  EXPECT_EQ(r["effect"], "none");
  EXPECT_GT(r["p_before"].get<double>(), 0.01);
  EXPECT_TRUE(r["parameters"].empty());
}

TEST(Loop_Identify, AnswersUnexplainedForAnEffectOutsideTheLibrary) {
  nlohmann::json truth;
  const nlohmann::json r = synth_and_loop("batch_strength", 1, truth);
  EXPECT_EQ(r["effect"], "unexplained");
  EXPECT_LT(r["p_before"].get<double>(), 0.01);  // the residual is real
}

}  // namespace
