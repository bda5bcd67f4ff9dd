#!/usr/bin/env bash
# The .deb check (ctest package_deb, label "package"):
#   run_deb_test.sh BUILD_DIR WORK_DIR
# builds the package with cpack -G DEB, checks that its Depends name Debian
# packages, unpacks it with dpkg -x into a fresh folder and runs programs from
# there with nothing but the system's libraries: no LD_LIBRARY_PATH, and every
# library of the project resolved inside the unpacked folder.
set -euo pipefail
build=$(cd "$1" && pwd)
work=$2
rm -rf "$work"
mkdir -p "$work"
work=$(cd "$work" && pwd)

fail() { echo "package_deb: $*" >&2; exit 1; }

cpack --config "$build/CPackConfig.cmake" -G DEB -B "$work/cpack" >"$work/cpack.log" 2>&1 ||
  { cat "$work/cpack.log"; fail "cpack -G DEB failed"; }
debs=("$work"/cpack/*.deb)
[ ${#debs[@]} -eq 1 ] && [ -f "${debs[0]}" ] || fail "expected one .deb in $work/cpack"
deb=${debs[0]}
depends=$(dpkg-deb -f "$deb" Depends)
echo "package_deb: $(basename "$deb"), Depends: $depends"
# Debian package names (dpkg-shlibdeps), PCL and OpenCV among them.
[[ $depends == *libpcl-* ]] || fail "Depends names no libpcl-* package"
[[ $depends == *libopencv-* ]] || fail "Depends names no libopencv-* package"

root=$work/root
dpkg -x "$deb" "$root"
bin=$root/usr/bin
[ -x "$bin/pcl_live_cluster_keyframe" ] || fail "no usr/bin/pcl_live_cluster_keyframe in the package"

# Every program and library of the package finds what it loads, and the
# project's libraries from the unpacked folder (RUNPATH $ORIGIN/../lib).
sandbox=(env -i PATH=/usr/bin:/bin HOME="$work" LANG=C)
while IFS= read -r -d '' f; do
  head -c 4 "$f" | grep -q ELF || continue
  libs=$("${sandbox[@]}" ldd "$f")
  if grep -q 'not found' <<<"$libs"; then
    echo "$libs" >&2
    fail "$f misses a library"
  fi
  if grep 'libpcl_live_cluster' <<<"$libs" | grep -v "=> $root/" >&2; then
    fail "$f loads the project's libraries from outside $root"
  fi
done < <(find "$root" -type f \( -path '*/bin/*' -o -name '*.so*' \) -print0)

cd "$work"
"${sandbox[@]}" "$bin/pcl_live_cluster_keyframe" -h >"$work/help.txt" 2>&1 ||
  { cat "$work/help.txt"; fail "pcl_live_cluster_keyframe -h failed"; }
grep -q 'Syntax is' "$work/help.txt" || fail "pcl_live_cluster_keyframe -h printed no usage"
# One small real run: a generated keyframe, clustered.
"${sandbox[@]}" "$bin/pcl_live_cluster_synthetic" keyframe "$work/kf.pcd" >"$work/run.log" 2>&1 &&
  "${sandbox[@]}" "$bin/pcl_live_cluster_keyframe" "$work/kf.pcd" "$work/clusters.pcd" >>"$work/run.log" 2>&1 ||
  { cat "$work/run.log"; fail "the unpacked programs failed on a generated keyframe"; }
[ -s "$work/clusters.pcd" ] || fail "no clusters.pcd written"
grep -q '^FIELDS .*label' "$work/clusters.pcd" || fail "clusters.pcd has no label field"
echo "package_deb: ran pcl_live_cluster_keyframe from $root/usr/bin: -h and a generated keyframe"
