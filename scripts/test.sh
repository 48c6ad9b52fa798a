#!/usr/bin/env bash
# The tests: installs what is missing, builds (Release), runs ctest, then a Debug build with
# AddressSanitizer + UndefinedBehaviorSanitizer running the unit tests.
# Usage: bash scripts/test.sh [--no-sanitize]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/deps.sh"
bash "$root/scripts/build.sh" "$root/build" Release
(cd "$root/build" && ctest --output-on-failure -j"$(nproc)")
echo "crushlab: Release test log in $root/build/Testing/Temporary/LastTest.log"
if [ "${1:-}" != "--no-sanitize" ]; then
  bash "$root/scripts/build.sh" "$root/build-asan" Debug -DCRUSHLAB_SANITIZE=ON
  (cd "$root/build-asan" && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
     ctest --output-on-failure -j"$(nproc)" -L unit)
  echo "crushlab: sanitizer test log in $root/build-asan/Testing/Temporary/LastTest.log"
fi
