#!/usr/bin/env bash
# The global stage on a map of the size of the owners' 1000-frame kitchen:
# 7scenes-kitchen-long (300 frames) played forward, back, forward and back
# to frame 100 (1097 frames of real RGB-D, poses included), so that the map
# grows to about 7 000 features as a long run's does (a lost track comes back
# with a new id). Runs the live pipeline on it (`-schedule latest`: region
# updates on the worker, the from-scratch refresh in the background) and
# replays its keyframes through pcl_live_cluster_bench_global (region update
# against from-scratch MCL, one thread, ARI at checkpoints).
#
#   bench/kitchen_there_and_back.sh [BUILD_DIR] [DATA_DIR]
#     BUILD_DIR  build tree holding apps/ and bench/ (default: ./build)
#     DATA_DIR   the shared data (default: ../shared/data)
#   env WORK=/tmp/...   where the sequence and the outputs go (default: a temp dir)
set -euo pipefail

BUILD=${1:-build}
DATA=${2:-../shared/data}
SRC="$DATA/7scenes-kitchen-long"
SEQ_APP="$BUILD/apps/pcl_live_cluster_sequence"
BENCH="$BUILD/bench/pcl_live_cluster_bench_global"
for f in "$SEQ_APP" "$BENCH"; do
  [[ -x "$f" ]] || { echo "kitchen_there_and_back.sh: $f not found or not executable" >&2; exit 1; }
done
[[ -f "$SRC/frame-000299.depth.png" ]] ||
  { echo "kitchen_there_and_back.sh: $SRC: not the 300-frame 7scenes-kitchen-long folder" >&2; exit 1; }
SRC=$(cd "$SRC" && pwd)
WORK=${WORK:-$(mktemp -d)}
SEQ="$WORK/kitchen-there-and-back"
rm -rf "$SEQ" "$WORK/run"
mkdir -p "$SEQ"
cp "$SRC/camera-intrinsics.txt" "$SEQ/"
i=0
for f in $(seq 0 299) $(seq 298 -1 0) $(seq 1 299) $(seq 298 -1 100); do
  src=$(printf 'frame-%06d' "$f")
  dst=$(printf 'frame-%06d' "$i")
  for e in color.jpg depth.png pose.txt; do ln -s "$SRC/$src.$e" "$SEQ/$dst.$e"; done
  i=$((i + 1))
done
echo "# $i frames in $SEQ"
"$SEQ_APP" "$SEQ" -o "$WORK/run" -schedule latest | grep -E '^Done'
# Global runs of the live pipeline once the map holds 6 000 features or more.
awk -F, '$1 == "global" && $4 >= 6000 { n++; u += $7; g += $8; if ($7 + $8 > m) m = $7 + $8 }
  END { if (n) printf "# live, map >= 6000 features: %d global runs, update mean %.1f ms, graph mean %.1f ms, max update + graph %.1f ms\n", n, u / n, g / n, m }' \
  "$WORK/run/timings.csv"
"$BENCH" --replay "$WORK/run" --check 5 > "$WORK/replay.csv"
tail -n 2 "$WORK/replay.csv"
echo "# per keyframe: $WORK/replay.csv"
