// Scenario validation: every bad input gives one InputError naming file, line and key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "crushlab/sim/campaign/campaign.hpp"
#include "test_util.hpp"

using crushlab::InputError;
using crushlab::sim::load_scenario_text;

namespace {

const char* kGood = R"(schema: 1
name: t
materials:
  rock: {young_modulus_pa: 1.0e9, poisson_ratio: 0.25, density_kg_m3: 2650}
pairs:
  - {materials: [rock, rock], restitution: 0.5, static_friction: 0.3}
time:
  duration_s: 1.0e-3
spheres:
  - {position_m: [0, 0, 0], radius_m: 0.001, material: rock}
)";

InputError expect_error(const std::string& yaml, const std::vector<std::string>& overrides = {}) {
  try {
    load_scenario_text(yaml, "t.yaml", CRUSHLAB_ASSETS_DIR, overrides);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no error raised";
  return InputError("", 0, "", "");
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  return s.replace(p, from.size(), to);
}

}  // namespace

TEST(Sim_Scenario, GoodScenarioLoadsWithDefaults) {
  const auto s = load_scenario_text(kGood, "t.yaml", CRUSHLAB_ASSETS_DIR);
  ASSERT_EQ(s.spheres.size(), 1u);
  EXPECT_DOUBLE_EQ(s.materials[0].shear_modulus_pa, 1.0e9 / 2.5);  // G = E / (2 (1 + nu))
  EXPECT_DOUBLE_EQ(s.gravity_m_s2.z(), -9.81);
  EXPECT_EQ(s.seed, 1u);
  EXPECT_NE(s.resolved_yaml.find("seed: 1"), std::string::npos);
}

TEST(Sim_Scenario, UnknownKeyNamesLineAndKey) {
  const auto e = expect_error(replace(kGood, "  duration_s: 1.0e-3\n", "  duration_s: 1.0e-3\n  durashun: 4\n"));
  EXPECT_EQ(e.file(), "t.yaml");
  EXPECT_EQ(e.line(), 9);
  EXPECT_EQ(e.key(), "time.durashun");
  EXPECT_NE(std::string(e.what()).find("unknown key"), std::string::npos);
}

TEST(Sim_Scenario, WrongTypeIsRefused) {
  const auto e = expect_error(replace(kGood, "radius_m: 0.001", "radius_m: big"));
  EXPECT_EQ(e.key(), "spheres.0.radius_m");
  EXPECT_EQ(e.line(), 10);
}

TEST(Sim_Scenario, MissingRequiredKey) {
  const auto e = expect_error(replace(kGood, "  duration_s: 1.0e-3\n", "  step_s: 1.0e-7\n"));
  EXPECT_EQ(e.key(), "time.duration_s");
  EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos);
}

TEST(Sim_Scenario, UnphysicalValuesAreRefused) {
  EXPECT_EQ(expect_error(replace(kGood, "radius_m: 0.001", "radius_m: -0.001")).key(), "spheres.0.radius_m");
  EXPECT_EQ(expect_error(replace(kGood, "poisson_ratio: 0.25", "poisson_ratio: 0.5")).key(), "materials.rock.poisson_ratio");
  EXPECT_EQ(expect_error(replace(kGood, "restitution: 0.5", "restitution: 1.5")).key(), "pairs.0.restitution");
  EXPECT_EQ(expect_error(replace(kGood, "restitution: 0.5", "restitution: 0")).key(), "pairs.0.restitution");
  EXPECT_EQ(expect_error(replace(kGood, "static_friction: 0.3", "static_friction: -1")).key(), "pairs.0.static_friction");
  EXPECT_EQ(expect_error(replace(kGood, "density_kg_m3: 2650", "density_kg_m3: 0")).key(), "materials.rock.density_kg_m3");
}

TEST(Sim_Scenario, UnknownMaterialAndMissingPair) {
  EXPECT_EQ(expect_error(replace(kGood, "material: rock}", "material: granite}")).key(), "spheres.0.material");
  const auto e = expect_error(replace(kGood, "  - {materials: [rock, rock], restitution: 0.5, static_friction: 0.3}\n", ""));
  EXPECT_EQ(e.key(), "pairs");
}

TEST(Sim_Scenario, OverridesApplyAndNameTheirSource) {
  const auto s = load_scenario_text(kGood, "t.yaml", CRUSHLAB_ASSETS_DIR,
                                    {"pairs.0.restitution=0.9", "spheres.0.velocity_m_s=[1, 2, 3]", "seed=42"});
  EXPECT_DOUBLE_EQ(s.pairs[0].props.restitution, 0.9);
  EXPECT_DOUBLE_EQ(s.spheres[0].velocity_m_s.y(), 2.0);
  EXPECT_EQ(s.seed, 42u);
  const auto e = expect_error(kGood, {"pairs.0.restitution=2"});
  EXPECT_EQ(e.file(), "--set");
  EXPECT_EQ(e.key(), "pairs.0.restitution");
  EXPECT_EQ(expect_error(kGood, {"time.nonsense=1"}).key(), "time.nonsense");
  EXPECT_EQ(expect_error(kGood, {"pairs.7.restitution=1"}).file(), "--set");
  EXPECT_EQ(expect_error(kGood, {"no-equals-sign"}).file(), "--set");
}

TEST(Sim_Scenario, MissingAndBrokenFilesAreRefused) {
  const std::string mesh = std::string(kGood) + "walls:\n  - {type: mesh, file: nowhere.obj, material: rock}\n";
  const auto e = expect_error(mesh);
  EXPECT_EQ(e.key(), "walls.0.file");
  EXPECT_EQ(e.line(), 12);
  EXPECT_NE(std::string(e.what()).find("nowhere.obj"), std::string::npos);

  const auto dir = std::filesystem::temp_directory_path() / "crushlab_test_broken";
  std::filesystem::create_directories(dir);
  { std::ofstream(dir / "broken.obj") << "this is not a mesh\nf 1 2 x\n"; }
  const std::string broken = std::string(kGood) + "walls:\n  - {type: mesh, file: " + (dir / "broken.obj").string() + ", material: rock}\n";
  EXPECT_EQ(expect_error(broken).key(), "walls.0.file");

  try {
    crushlab::sim::load_scenario(dir / "absent.yaml");
    ADD_FAILURE() << "missing scenario accepted";
  } catch (const InputError& err) {
    EXPECT_NE(std::string(err.what()).find("absent.yaml"), std::string::npos);
  }
}

TEST(Sim_Scenario, BadYamlReportsLine) {
  const auto e = expect_error("schema: 1\nmaterials: [unclosed\n");
  EXPECT_GE(e.line(), 2);
}

TEST(Sim_Scenario, FixedStepAboveStabilityBoundIsRefused) {
  const auto s = load_scenario_text(replace(kGood, "  duration_s: 1.0e-3\n", "  duration_s: 1.0e-3\n  step_s: 1.0e-3\n"),
                                    "t.yaml", CRUSHLAB_ASSETS_DIR);
  try {
    crushlab::sim::choose_time_step(s);
    ADD_FAILURE() << "unstable step accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "time.step_s");
    EXPECT_EQ(e.line(), 9);
  }
}

TEST(Sim_Scenario, CloudIsReproducibleFromSeed) {
  const std::string cloud = std::string(kGood) +
                            "clouds:\n  - {count: 20, box_min_m: [0.01, 0, 0], box_max_m: [0.03, 0.02, 0.02], "
                            "radius_m: [0.001, 0.002], speed_m_s: 1, material: rock}\n";
  const auto a = load_scenario_text(cloud, "t.yaml", CRUSHLAB_ASSETS_DIR);
  const auto b = load_scenario_text(cloud, "t.yaml", CRUSHLAB_ASSETS_DIR);
  const auto c = load_scenario_text(cloud, "t.yaml", CRUSHLAB_ASSETS_DIR, {}, 99);
  ASSERT_EQ(a.spheres.size(), 21u);
  for (size_t i = 1; i < a.spheres.size(); ++i) {
    EXPECT_EQ(a.spheres[i].position_m, b.spheres[i].position_m);
    for (size_t j = 1; j < i; ++j)
      EXPECT_GT((a.spheres[i].position_m - a.spheres[j].position_m).norm(), a.spheres[i].radius_m + a.spheres[j].radius_m);
  }
  EXPECT_NE(a.spheres[1].position_m, c.spheres[1].position_m);
}

TEST(Sim_Scenario, CoincidentSpheresAndBadSubRadiiAreRefused) {
  const std::string two = std::string(kGood) + "  - {position_m: [0, 0, 0], radius_m: 0.001, material: rock}\n";
  EXPECT_EQ(expect_error(two).key(), "spheres");
  try {
    crushlab::sim::load_scenario(crushlab::test::asset("scenarios/impact.yaml"), {"cohesive_particle.sub_radii_m=[0.0006, 0.008]"});
    ADD_FAILURE() << "a sub-sphere of half the diameter accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "cohesive_particle.sub_radii_m");
  }
}

// The run cache's key text (campaign.hpp): the same scenario in two checkouts gives one key; the mesh
// it names, edited, gives another.
TEST(Sim_Scenario, RunCacheKeyHoldsAcrossCheckoutsAndSeesTheMesh) {
  namespace fs = std::filesystem;
  const fs::path root = fs::temp_directory_path() / "crushlab_cache_key";
  fs::remove_all(root);
  const std::string walls = std::string(kGood) + "walls:\n  - {type: mesh, name: plate, file: plate.obj, scale: 0.001, material: rock}\n";
  std::vector<std::string> keys;
  for (const char* where : {"a", "b/c"}) {
    fs::create_directories(root / where);
    fs::copy_file(fs::path(CRUSHLAB_ASSETS_DIR) / "meshes" / "plate.obj", root / where / "plate.obj");
    const auto s = load_scenario_text(walls, "t.yaml", root / where);
    EXPECT_NE(s.resolved_yaml.find((root / where).string()), std::string::npos) << "the record keeps the resolved path";
    EXPECT_EQ(crushlab::sim::run_cache_text(s).find(root.string()), std::string::npos);
    keys.push_back(crushlab::sim::scenario_key(crushlab::sim::run_cache_text(s)));
  }
  EXPECT_EQ(keys[0], keys[1]);
  std::ofstream(root / "b/c" / "plate.obj", std::ios::app) << "# edited\n";
  EXPECT_NE(crushlab::sim::scenario_key(crushlab::sim::run_cache_text(load_scenario_text(walls, "t.yaml", root / "b/c"))), keys[0]);
  fs::remove_all(root);
}
