// A run's end read back from its directory (sim/analysis/end_state.hpp): the fragments it gives are
// those of the live simulation bit for bit, and a damaged file is refused with its line and column.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "crushlab/core/error.hpp"
#include "test_util.hpp"

using namespace crushlab::sim;
namespace fs = std::filesystem;

namespace {

// The default impact for its first 30 us (the ball has hit the plate and bonds have broken).
struct ShortImpact {
  Scenario s;
  fs::path dir;  // this process's own, removed at exit
  long steps = 0;
  ~ShortImpact() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

const ShortImpact& short_impact() {
  static const ShortImpact at = [] {
    ShortImpact a;
    a.s = load_scenario(crushlab::test::asset("scenarios/impact.yaml"), {"time.duration_s=3.5e-5"});
    a.dir = fs::temp_directory_path() / ("crushlab_end_state_" + std::to_string(::getpid()));
    fs::remove_all(a.dir);
    RunOptions o;
    o.out_dir = a.dir / "run";
    const RunResult r = run_scenario(a.s, o);
    a.steps = r.summary["time"]["steps"].get<long>();
    return a;
  }();
  return at;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A copy of the run directory with `file` replaced by `text`.
fs::path damaged(const std::string& name, const std::string& file, const std::string& text) {
  const ShortImpact& a = short_impact();
  const fs::path d = a.dir / name;
  fs::remove_all(d);
  fs::copy(a.dir / "run", d, fs::copy_options::recursive);
  std::ofstream(d / file) << text;
  return d;
}

void expect_refused(const fs::path& dir, int line, const std::string& key) {
  try {
    read_end_state(short_impact().s, dir);
    FAIL() << "a damaged run directory was read";
  } catch (const crushlab::InputError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.key(), key) << e.what();
  }
}

}  // namespace

TEST(Sim_EndState, RunDirectoryGivesTheLiveSimulationsFragmentsBitForBit) {
  const ShortImpact& a = short_impact();
  Simulation sim(a.s, choose_time_step(a.s).step_s, 1);
  sim.run_steps(a.steps);
  const EndState live = end_state(a.s, sim), read = read_end_state(a.s, a.dir / "run");
  EXPECT_EQ(live.x_m, read.x_m);
  EXPECT_EQ(live.vz_m_s, read.vz_m_s);
  EXPECT_EQ(live.mass_kg, read.mass_kg);  // recomputed as the engine computes it
  EXPECT_EQ(live.bond_intact, read.bond_intact);
  long broken = 0;
  for (char c : read.bond_intact) broken += c ? 0 : 1;
  EXPECT_EQ(broken, sim.bonds_broken());
  ASSERT_GT(broken, 0) << "the impact must have broken bonds to test anything";
  const std::vector<Fragment> f_live = find_fragments(a.s, sim), f_read = find_fragments(a.s, read);
  ASSERT_EQ(f_live.size(), f_read.size());
  ASSERT_GT(f_live.size(), 1u);
  for (size_t k = 0; k < f_live.size(); ++k) {
    EXPECT_EQ(f_live[k].spheres, f_read[k].spheres);
    EXPECT_EQ(f_live[k].mass_kg, f_read[k].mass_kg);
    EXPECT_EQ(f_live[k].sieve_size_m, f_read[k].sieve_size_m);
    EXPECT_EQ(f_live[k].centroid_m, f_read[k].centroid_m);
  }
}

TEST(Sim_EndState, DamagedFilesAreRefusedWithLineAndColumn) {
  const ShortImpact& a = short_impact();
  const std::string state = read_text(a.dir / "run" / "final_state.csv"), bonds = read_text(a.dir / "run" / "bonds_broken.csv");
  // Line 3 (sphere 1): its radius changed.
  std::string bad = state;
  const size_t row = bad.find("\n1,") + 1;
  const size_t c1 = bad.find(',', bad.find(',', row) + 1);  // after the material
  bad.replace(c1 + 1, bad.find(',', c1 + 1) - c1 - 1, "0.001");
  expect_refused(damaged("radius", "final_state.csv", bad), 3, "radius_m");
  // A row missing at the end.
  expect_refused(damaged("short", "final_state.csv", state.substr(0, state.rfind('\n', state.size() - 2) + 1)),
                 static_cast<int>(a.s.spheres.size()) + 1, "id");
  // Junk in a number.
  const size_t eol = state.find('\n', row);
  const std::string junk = state.substr(0, eol) + "x" + state.substr(eol);
  expect_refused(damaged("junk", "final_state.csv", junk), 3, "wz_rad_s");
  // A bond broken twice.
  const size_t first = bonds.find('\n') + 1;
  const std::string twice = bonds + bonds.substr(first, bonds.find('\n', first) + 1 - first);
  expect_refused(damaged("twice", "bonds_broken.csv", twice), static_cast<int>(std::count(twice.begin(), twice.end(), '\n')), "bond");
}
