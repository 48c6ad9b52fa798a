#!/usr/bin/env bash
# Makes the identification cases' lab data sets again (tests/loop/identify_fixtures) through the whole
# chain — synth-lab's shots simulated at the lab's resolution, rendered, sized and sieved — and runs the
# cases on them. Needed when the simulation, the renderer or the sizing changes what the lab measures;
# commit the new fixtures with the change. About 15 min on 2 cores.
# Usage: bash scripts/regenerate_fixtures.sh [BUILD_DIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bdir="${1:-$root/build}"
CRUSHLAB_TARGETS="crushlab_identify_tests" bash "$root/scripts/build.sh" "$bdir" Release
(cd "$bdir" && CRUSHLAB_REGENERATE_FIXTURES=1 ctest --output-on-failure -L identify)
git -C "$root" status --short tests/loop/identify_fixtures
