#include "crushlab/core/gnuplot.hpp"

#include <cstdlib>

namespace crushlab::core {

bool draw_gnuplot(const std::filesystem::path& dir, const std::string& stem) {
  const std::string cmd = "cd '" + dir.string() + "' && gnuplot '" + stem + ".gp' > /dev/null 2>&1";
  return std::system(cmd.c_str()) == 0 && std::filesystem::exists(dir / (stem + ".png"));
}

}  // namespace crushlab::core
