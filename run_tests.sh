#!/usr/bin/env bash
# Quick start, step 2: every test suite, after ./setup.sh has built build/.
#   1. every test of build/ (ctest -j2): the four tiers of tests/CMakeLists.txt,
#      unit, app (runs the programs), realdata (../shared/data) and slow
#      (accuracy sweeps on generated data), and package: the installed
#      package (consumer projects, pkg-config) and the .deb (cpack, dpkg -x,
#      the programs run from the unpacked folder);
#   2. ASan+UBSan: the unit and app tiers built with clang under both
#      sanitizers in build/asan, then every libFuzzer target on its
#      regression inputs and seed corpus and for a fixed number of runs
#      with a fixed seed (fuzz/check_fuzzers.sh: reproducible);
#   3. TSan: the multithreaded suites (live pipeline, MCL) in build/tsan.
# Phases 2 and 3 are .ci/sanitizers.sh; each prints its time.
#   ./run_tests.sh          everything
#   ./run_tests.sh --quick  the unit and app tiers of build/ only
# Exit status: non-zero as soon as a phase fails.
set -euo pipefail
cd "$(dirname "$0")"

if [ ! -f build/CTestTestfile.cmake ]; then
  echo "run_tests.sh: build/ is not configured; run ./setup.sh first" >&2
  exit 2
fi

t0=$SECONDS
if [ "${1:-}" = "--quick" ]; then
  echo "=== tests (build/, unit and app tiers)"
  ctest --test-dir build --output-on-failure -j2 -L '^(unit|app)$'
  echo "=== tests (build/, unit and app tiers): $((SECONDS - t0)) s"
  exit 0
fi
echo "=== tests (build/)"
ctest --test-dir build --output-on-failure -j2
echo "=== tests (build/): $((SECONDS - t0)) s"

bash .ci/sanitizers.sh
echo "=== all test suites passed in $((SECONDS - t0)) s"
