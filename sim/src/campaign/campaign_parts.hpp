#pragma once
// The campaign's parts, private to sim/src/campaign: plots.cpp draws the campaign's PNGs,
// compare.cpp checks it against the paper's stated observations.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "crushlab/sim/campaign/campaign.hpp"

namespace crushlab::sim::campaign_parts {

// gnuplot (Debian gnuplot-nox) draws the PNGs from data files written beside them; the scripts
// stay in plots/ so users can restyle them.
nlohmann::json write_plots(const Campaign& c, const nlohmann::json& conds, const std::filesystem::path& dir);
std::string markdown_comparison(const nlohmann::json& cmp);

}  // namespace crushlab::sim::campaign_parts
