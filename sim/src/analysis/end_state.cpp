#include "crushlab/sim/analysis/end_state.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <string>
#include <string_view>

#include "crushlab/core/error.hpp"
#include "crushlab/core/run_dir.hpp"

namespace crushlab::sim {

namespace {

std::vector<std::string_view> split_commas(std::string_view line) {
  std::vector<std::string_view> out;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    out.push_back(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) return out;
    start = comma + 1;
  }
}

template <class T>
T parse(std::string_view field, const std::string& file, int line, const std::string& column, const char* expected) {
  T v{};
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), v);
  if (ec != std::errc() || end != field.data() + field.size() || field.empty())
    throw InputError(file, line, column, fmt::format("expected {}, got '{}'", expected, field));
  if constexpr (std::is_floating_point_v<T>)
    if (!std::isfinite(v)) throw InputError(file, line, column, fmt::format("expected {}, got '{}'", expected, field));
  return v;
}

void read_spheres(const Scenario& s, const std::filesystem::path& path, EndState& e) {
  std::ifstream in(path);
  const std::string file = path.string();
  if (!in) throw InputError(file, 0, "", "expected the final_state.csv of a finished run (written unless the run was light)");
  std::string line;
  const char* header = "id,material,radius_m,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s";
  if (!std::getline(in, line) || line != header) throw InputError(file, 1, "", fmt::format("expected the header '{}'", header));
  const size_t n = s.spheres.size();
  int lineno = 1;
  for (size_t o = 0; o < n; ++o) {
    ++lineno;
    if (!std::getline(in, line)) throw InputError(file, lineno, "id", fmt::format("expected {} rows, one per sphere of the scenario, found {}", n, o));
    const std::vector<std::string_view> f = split_commas(line);
    if (f.size() != 12) throw InputError(file, lineno, "", fmt::format("expected 12 comma-separated fields, found {}", f.size()));
    if (parse<long>(f[0], file, lineno, "id", "an integer") != static_cast<long>(o))
      throw InputError(file, lineno, "id", fmt::format("expected sphere {} (rows in scenario order)", o));
    const SphereSpec& sp = s.spheres[o];
    if (f[1] != s.materials[sp.material].name)
      throw InputError(file, lineno, "material", fmt::format("expected '{}' as the run's scenario has it, got '{}'", s.materials[sp.material].name, f[1]));
    if (parse<double>(f[2], file, lineno, "radius_m", "a number (m)") != sp.radius_m)
      throw InputError(file, lineno, "radius_m", fmt::format("expected {:.17g} m as the run's scenario has it", sp.radius_m));
    e.x_m[o] = parse<double>(f[3], file, lineno, "x_m", "a number (m)");
    e.y_m[o] = parse<double>(f[4], file, lineno, "y_m", "a number (m)");
    e.z_m[o] = parse<double>(f[5], file, lineno, "z_m", "a number (m)");
    e.vx_m_s[o] = parse<double>(f[6], file, lineno, "vx_m_s", "a number (m/s)");
    e.vy_m_s[o] = parse<double>(f[7], file, lineno, "vy_m_s", "a number (m/s)");
    e.vz_m_s[o] = parse<double>(f[8], file, lineno, "vz_m_s", "a number (m/s)");
    for (int k = 9; k < 12; ++k) parse<double>(f[k], file, lineno, k == 9 ? "wx_rad_s" : k == 10 ? "wy_rad_s" : "wz_rad_s", "a number (rad/s)");
  }
  if (std::getline(in, line) && !line.empty()) throw InputError(file, lineno + 1, "", fmt::format("expected {} rows, found more", n));
}

void read_broken_bonds(const Scenario& s, const std::filesystem::path& path, EndState& e) {
  std::ifstream in(path);
  const std::string file = path.string();
  if (!in) throw InputError(file, 0, "", "expected the bonds_broken.csv of a finished run");
  std::string line;
  if (!std::getline(in, line) || line.rfind("t_s,bond,", 0) != 0) throw InputError(file, 1, "", "expected the header 't_s,bond,...'");
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    const std::vector<std::string_view> f = split_commas(line);
    if (f.size() != 11) throw InputError(file, lineno, "", fmt::format("expected 11 comma-separated fields, found {}", f.size()));
    const long b = parse<long>(f[1], file, lineno, "bond", "a bond index");
    if (b < 0 || b >= static_cast<long>(s.bonds.size()))
      throw InputError(file, lineno, "bond", fmt::format("expected a bond of the scenario (0 to {}), got {}", s.bonds.size() - 1, b));
    if (!e.bond_intact[static_cast<size_t>(b)]) throw InputError(file, lineno, "bond", fmt::format("expected each bond once, {} is broken twice", b));
    e.bond_intact[static_cast<size_t>(b)] = 0;
  }
}

EndState sized(const Scenario& s) {
  EndState e;
  const size_t n = s.spheres.size();
  for (auto* v : {&e.x_m, &e.y_m, &e.z_m, &e.vx_m_s, &e.vy_m_s, &e.vz_m_s, &e.radius_m, &e.mass_kg}) v->assign(n, 0.0);
  for (size_t o = 0; o < n; ++o) {
    const SphereSpec& sp = s.spheres[o];
    e.radius_m[o] = sp.radius_m;
    e.mass_kg[o] = sphere_mass_kg(s.materials[sp.material].density_kg_m3, sp.radius_m);  // as the engine
  }
  e.bond_intact.assign(s.bonds.size(), 1);
  return e;
}

}  // namespace

EndState end_state(const Scenario& s, const Simulation& sim) {
  EndState e = sized(s);
  const State& st = sim.state();
  for (size_t o = 0; o < s.spheres.size(); ++o) {
    const int i = sim.slot_of(static_cast<int>(o));
    e.x_m[o] = st.x[i]; e.y_m[o] = st.y[i]; e.z_m[o] = st.z[i];
    e.vx_m_s[o] = st.vx[i]; e.vy_m_s[o] = st.vy[i]; e.vz_m_s[o] = st.vz[i];
    e.radius_m[o] = st.radius[i];
    e.mass_kg[o] = st.mass[i];
  }
  for (size_t b = 0; b < s.bonds.size(); ++b) e.bond_intact[b] = sim.bond_intact(b) ? 1 : 0;
  return e;
}

EndState read_end_state(const Scenario& s, const std::filesystem::path& run_dir) {
  core::require_complete_run(run_dir);
  EndState e = sized(s);
  read_spheres(s, run_dir / "final_state.csv", e);
  read_broken_bonds(s, run_dir / "bonds_broken.csv", e);
  return e;
}

}  // namespace crushlab::sim
