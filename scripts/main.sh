#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the whole chain on the default scenario
# (15 mm cohesive limestone at 40 m/s): the impact, its high-speed footage and tray photo, the
# velocity and fragment sizes measured from them, and a report comparing measured with true; then the
# model-measurement loop on the paper's observations (quick sizes).
# Usage: bash scripts/main.sh [OUT_DIR]   (default: out/main)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$root/out/main}"
bash "$root/scripts/deps.sh"
bash "$root/scripts/build.sh" "$root/build" Release
"$root/build/crushlab" run "$root/assets/scenarios/impact.yaml" --out "$out" --set output.vtk_every_s=5e-5
"$root/build/crushlab" render "$out" --out "$out/render"
"$root/build/crushlab" validate-sizing "$out" --out "$out/measured"
"$root/build/crushlab" loop --measured "$root/assets/measured/paper.yaml" --out "$out/loop" --quick
echo "crushlab: the impact (run directory) is in $out (summary.json, fragments.csv, psd.csv, bonds_broken.csv, particle_*.csv, run.pvd for ParaView)"
echo "crushlab: its high-speed-camera frames at 0, 78, 152, 295 us are in $out/render (frame_/mask_/depth_NNNN, frame_NNNN.json, contact_sheet.png, impact.avi)"
echo "crushlab: footage and tray photo measured with imaging/ are in $out/measured: report.md (measured against true), validation.json,"
echo "          flight/ + flight_size/ (free flight at 10,000 frames/s, velocity.json), tray/ + tray_size/ (tray photo, sizes.csv, psd.csv, overlays)"
echo "crushlab: the model against the paper's observations is in $out/loop: report.md (outcome, error before and after, candidates), loop.json, plots/"
echo
cat "$out/measured/report.md"
echo
head -12 "$out/loop/report.md"
