// The campaign's plots: PSD per condition and ratios against speed and size (gnuplot PNGs).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>

#include "crushlab/core/atomic_write.hpp"
#include "crushlab/core/error.hpp"
#include "crushlab/sim/campaign/campaign.hpp"
#include "campaign_parts.hpp"
#include "crushlab/core/gnuplot.hpp"

namespace crushlab::sim::campaign_parts {

// gnuplot (Debian gnuplot-nox) draws the PNGs from data files written beside them; the scripts
// stay in plots/ so users can restyle them.
nlohmann::json write_plots(const Campaign& c, const nlohmann::json& conds, const std::filesystem::path& dir) {
  const std::filesystem::path pdir = dir / "plots";
  std::filesystem::create_directories(pdir);
  auto find = [&](const std::string& n) -> const nlohmann::json* {
    for (const auto& x : conds)
      if (x["name"] == n) return &x;
    return nullptr;
  };
  nlohmann::json made = nlohmann::json::array();
  // PSD curves: cumulative passing (mean, spread over repeats) against sieve size.
  {
    std::string plot = "set terminal pngcairo size 900,600\nset output 'psd.png'\nset logscale x\n"
                       "set xlabel 'sieve aperture (mm)'\nset ylabel 'cumulative passing (% of mass)'\n"
                       "set yrange [0:100]\nset key left top\nset grid\n"
                       "set title 'Particle-size distribution after impact (mean, bars: std over repeats)'\nplot ";
    int i = 0;
    for (const auto& x : conds) {
      std::string data = "# sieve_mm passing_mean_pct passing_std_pct\n";
      const auto& ps = x["psd"];
      for (size_t k = 0; k + 1 < ps["sieve_mm"].size(); ++k)  // the pan (0 mm) cannot be drawn on a log axis
        data += fmt::format("{} {} {}\n", ps["sieve_mm"][k].get<double>(), 100 * ps["cumulative_passing_mean"][k].get<double>(),
                            100 * ps["cumulative_passing_std"][k].get<double>());
      const std::string f = fmt::format("psd_{}.dat", x["name"].get<std::string>());
      write_file_atomic(pdir / f, data);
      plot += fmt::format("{}'{}' using 1:2:3 with yerrorlines title '{}' noenhanced", i++ ? ", " : "", f, x["name"].get<std::string>());
    }
    write_file_atomic(pdir / "psd.gp", plot + "\n");
    made.push_back("plots/psd.png");
  }
  for (const CampaignPlot& p : c.plots) {
    std::string data = "# x crushing_ratio_mean crushing_ratio_std sand_ratio_mean_pct sand_ratio_std_pct pieces_mean pieces_std\n";
    for (const auto& n : p.conditions) {
      const nlohmann::json* x = find(n);
      if (!x) continue;
      const double xv = p.x == "diameter_m" ? 1e3 * (*x)["diameter_m"].get<double>() : (*x)["impact_speed_m_s"].get<double>();
      data += fmt::format("{} {} {} {} {} {} {}\n", xv, (*x)["crushing_ratio"]["mean"].get<double>(),
                          (*x)["crushing_ratio"]["std"].get<double>(), 100 * (*x)["sand_ratio"]["mean"].get<double>(),
                          100 * (*x)["sand_ratio"]["std"].get<double>(), (*x)["pieces"]["mean"].get<double>(),
                          (*x)["pieces"]["std"].get<double>());
    }
    write_file_atomic(pdir / (p.name + ".dat"), data);
    const std::string xl = p.x == "diameter_m" ? "particle diameter (mm)" : "impact velocity (m/s)";
    const std::string gp = fmt::format(
        "set terminal pngcairo size 900,600\nset output '{0}.png'\nset xlabel '{1}'\nset ylabel 'crushing ratio i'\n"
        "set y2label 'sand-forming ratio S_p (%)'\nset ytics nomirror\nset y2tics\nset grid\nset key left top\n"
        "set title 'Crushing ratio and sand-forming ratio (mean, bars: std over repeats)'\n"
        "plot '{0}.dat' using 1:2:3 with yerrorlines axes x1y1 title 'crushing ratio i', "
        "'{0}.dat' using 1:4:5 with yerrorlines axes x1y2 title 'sand-forming ratio S_p'\n",
        p.name, xl);
    write_file_atomic(pdir / (p.name + ".gp"), gp);
    made.push_back("plots/" + p.name + ".png");
  }
  // Draw. gnuplot writes the PNG itself; a missing gnuplot leaves the data and scripts.
  nlohmann::json drawn = nlohmann::json::array();
  for (const auto& m : made) {
    const std::string stem = std::filesystem::path(m.get<std::string>()).stem().string();
    if (core::draw_gnuplot(pdir, stem)) drawn.push_back(m);
  }
  return drawn;
}

}  // namespace crushlab::sim::campaign_parts
