#!/usr/bin/env bash
# The CI fuzzing phase: reproducible, so the same commit gives the same result.
#   fuzz/check_fuzzers.sh BUILD_DIR [RUNS] [SEED] [TARGET...]
# For each target: (1) every input of fuzz/regressions/<target>/ and
# fuzz/corpus/<target>/ once (libFuzzer given files runs them and stops);
# (2) RUNS (default 10000; fuzz_checkpoint a fifth) mutations from that corpus with -seed=SEED
# (default 1), the seeds listed in a fixed order (-seed_inputs; libFuzzer
# would take a directory in readdir order) and no time-based options
# (-reload=0, no -max_total_time), address-space randomisation off
# (setarch -R) and the fuzz targets' temporary paths of a fixed length. The open-ended search with varying seeds
# is fuzz/run_fuzzers.sh. BUILD_DIR is configured with -DPCL_LIVE_CLUSTER_FUZZ=ON.
# Limits: -malloc_limit_mb=64 (no single allocation of 64 MB or more on these
# inputs of at most a few kB), -rss_limit_mb=2048, -timeout=25.
# Exit status: 0 when nothing failed. A failing input is left in
# BUILD_DIR/fuzz/ci/crashes/<target>/, the logs in BUILD_DIR/fuzz/ci/logs/.
set -u
if [ $# -lt 1 ]; then
  echo "usage: $0 BUILD_DIR [RUNS] [SEED] [TARGET...]" >&2
  exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "$1" && pwd) || exit 2
shift
runs=${1:-10000}
[ $# -gt 0 ] && shift
seed=${1:-1}
[ $# -gt 0 ] && shift
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(fuzz_keyframe_pcd fuzz_abc_graph fuzz_checkpoint)

export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:symbolize=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
limits=(-malloc_limit_mb=64 -rss_limit_mb=2048 -timeout=25)
# Address-space randomisation changes the heap addresses that compares and
# hashes see, and so what libFuzzer learns from them: off where allowed.
no_aslr=()
if setarch "$(uname -m)" -R true 2>/dev/null; then
  no_aslr=(setarch "$(uname -m)" -R)
else
  echo "check_fuzzers.sh: setarch -R not permitted; runs may differ with the heap layout" >&2
fi
status=0
for t in "${targets[@]}"; do
  exe=$build/fuzz/$t
  if [ ! -x "$exe" ]; then
    echo "$t: $exe not built" >&2
    status=1
    continue
  fi
  ci=$build/fuzz/ci
  work=$ci/corpus/$t
  crashes=$ci/crashes/$t
  mkdir -p "$ci/logs" "$crashes"
  rm -rf "$work" && mkdir -p "$work"
  inputs=()
  while IFS= read -r f; do inputs+=("$f"); done < <(LC_ALL=C ls -d "$here/regressions/$t/"* "$here/corpus/$t/"* 2>/dev/null | grep -v '/README.md$')
  if [ ${#inputs[@]} -eq 0 ]; then
    echo "$t: no inputs under fuzz/regressions or fuzz/corpus" >&2
    status=1
    continue
  fi
  replay_log=$ci/logs/$t.replay.log
  "${no_aslr[@]}" "$exe" "${limits[@]}" -artifact_prefix="$crashes/" "${inputs[@]}" >"$replay_log" 2>&1
  rc=$?
  echo "== $t: ${#inputs[@]} regression and seed inputs replayed (exit $rc)"
  if [ $rc -ne 0 ]; then
    echo "$t: FAILED on a regression or seed input (log: $replay_log)" >&2
    grep -m 5 -E 'Running:|ERROR: (AddressSanitizer|libFuzzer|UndefinedBehaviorSanitizer)|runtime error' "$replay_log" >&2
    status=1
    continue
  fi
  list=$ci/$t.seeds
  (IFS=,; echo "${inputs[*]}") >"$list"
  log=$ci/logs/$t.log
  # The checkpoint target saves and reloads two checkpoints per input (about
  # 20 ms under ASan, against well under 1 ms for the others): a fifth of the runs.
  target_runs=$runs
  [ "$t" = fuzz_checkpoint ] && target_runs=$(( (runs + 4) / 5 ))
  "${no_aslr[@]}" "$exe" "$work" -seed_inputs=@"$list" -seed="$seed" -runs="$target_runs" -reload=0 "${limits[@]}" \
    -print_final_stats=1 -artifact_prefix="$crashes/" >"$log" 2>&1
  rc=$?
  echo "== $t: $target_runs runs, -seed=$seed (exit $rc, log: $log)"
  grep -E '^stat::(number_of_executed_units|new_units_added|peak_rss_mb)' "$log"
  if [ $rc -ne 0 ]; then
    echo "$t: FAILED; inputs in $crashes:" >&2
    ls -la "$crashes" >&2
    grep -m 5 -E 'ERROR: (AddressSanitizer|libFuzzer|UndefinedBehaviorSanitizer)|runtime error|malloc\(' "$log" >&2
    status=1
  else
    rmdir "$crashes" 2>/dev/null || true
  fi
done
exit $status
