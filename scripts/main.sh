#!/usr/bin/env bash
# The main job: installs what is missing, builds, runs the default impact (15 mm cohesive limestone at 40 m/s)
# renders its high-speed-camera frames and photographs its fragments on a tray.
# Usage: bash scripts/main.sh [OUT_DIR]   (default: out/main)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$root/out/main}"
bash "$root/scripts/deps.sh"
bash "$root/scripts/build.sh" "$root/build" Release
"$root/build/crushlab" run "$root/assets/scenarios/impact.yaml" --out "$out" --set output.vtk_every_s=5e-5
"$root/build/crushlab" render "$out" --out "$out/render"
"$root/build/crushlab" render "$out" --out "$out/tray" --scene tray
echo "crushlab: outputs of the default impact are in $out (summary.json, fragments.csv, psd.csv, bonds_broken.csv, particle_*.csv, run.pvd for ParaView)"
echo "crushlab: its high-speed-camera frames are in $out/render (frame_/mask_/depth_NNNN, frame_NNNN.json, contact_sheet.png, impact.avi)"
echo "crushlab: the tray photo of its fragments is in $out/tray (tray.png, tray_mask.png, tray_depth.tiff, tray.json)"
