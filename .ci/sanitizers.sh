#!/usr/bin/env bash
# Sanitizer runs of the test suites (phases 2 and 3 of ./run_tests.sh):
#   asan: one clang tree, build/asan, with AddressSanitizer and
#         UndefinedBehaviorSanitizer on everything and the libFuzzer targets
#         (PCL_LIVE_CLUSTER_FUZZ); the whole ctest suite, then
#         fuzz/check_fuzzers.sh: each fuzz target on its regression inputs
#         and seed corpus, then PLC_FUZZ_RUNS (default 10000) runs with
#         -seed=PLC_FUZZ_SEED (default 1): the same commit gives the same
#         result (the open-ended search, fuzz/run_fuzzers.sh, is not run in
#         CI). Sharing the tree builds the library once for both.
#   tsan: ThreadSanitizer over the multithreaded suites (live pipeline, incremental global stage,
#         MCL) and the apps they spawn, build/tsan; nothing else is built.
# Both run the unit and app tiers of tests/CMakeLists.txt (TSan also the slow
# one); the realdata and slow tiers' accuracy runs stay in the Release tree.
# SANITIZERS="asan" or "tsan" (or "fuzz": the fuzz runs of an existing
# build/asan) selects phases. Run from anywhere. Build trees are git-ignored.
set -euo pipefail
cd "$(dirname "$0")/.."
ci_dir=$PWD/.ci
phases=${SANITIZERS:-asan tsan}
fuzz_runs=${PLC_FUZZ_RUNS:-10000}
fuzz_seed=${PLC_FUZZ_SEED:-1}

phase() { # name command...
  local name=$1 t0=$SECONDS; shift
  echo "=== ${name}"
  "$@"
  echo "=== ${name}: $((SECONDS - t0)) s"
}

# gtest_discover_tests runs the test executables at build time, so the
# sanitizer options are exported before building too. Tests that spawn the
# apps (std::system) inherit them.
# alloc_dealloc_mismatch=0: Debian's PCL 1.13 is built as C++14, where
# Eigen's aligned operator new of PointCloud, Supervoxel ... calls malloc;
# in our C++17 code the same classes use the global new/delete (Eigen leaves
# aligned new to C++17), so a cloud PCL allocates and we release (supervoxels
# in LCCP) is reported as malloc vs operator delete. On glibc both are free.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:halt_on_error=1:detect_odr_violation=0:alloc_dealloc_mismatch=0:suppressions=${ci_dir}/asan.supp"
export LSAN_OPTIONS="suppressions=${ci_dir}/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=${ci_dir}/ubsan.supp"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=${ci_dir}/tsan.supp"

# Options shared by both trees: no benchmarks, no package test (it installs
# and links an uninstrumented consumer), no MPI tool (OpenMPI's own runtime
# is not instrumented and leaks at exit; the tool runs in the Release tree),
# the sanitizer on every target.
# Unity builds: each component's sources compiled as one (the instrumented
# PCL and Eigen templates they share are generated once, not per file); the
# Release tree keeps one object per file.
common=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DPCL_LIVE_CLUSTER_BUILD_BENCH=OFF
        -DPCL_LIVE_CLUSTER_PACKAGE_TEST=OFF -DPLC_WITH_MPI=OFF -DCMAKE_UNITY_BUILD=ON)

if [[ " $phases " == *" asan "* ]]; then
  # ubsan_ignore.txt: UBSan in our code only, not in the Eigen/PCL/OpenCV
  # headers' templates (which it keeps from being inlined: tests ran 5-50x slower).
  san="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -fsanitize-ignorelist=${ci_dir}/ubsan_ignore.txt"
  # -gline-tables-only: the reports keep file:line, the test TUs compile
  # about a fifth faster than with full -g.
  phase "asan configure" cmake -S . -B build/asan "${common[@]}" \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DPCL_LIVE_CLUSTER_FUZZ=ON \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only -DNDEBUG" \
    -DCMAKE_CXX_FLAGS="$san" -DCMAKE_C_FLAGS="$san" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
    -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined"
  phase "asan build" cmake --build build/asan -j2
  # Mesa's GLX and its software DRI driver (VTK's off-screen renders) are
  # dlclose'd at exit, and LeakSanitizer then reports 112 bytes of theirs from
  # an "<unknown module>" that no suppression can name (every -render run).
  # Preloaded, they stay mapped and their memory stays reachable.
  keep_mapped=()
  for lib in /lib/x86_64-linux-gnu/libGLX_mesa.so.0 /usr/lib/x86_64-linux-gnu/dri/swrast_dri.so; do
    [ -f "$lib" ] && keep_mapped+=("$lib")
  done
  preload=$(IFS=:; echo "${keep_mapped[*]}")
  # unit + app tiers (tests/CMakeLists.txt): the realdata and slow tiers run
  # the same code on more data and stay in the Release tree.
  phase "asan tests" env LD_PRELOAD="$preload" ctest --test-dir build/asan --output-on-failure -j2 \
    -LE 'realdata|slow'

  phases="$phases fuzz"
fi

if [[ " $phases " == *" fuzz "* ]]; then
  phase "fuzz (regressions, seeds, ${fuzz_runs} runs of -seed=${fuzz_seed} per target)" \
    bash fuzz/check_fuzzers.sh build/asan "$fuzz_runs" "$fuzz_seed"
fi

if [[ " $phases " == *" tsan "* ]]; then
  # -g1: line tables for the reports, no variable info (compiles faster).
  phase "tsan configure" cmake -S . -B build/tsan "${common[@]}" \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" \
    -DCMAKE_CXX_FLAGS="-fsanitize=thread -fno-omit-frame-pointer" \
    -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread \
    -DCMAKE_SHARED_LINKER_FLAGS=-fsanitize=thread
  # The two suites spawn these apps (std::system), so they are built too.
  phase "tsan build" cmake --build build/tsan -j2 --target test_live_clustering test_markov_clustering \
    test_incremental_markov_clustering test_live_app \
    pcl_live_cluster_sequence pcl_live_cluster_mcl
  # Every tier of the two suites but realdata (the kitchen run: the same
  # threads as the synthetic sequences, on 20 times the frames). Tests of the
  # targets not built here carry no label and are left out by -L.
  # Not the three accuracy sweeps against mcl, nor the incremental stage's
  # 90-keyframe sweep against from-scratch MCL: they run MCL on one thread.
  # Of test_live_app, the frame slot between the camera's thread and the
  # pipeline (LatestFrameSlot.*): the others render their synthetic frames
  # in-process with OpenCV's parallel_for_ on TBB's uninstrumented threads,
  # which TSan reports as races on the images.
  phase "tsan tests" ctest --test-dir build/tsan --output-on-failure -j2 -L 'unit|app|slow' \
    -E '^(MarkovClusteringReference\.(RandomGraphs|SelectionAndRecovery|CooccurrenceLikeGraphs)|IncrementalMarkovClustering\.AStreamStaysCloseToFromScratchMclAtEveryCheckpoint|RgbdKeyframeSourceStream\..*|ReplayFrameStream\..*|LiveApp\..*)$'
fi
