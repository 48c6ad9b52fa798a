#include "crushlab/sim/engine/vtk.hpp"

#include <fmt/format.h>

#include "crushlab/sim/analysis/fragments.hpp"
#include "crushlab/core/atomic_write.hpp"

namespace crushlab::sim {

namespace {
template <class F>
std::string data_array(const char* type, const char* name, int components, size_t n, F value) {
  std::string out = fmt::format("<DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"ascii\">\n", type, name, components);
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < components; ++c) out += fmt::format("{} ", value(i, c));
    out += '\n';
  }
  return out + "</DataArray>\n";
}
}  // namespace

void VtkSeries::write(const Scenario& s, const Simulation& sim) {
  const State& st = sim.state();
  const size_t n = st.size();
  const size_t frame = times_.size();
  // Fragment id per scenario sphere (0 for spheres outside the cohesive particle).
  std::vector<int> fragment(n, 0);
  if (s.particle.present)
    for (const Fragment& f : find_fragments(s, sim))
      for (int o : f.spheres) fragment[o] = f.id;
  auto slot = [&](size_t o) { return static_cast<size_t>(sim.slot_of(static_cast<int>(o))); };
  // Header and points of a PolyData piece with `verts` vertices and `lines` lines (the same points in both files).
  auto piece = [&](size_t verts, size_t lines) {
    return fmt::format(
               "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n"
               "<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"{}\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n<Points>\n",
               n, verts, lines) +
           data_array("Float64", "position_m", 3, n, [&](size_t o, int c) {
             const size_t i = slot(o);
             return c == 0 ? st.x[i] : c == 1 ? st.y[i] : st.z[i];
           });
  };
  std::string sp = piece(n, 0);
  sp += "</Points>\n<PointData Scalars=\"radius_m\">\n";
  sp += data_array("Float64", "radius_m", 1, n, [&](size_t o, int) { return st.radius[slot(o)]; });
  sp += data_array("Float64", "velocity_m_s", 3, n, [&](size_t o, int c) {
    const size_t i = slot(o);
    return c == 0 ? st.vx[i] : c == 1 ? st.vy[i] : st.vz[i];
  });
  sp += data_array("Int32", "fragment", 1, n, [&](size_t o, int) { return fragment[o]; });
  sp += data_array("Int32", "part", 1, n, [&](size_t o, int) { return s.spheres[o].part; });
  sp += data_array("Int32", "type", 1, n, [&](size_t o, int) { return s.spheres[o].type; });
  sp += data_array("Int32", "material", 1, n, [&](size_t o, int) { return s.spheres[o].material; });
  sp += "</PointData>\n<Verts>\n";
  sp += data_array("Int64", "connectivity", 1, n, [](size_t o, int) { return static_cast<long>(o); });
  sp += data_array("Int64", "offsets", 1, n, [](size_t o, int) { return static_cast<long>(o + 1); });
  sp += "</Verts>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  const std::string sname = fmt::format("vtk/spheres_{:04d}.vtp", frame);
  write_file_atomic(dir_ / sname, sp);

  const size_t nb = s.bonds.size();
  std::vector<int> mode(nb, 0);
  for (const BondBreak& b : sim.bond_breaks()) mode[b.bond] = static_cast<int>(b.mode);
  std::string bp = piece(0, nb);
  bp += "</Points>\n<CellData Scalars=\"bond_class\">\n";
  bp += data_array("Int32", "bond_class", 1, nb, [&](size_t b, int) { return s.bonds[b].bond_class; });
  bp += data_array("UInt8", "broken", 1, nb, [&](size_t b, int) { return sim.bond_intact(b) ? 0 : 1; });
  bp += data_array("Int32", "break_mode", 1, nb, [&](size_t b, int) { return mode[b]; });  // 1 tension/bending, 2 shear/twist
  bp += "</CellData>\n<Lines>\n";
  bp += data_array("Int64", "connectivity", 2, nb, [&](size_t b, int c) { return static_cast<long>(c == 0 ? s.bonds[b].a : s.bonds[b].b); });
  bp += data_array("Int64", "offsets", 1, nb, [](size_t b, int) { return static_cast<long>(2 * (b + 1)); });
  bp += "</Lines>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  const std::string bname = fmt::format("vtk/bonds_{:04d}.vtp", frame);
  write_file_atomic(dir_ / bname, bp);

  times_.push_back(sim.time_s());
  std::string pvd = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (size_t f = 0; f < times_.size(); ++f)
    pvd += fmt::format("<DataSet timestep=\"{:.9g}\" part=\"0\" file=\"vtk/spheres_{:04d}.vtp\"/>\n"
                       "<DataSet timestep=\"{:.9g}\" part=\"1\" file=\"vtk/bonds_{:04d}.vtp\"/>\n",
                       times_[f], f, times_[f], f);
  write_file_atomic(dir_ / "run.pvd", pvd + "</Collection>\n</VTKFile>\n");
}

}  // namespace crushlab::sim
