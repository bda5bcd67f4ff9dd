#!/usr/bin/env bash
# Quick start, step 2: every test suite, after ./setup.sh has built build/.
#   1. the unit, app, real-data and package tests of build/ (ctest -j2);
#   2. ASan+UBSan: the whole suite again, built with clang under both
#      sanitizers in build/asan, then every libFuzzer target on its
#      regression inputs and seed corpus and for a fixed number of runs
#      with a fixed seed (fuzz/check_fuzzers.sh: reproducible);
#   3. TSan: the multithreaded suites (live pipeline, MCL) in build/tsan.
# Phases 2 and 3 are .ci/sanitizers.sh; each prints its time.
#   ./run_tests.sh          everything (about 30-45 min on 2 cores)
#   ./run_tests.sh --quick  phase 1 only (about 5 min)
# Exit status: non-zero as soon as a phase fails.
set -euo pipefail
cd "$(dirname "$0")"

if [ ! -f build/CTestTestfile.cmake ]; then
  echo "run_tests.sh: build/ is not configured; run ./setup.sh first" >&2
  exit 2
fi

t0=$SECONDS
echo "=== tests (build/)"
ctest --test-dir build --output-on-failure -j2
echo "=== tests (build/): $((SECONDS - t0)) s"

[ "${1:-}" = "--quick" ] && exit 0
bash .ci/sanitizers.sh
echo "=== all test suites passed in $((SECONDS - t0)) s"
