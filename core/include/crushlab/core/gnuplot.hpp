#pragma once
// core: the one way crushlab draws a plot. A module writes its data files and a gnuplot script
// (STEM.gp, which sets its own PNG output STEM.png) into a folder, then calls draw_gnuplot; users
// can restyle and rerun the scripts. gnuplot is Debian's gnuplot-nox; a missing gnuplot leaves the
// data and scripts and returns false.
#include <filesystem>
#include <string>

namespace crushlab::core {

// Runs `gnuplot STEM.gp` in `dir`; true when it succeeded and STEM.png exists.
bool draw_gnuplot(const std::filesystem::path& dir, const std::string& stem);

}  // namespace crushlab::core
