#!/usr/bin/env bash
# The open-ended search: every libFuzzer target of fuzz/ for SECONDS (default
# 600) with a new random seed each run, from its seed corpus and regression
# inputs. Run it for at least 10 minutes per target before a change to a
# loader or parser is merged. CI runs fuzz/check_fuzzers.sh instead (fixed
# inputs, runs and seed: the same commit gives the same result).
#   fuzz/run_fuzzers.sh BUILD_DIR [SECONDS] [TARGET...]
# BUILD_DIR is a build configured with -DPCL_LIVE_CLUSTER_FUZZ=ON (clang).
# Exit status: 0 when no target crashed, 1 otherwise. What it finds (crashes,
# timeouts, out-of-memory, single allocations of 64 MB or more) is left for
# triage in fuzz/crashes/<target>/; once fixed, move it to
# fuzz/regressions/<target>/. The log of each run (with its seed, "INFO:
# Seed:") is BUILD_DIR/fuzz/logs/<target>.log, the grown corpus
# BUILD_DIR/fuzz/corpus/<target>/ (the seeds in fuzz/corpus/ are not touched).
set -u
if [ $# -lt 1 ]; then
  echo "usage: $0 BUILD_DIR [SECONDS] [TARGET...]" >&2
  exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "$1" && pwd) || exit 2
seconds=${2:-600}
shift $(( $# < 2 ? $# : 2 ))
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(fuzz_keyframe_pcd fuzz_abc_graph fuzz_checkpoint)

export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:symbolize=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
status=0
for t in "${targets[@]}"; do
  exe=$build/fuzz/$t
  if [ ! -x "$exe" ]; then
    echo "$t: $exe not built" >&2
    status=1
    continue
  fi
  work=$build/fuzz/corpus/$t
  crashes=$here/crashes/$t
  logs=$build/fuzz/logs
  mkdir -p "$work" "$crashes" "$logs"
  cp -n "$here/corpus/$t/"* "$work/" 2>/dev/null || true
  for f in "$here/regressions/$t/"*; do
    [ -f "$f" ] && cp -n "$f" "$work/regression-$(basename "$f")"
  done
  echo "== $t: $seconds s (log: $logs/$t.log)"
  "$exe" "$work" -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=64 -timeout=10 \
    -print_final_stats=1 -artifact_prefix="$crashes/" >"$logs/$t.log" 2>&1
  rc=$?
  grep -m 1 -E '^INFO: Seed:' "$logs/$t.log"
  grep -E '^#[0-9]+.*(DONE|pulse)' "$logs/$t.log" | tail -n 1
  grep -E '^stat::(number_of_executed_units|average_exec_per_sec|peak_rss_mb)' "$logs/$t.log"
  if [ $rc -ne 0 ]; then
    echo "$t: FAILED (exit $rc); inputs in $crashes:" >&2
    ls -la "$crashes" >&2
    grep -m 5 -E 'ERROR: (AddressSanitizer|libFuzzer|UndefinedBehaviorSanitizer)|runtime error' "$logs/$t.log" >&2
    status=1
  else
    rmdir "$crashes" 2>/dev/null || true
  fi
done
rmdir "$here/crashes" 2>/dev/null || true
exit $status
