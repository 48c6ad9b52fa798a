#!/usr/bin/env bash
# Makes the identification cases' fixtures again (tests/loop/identify_fixtures) and runs the cases on them:
# - by default the lab's data sets through the whole chain — synth-lab's shots simulated at the lab's
#   resolution, rendered, sized and sieved — and the loop's model runs (model_runs/); needed when the
#   simulation, the renderer or the sizing changes what the lab measures. About 13 min on 2 cores.
# - with --model-runs only the loop's model runs (the quick impacts the cases share); needed when the
#   simulation at the model's resolution or the loop's settings change and the lab's data do not. About
#   3 min on 2 cores.
# Commit the new fixtures with the change.
# Usage: bash scripts/regenerate_fixtures.sh [--model-runs] [BUILD_DIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mode=1; [ "${1:-}" = "--model-runs" ] && { mode=model_runs; shift; }
bdir="${1:-$root/build}"
CRUSHLAB_TARGETS="crushlab_identify_tests" bash "$root/scripts/build.sh" "$bdir" Release
(cd "$bdir" && CRUSHLAB_REGENERATE_FIXTURES=$mode ctest --output-on-failure -L identify)
# The runs the cases used, exactly (the cache was emptied when the first case began).
runs="$root/tests/loop/identify_fixtures/model_runs"
rm -rf "$runs.new" && mkdir -p "$runs.new"
cp "$bdir/tests/identify/loop_cache/"*.json "$runs.new/"
rm -rf "$runs" && mv "$runs.new" "$runs"
echo "crushlab: $(ls "$runs" | wc -l) model runs in $runs"
git -C "$root" status --short tests/loop/identify_fixtures | head -20
