#!/usr/bin/env bash
# The main job: installs what is missing, builds, runs the default scenario.
# Usage: bash scripts/main.sh [OUT_DIR]   (default: out/main)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$root/out/main}"
bash "$root/scripts/deps.sh"
bash "$root/scripts/build.sh" "$root/build" Release
"$root/build/crushlab" run "$root/assets/scenarios/default.yaml" --out "$out"
echo "crushlab: outputs of the default scenario are in $out (summary.json, energy.csv, final_state.csv, scenario.yaml)"
