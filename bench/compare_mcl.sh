#!/usr/bin/env bash
# Times pcl_live_cluster_mcl against the reference `mcl --abc -I 2` (Debian
# mcl 22-282) as whole processes on the same generated co-occurrence-like
# graphs, checks that the partitions are equal, and prints a markdown table.
#
#   bench/compare_mcl.sh [BUILD_DIR] [SIZES...]
#     BUILD_DIR  build tree holding apps/ and bench/ (default: ./build)
#     SIZES      node counts (default: 2000 20000)
#   env THREADS="1 2"   thread counts to run both programs with (-te)
#   env WORK=/tmp/...   where graphs and outputs go (default: a temp dir)
#   env APP=...         the program to time instead of BUILD_DIR/apps/pcl_live_cluster_mcl
#
# Graphs come from `pcl_live_cluster_bench_mcl --generate NODES SEED FILE`
# (the benchmark's generator). Wall time and user+system CPU time are taken
# from /usr/bin/time; peak resident memory as well.
set -euo pipefail

BUILD=${1:-build}
shift || true
SIZES=${*:-2000 20000}
THREADS=${THREADS:-1 2}
MCL=${MCL:-/usr/bin/mcl}
APP=${APP:-$BUILD/apps/pcl_live_cluster_mcl}
GEN="$BUILD/bench/pcl_live_cluster_bench_mcl"
TIME=/usr/bin/time

for f in "$APP" "$GEN" "$MCL" "$TIME"; do
  if [[ ! -x "$f" ]]; then
    echo "compare_mcl.sh: $f not found or not executable" >&2
    exit 1
  fi
done

WORK=${WORK:-$(mktemp -d /tmp/compare_mcl.XXXXXX)}
mkdir -p "$WORK"

# run NAME CMD... : runs CMD under /usr/bin/time, sets WALL, CPU, RSS (MiB).
run() {
  local name=$1
  shift
  "$TIME" -f "%e %U %S %M" -o "$WORK/$name.time" "$@" > "$WORK/$name.stdout" 2> "$WORK/$name.stderr" || {
    echo "compare_mcl.sh: $name failed, see $WORK/$name.stderr" >&2
    exit 1
  }
  read -r WALL USR SYS RSS < <(tail -n 1 "$WORK/$name.time")
  CPU=$(awk -v u="$USR" -v s="$SYS" 'BEGIN { printf "%.2f", u + s }')
  RSS=$(awk -v k="$RSS" 'BEGIN { printf "%.0f", k / 1024 }')
}

# Canonical form of a cluster file: members sorted inside each line, lines sorted.
canon() {
  awk -F '\t' '{ for (i = 1; i <= NF; ++i) print NR "\t" $i }' "$1" | LC_ALL=C sort -t "$(printf '\t')" -k1,1n -k2,2 |
    awk -F '\t' '$1 != c { if (NR > 1) print s; c = $1; s = $2; next } { s = s "\t" $2 } END { if (NR) print s }' |
    LC_ALL=C sort
}

echo "Machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg); $("$MCL" --version | head -n 1)"
echo
echo "| nodes | edges | threads | mcl wall s | ours wall s | wall ratio | mcl CPU s | ours CPU s | CPU ratio | mcl MiB | ours MiB | clusters | equal |"
echo "|------:|------:|--------:|-----------:|------------:|-----------:|----------:|-----------:|----------:|--------:|---------:|---------:|:-----:|"
status=0
# The fixed cost of starting each program (dynamic loading), no graph.
run "mcl_start" "$MCL" --version
ms_w=$WALL ms_c=$CPU ms_r=$RSS
run "ours_start" "$APP" --help
printf "| start-up only | - | - | %s | %s | %s | %s | %s | %s | %s | %s | - | - |\n" "$ms_w" "$WALL" \
  "$(awk -v a="$ms_w" -v b="$WALL" 'BEGIN { if (b > 0) printf "%.2fx", a / b; else print "-" }')" "$ms_c" "$CPU" \
  "$(awk -v a="$ms_c" -v b="$CPU" 'BEGIN { if (b > 0) printf "%.2fx", a / b; else print "-" }')" "$ms_r" "$RSS"
for n in $SIZES; do
  g="$WORK/cooc_$n.abc"
  [[ -s "$g" ]] || "$GEN" --generate "$n" 1 "$g"
  edges=$(wc -l < "$g")
  for t in $THREADS; do
    run "mcl_${n}_$t" "$MCL" "$g" --abc -I 2 -te "$t" -o "$WORK/mcl_${n}_$t.out"
    mw=$WALL mc=$CPU mr=$RSS
    run "ours_${n}_$t" "$APP" "$g" -I 2 -te "$t" -o "$WORK/ours_${n}_$t.out"
    ow=$WALL oc=$CPU orss=$RSS
    if cmp -s <(canon "$WORK/mcl_${n}_$t.out") <(canon "$WORK/ours_${n}_$t.out"); then
      eq=yes
    else
      eq=NO
      status=1
    fi
    clusters=$(wc -l < "$WORK/ours_${n}_$t.out")
    printf "| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n" "$n" "$edges" "$t" "$mw" "$ow" \
      "$(awk -v a="$mw" -v b="$ow" 'BEGIN { printf "%.2fx", a / b }')" "$mc" "$oc" \
      "$(awk -v a="$mc" -v b="$oc" 'BEGIN { printf "%.2fx", a / b }')" "$mr" "$orss" "$clusters" "$eq"
  done
done
echo
echo "Ratios are mcl / ours (above 1: ours is faster). Work files in $WORK."
exit $status
