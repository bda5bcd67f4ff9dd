#!/usr/bin/env bash
# Times pcl_live_cluster_mcl against the reference `mcl --abc -I 2` (Debian
# mcl 22-282) as whole processes, one thread each, on several graph
# families and degrees, checks that both give the same partition (compared
# as sets of clusters) and prints a markdown table.
#
#   bench/compare_mcl_families.sh [BUILD_DIR]
#     BUILD_DIR  build tree holding apps/ and bench/ (default: ./build)
#   env SIZES="2000 20000"      node counts of the generated families
#   env DEGREES="10 40 100"     edge lines per node of the generated families
#   env FAMILIES="groups er powerlaw"
#       groups   dense groups with weak cross edges (co-occurrence-like)
#       er       Erdos-Renyi random graph
#       powerlaw Chung-Lu graph with power-law degrees (exponent 2.5)
#     (all from `pcl_live_cluster_bench_mcl --family F NODES DEGREE SEED FILE`)
#   env SKIP="er:20000:100 ..."  family:nodes:degree cases to leave out
#   env REAL="a.abc b.abc ..."   co-occurrence graphs exported from real runs
#     (`pcl_live_cluster_sequence SEQ -o DIR -export_abc FILE`), timed as
#     they are; REAL_UNION=1 also times their disjoint union (labels
#     prefixed per file), a real-run graph of the summed size
#   env TIMEOUT=600              seconds allowed per program run
#   env WORK=/tmp/...            where graphs and outputs go (default: a temp dir)
#   env APP=...                  the program to time instead of BUILD_DIR/apps/pcl_live_cluster_mcl
#
# Wall and CPU (user) time and peak memory come from /usr/bin/time -f
# '%e %U %M'. The machine may be shared: the two programs run back to back
# on each graph, so compare the ratio; the load average is printed.
set -euo pipefail

BUILD=${1:-build}
SIZES=${SIZES:-2000 20000}
DEGREES=${DEGREES:-10 40 100}
FAMILIES=${FAMILIES:-groups er powerlaw}
SKIP=${SKIP:-}
REAL=${REAL:-}
REAL_UNION=${REAL_UNION:-0}
TIMEOUT=${TIMEOUT:-600}
MCL=${MCL:-/usr/bin/mcl}
APP=${APP:-$BUILD/apps/pcl_live_cluster_mcl}
GEN="$BUILD/bench/pcl_live_cluster_bench_mcl"
TIME=/usr/bin/time

for f in "$APP" "$GEN" "$MCL" "$TIME"; do
  if [[ ! -x "$f" ]]; then
    echo "compare_mcl_families.sh: $f not found or not executable" >&2
    exit 1
  fi
done

WORK=${WORK:-$(mktemp -d /tmp/compare_mcl_families.XXXXXX)}
mkdir -p "$WORK"

# run NAME CMD... : runs CMD under /usr/bin/time; sets WALL, CPU, RSS (MiB), OK.
run() {
  local name=$1
  shift
  OK=1
  if ! "$TIME" -f "%e %U %M" -o "$WORK/$name.time" timeout "$TIMEOUT" "$@" > "$WORK/$name.stdout" 2> "$WORK/$name.stderr"; then
    OK=0
    WALL="> $TIMEOUT" CPU=- RSS=-
    return
  fi
  read -r WALL CPU RSS < <(tail -n 1 "$WORK/$name.time")
  RSS=$(awk -v k="$RSS" 'BEGIN { printf "%.0f", k / 1024 }')
}

# same_partition A B: both cluster files hold the same set of clusters.
same_partition() {
  local canon='{ n = split($0, a, /[ \t]+/); m = 0; for (i = 1; i <= n; ++i) if (a[i] != "") b[++m] = a[i];
                 # insertion sort of the members
                 for (i = 2; i <= m; ++i) { x = b[i]; j = i - 1; while (j > 0 && b[j] > x) { b[j + 1] = b[j]; --j } b[j + 1] = x }
                 s = ""; for (i = 1; i <= m; ++i) s = s (i > 1 ? "\t" : "") b[i]; if (m) print s }'
  cmp -s <(LC_ALL=C awk "$canon" "$1" | LC_ALL=C sort) <(LC_ALL=C awk "$canon" "$2" | LC_ALL=C sort)
}

status=0
row() {  # row FAMILY FILE
  local family=$1 g=$2 base
  base=$(basename "$g" .abc)
  local nodes edges
  nodes=$(awk '{ print $1; print $2 }' "$g" | LC_ALL=C sort -u | wc -l)
  edges=$(wc -l < "$g")
  run "mcl_$base" "$MCL" "$g" --abc -I 2 -te 1 -o "$WORK/mcl_$base.out"
  local mw=$WALL mc=$CPU mr=$RSS mok=$OK
  run "ours_$base" "$APP" "$g" -I 2 -te 1 -o "$WORK/ours_$base.out"
  local ow=$WALL oc=$CPU orss=$RSS ook=$OK
  local eq ratio cratio
  if [[ $mok == 1 && $ook == 1 ]]; then
    if same_partition "$WORK/mcl_$base.out" "$WORK/ours_$base.out"; then eq=yes; else eq=NO; status=1; fi
    ratio=$(awk -v a="$mw" -v b="$ow" 'BEGIN { if (b > 0) printf "%.2fx", a / b; else print "-" }')
    cratio=$(awk -v a="$mc" -v b="$oc" 'BEGIN { if (b > 0) printf "%.2fx", a / b; else print "-" }')
  else
    eq=- ratio=- cratio=-
    [[ $ook == 1 ]] || status=1
  fi
  printf "| %s | %s | %s | %s / %s | %s / %s | %s | %s | %s / %s | %s |\n" "$family" "$nodes" "$edges" "$mw" "$mc" \
    "$ow" "$oc" "$ratio" "$cratio" "$mr" "$orss" "$eq"
}

echo "Machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg) at start; $("$MCL" --version | head -n 1)"
echo
echo "| family | nodes | edges | mcl wall / CPU s | ours wall / CPU s | wall ratio | CPU ratio | MiB mcl / ours | equal |"
echo "|:-------|------:|------:|-----------------:|------------------:|-----------:|----------:|---------------:|:-----:|"
for r in $REAL; do
  row "real $(basename "$r" .abc)" "$r"
done
if [[ $REAL_UNION == 1 && -n $REAL ]]; then
  u="$WORK/real_union.abc"
  if [[ ! -s $u ]]; then
    k=0
    for r in $REAL; do
      k=$((k + 1))
      awk -v p="g$k." 'NF == 3 { print p $1 "\t" p $2 "\t" $3 }' "$r"
    done > "$u"
  fi
  row "real (union of the above)" "$u"
fi
for n in $SIZES; do
  for family in $FAMILIES; do
    for d in $DEGREES; do
      if [[ " $SKIP " == *" $family:$n:$d "* ]]; then
        continue
      fi
      g="$WORK/${family}_${n}_d${d}.abc"
      [[ -s "$g" ]] || "$GEN" --family "$family" "$n" "$d" 1 "$g"
      row "$family, degree $d" "$g"
    done
  done
done
echo
echo "Ratios are mcl / ours (above 1: ours is faster). Load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)."
echo "Work files in $WORK."
exit $status
