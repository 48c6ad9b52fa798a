#!/usr/bin/env bash
# The tests: installs what is missing, builds (Release), runs ctest, then a Debug build with
# AddressSanitizer + UndefinedBehaviorSanitizer running the unit tests, the fuzzing suite and the
# command line's input-handling cases.
# The sanitizer build runs beside the Release build (both builds' serial stretches filled).
# Usage: bash scripts/test.sh [--no-sanitize]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/deps.sh"
sanitize=1; [ "${1:-}" = "--no-sanitize" ] && sanitize=0
asan_pid=""
if ((sanitize)); then
  # Only what the stage runs (the command line and the unit and fuzzing test programs): the
  # end-to-end cases run from the Release build against this executable (CRUSHLAB_TEST_BIN); the
  # verification, render, imaging, loop and identify programs and the benchmarks are not run here.
  # -g1: line tables only (the sanitizers' reports keep functions and file:line); 236 s against 261 s
  # with -g for these targets (AMD EPYC VM, 2 cores, one after the other, 2026-12-24).
  mkdir -p "$root/build-asan"
  # Beside the Release build, at the same priority: each fills the other's serial stretches (linking,
  # precompiled headers); at idle priority it ran mostly after the Release ctest, 15 s slower in all.
  # Its own session and process group (setsid): a failing Release stage stops the whole build.
  CRUSHLAB_TARGETS="crushlab crushlab_unit_tests crushlab_fuzz_tests" setsid \
    bash "$root/scripts/build.sh" "$root/build-asan" Debug -DCRUSHLAB_SANITIZE=ON -DCMAKE_CXX_FLAGS_DEBUG=-g1 \
    > "$root/build-asan/build.log" 2>&1 &
  asan_pid=$!
  trap '[ -n "$asan_pid" ] && kill -- "-$asan_pid" 2>/dev/null || true' EXIT
fi
bash "$root/scripts/build.sh" "$root/build" Release
(cd "$root/build" && ctest --output-on-failure -j"$(nproc)")
echo "crushlab: Release test log in $root/build/Testing/Temporary/LastTest.log"
if ((sanitize)); then
  if ! wait "$asan_pid"; then asan_pid=""; cat "$root/build-asan/build.log"; echo "crushlab: the sanitizer build failed" >&2; exit 1; fi
  asan_pid=""
  echo "crushlab: sanitizer build log in $root/build-asan/build.log"
  # Unit tests and the fuzzing suite, then the command line end to end on its input handling (the
  # executable itself built with the sanitizers). The fuzzing suite here draws other mutations (seed 1)
  # than the Release stage, fewer of them: 300 per input kind beside its 1,000 (the campaign kind 100),
  # 6 refused inputs per kind through the executable beside its 12 (under the sanitizers a case costs
  # ~20x more); the poured
  # pile is poured once (CRUSHLAB_SANITIZER_STAGE: its repeatability is the Release stage's check).
  # The CLI cases (one process) run beside ctest's two: no core idles while they run.
  cd "$root/build-asan"
  export ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    CRUSHLAB_FUZZ_CASES=300 CRUSHLAB_FUZZ_CLI_CASES=6 CRUSHLAB_FUZZ_SEED=1 CRUSHLAB_SANITIZER_STAGE=1
  CRUSHLAB_TEST_BIN="$root/build-asan/crushlab" "$root/build/tests/crushlab_e2e_tests" \
    --gtest_filter="Cli_Inputs.*:Cli_Help.*:Cli_Run.UnknownKey*:Cli_Run.MissingFile*:Cli_Campaign.BadCampaign*" > cli_cases.log 2>&1 &
  cli_pid=$!
  ctest_rc=0; ctest --output-on-failure -j"$(nproc)" -L "unit|fuzz" || ctest_rc=$?
  cli_rc=0; wait "$cli_pid" || cli_rc=$?
  ((cli_rc == 0)) || { cat cli_cases.log; echo "crushlab: the CLI's input cases failed under the sanitizers" >&2; }
  ((ctest_rc == 0 && cli_rc == 0)) || exit 1
  echo "crushlab: sanitizer test logs in $root/build-asan/Testing/Temporary/LastTest.log and $root/build-asan/cli_cases.log"
fi
