#!/usr/bin/env bash
# Sanitizer runs of the test suite: ASan+UBSan over the whole ctest suite,
# then TSan over the two multithreaded suites (live clustering, MCL).
# Build trees go under build/ (git-ignored). Run from anywhere.
# SANITIZERS=asan or SANITIZERS=tsan runs one phase only.
set -euo pipefail
cd "$(dirname "$0")/.."
ci_dir=$PWD/.ci
phases=${SANITIZERS:-asan tsan}

phase() { # name command...
  local name=$1 t0=$SECONDS; shift
  echo "=== ${name}"
  "$@"
  echo "=== ${name}: $((SECONDS - t0)) s"
}

# gtest_discover_tests runs the test executables at build time, so the
# sanitizer options are exported before building too. Tests that spawn the
# apps (std::system) inherit them.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:halt_on_error=1:detect_odr_violation=0:suppressions=${ci_dir}/asan.supp"
export LSAN_OPTIONS="suppressions=${ci_dir}/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=${ci_dir}/tsan.supp"

if [[ " $phases " == *" asan "* ]]; then
  phase "asan configure" cmake -S . -B build/asan -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined" \
    -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined \
    -DCMAKE_SHARED_LINKER_FLAGS=-fsanitize=address,undefined \
    -DPCL_LIVE_CLUSTER_BUILD_BENCH=OFF
  phase "asan build" cmake --build build/asan -j2
  phase "asan tests" ctest --test-dir build/asan --output-on-failure -j2
fi

if [[ " $phases " == *" tsan "* ]]; then
  phase "tsan configure" cmake -S . -B build/tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS="-fsanitize=thread -fno-omit-frame-pointer" \
    -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread \
    -DCMAKE_SHARED_LINKER_FLAGS=-fsanitize=thread \
    -DPCL_LIVE_CLUSTER_BUILD_BENCH=OFF
  # The two suites spawn these apps (std::system), so they are built too.
  phase "tsan build" cmake --build build/tsan -j2 --target test_live_clustering test_markov_clustering \
    pcl_live_cluster_sequence pcl_live_cluster_mcl
  tsan_tests() {
    (cd build/tsan && ./tests/test_live_clustering && ./tests/test_markov_clustering)
  }
  phase "tsan tests" tsan_tests
fi
