#!/usr/bin/env bash
# The quick-start demo: generates a synthetic tabletop scene into
# data/generated/ and clusters its features. Usage: data/demo.sh BUILD_DIR
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="$(cd "${1:-$here/../build}" && pwd)"
apps="$build/apps"
out="$here/generated"
mkdir -p "$out"

echo "== generating a synthetic organized RGB-D keyframe (tabletop, 6 objects)"
"$apps/pcl_live_cluster_synthetic" keyframe "$out/tabletop_keyframe.pcd"

echo "== clustering its features (default method: dense mode on this organized keyframe)"
"$apps/pcl_live_cluster_keyframe" "$out/tabletop_keyframe.pcd" "$out/tabletop_keyframe_clusters.pcd"
echo "== wrote $out/tabletop_keyframe_clusters.pcd (label = cluster)"

echo "== generating a synthetic RGB-D sequence (camera sweeping past the tabletop, 24 frames)"
"$apps/pcl_live_cluster_synthetic" sequence "$out" -path sweep -frames 24 # frames in $out/sweep

echo "== the live pipeline on it (default method): tracking, keyframe clustering, co-occurrence, background MCL"
"$apps/pcl_live_cluster_sequence" "$out/sweep" -o "$out/sweep_result"
echo "== done: $out/sweep_result/map.pcd (label = persistent cluster id), timings.csv, trajectory.csv"
