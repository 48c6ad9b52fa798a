#!/usr/bin/env bash
# Configures and builds crushlab. Usage: bash scripts/build.sh [BUILD_DIR] [CMAKE_BUILD_TYPE] [extra cmake args...]
# CRUSHLAB_TARGETS="a b ...": only these targets (and what they need); default all.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bdir="${1:-$root/build}"; btype="${2:-Release}"; shift $(( $# > 2 ? 2 : $# )) || true
cmake -S "$root" -B "$bdir" -DCMAKE_BUILD_TYPE="$btype" "$@" >/dev/null
# shellcheck disable=SC2086  # the list splits into targets
cmake --build "$bdir" -j"$(nproc)" ${CRUSHLAB_TARGETS:+--target $CRUSHLAB_TARGETS}
