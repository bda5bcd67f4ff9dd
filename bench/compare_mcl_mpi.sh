#!/usr/bin/env bash
# Times pcl_live_cluster_mcl_mpi under mpirun on 1, 4 and 9 ranks against the
# in-process pcl_live_cluster_mcl on one generated co-occurrence-like graph,
# checks that the cluster files are identical, and prints a markdown table.
#
#   bench/compare_mcl_mpi.sh [BUILD_DIR] [NODES] [RANKS...]
#     BUILD_DIR  build tree holding apps/ and bench/ (default: ./build)
#     NODES      graph size (default: 20000)
#     RANKS      rank counts, squares (default: 1 4 9)
#   env WORK=/tmp/...  where the graph and outputs go (default: a temp dir)
#   env MPIRUN="mpirun --allow-run-as-root --oversubscribe"  the launcher
#
# The graph comes from `pcl_live_cluster_bench_mcl --generate NODES 7 FILE`.
# Wall time and CPU time (user + system, all ranks: mpirun waits for them) of
# the whole job from /usr/bin/time; peak resident memory: of the
# process for the in-process MCL (/usr/bin/time), of every rank for the MPI
# tool (getrusage, printed by the tool as "max RSS per rank MIN .. MAX MiB").
set -euo pipefail

BUILD=${1:-build}
NODES=${2:-20000}
shift 2 || shift $# || true
RANKS=${*:-1 4 9}
MPIRUN=${MPIRUN:-mpirun --allow-run-as-root --oversubscribe}
APP=$BUILD/apps/pcl_live_cluster_mcl
MPI_APP=$BUILD/apps/pcl_live_cluster_mcl_mpi
GEN=$BUILD/bench/pcl_live_cluster_bench_mcl
TIME=/usr/bin/time
for f in "$APP" "$MPI_APP" "$GEN" "$TIME"; do
  [[ -x "$f" ]] || { echo "compare_mcl_mpi.sh: $f not found or not executable" >&2; exit 1; }
done
WORK=${WORK:-$(mktemp -d /tmp/compare_mcl_mpi.XXXXXX)}
mkdir -p "$WORK"
G=$WORK/graph_$NODES.abc
[[ -s "$G" ]] || "$GEN" --generate "$NODES" 7 "$G"
EDGES=$(wc -l < "$G")

echo "Machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg); graph $NODES nodes, $EDGES edge lines"
echo
echo "| program | ranks | wall s | CPU s | max RSS per rank MiB | iterations | clusters | same file |"
echo "|:--------|------:|-------:|------:|---------------------:|-----------:|---------:|:---------:|"
"$TIME" -f "%e %U %S %M" -o "$WORK/inproc.time" "$APP" "$G" -o "$WORK/inproc.out" 2> "$WORK/inproc.log"
read -r WALL USR SYS RSS < <(tail -n 1 "$WORK/inproc.time")
CPU=$(awk -v u="$USR" -v s="$SYS" 'BEGIN { printf "%.1f", u + s }')
IT=$(grep -o '[0-9]* iterations' "$WORK/inproc.log" | cut -d' ' -f1)
echo "| pcl_live_cluster_mcl (in-process, 1 thread) | 1 | $WALL | $CPU | $(awk -v k="$RSS" 'BEGIN { printf "%.0f", k / 1024 }') | $IT | $(wc -l < "$WORK/inproc.out") | - |"
for N in $RANKS; do
  "$TIME" -f "%e %U %S" -o "$WORK/mpi$N.time" $MPIRUN -np "$N" "$MPI_APP" "$G" -o "$WORK/mpi$N.out" 2> "$WORK/mpi$N.log"
  read -r WALL USR SYS < <(tail -n 1 "$WORK/mpi$N.time")
  CPU=$(awk -v u="$USR" -v s="$SYS" 'BEGIN { printf "%.1f", u + s }')
  RSS=$(grep -o 'max RSS per rank [0-9.]* \.\. [0-9.]*' "$WORK/mpi$N.log" | awk '{ printf "%.0f .. %.0f", $5, $7 }')
  IT=$(grep -o '[0-9]* iterations' "$WORK/mpi$N.log" | cut -d' ' -f1)
  SAME=no
  cmp -s "$WORK/inproc.out" "$WORK/mpi$N.out" && SAME=yes
  echo "| pcl_live_cluster_mcl_mpi | $N | $WALL | $CPU | $RSS | $IT | $(wc -l < "$WORK/mpi$N.out") | $SAME |"
done
echo
echo "Load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
