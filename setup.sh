#!/usr/bin/env bash
# Quick start, step 1: installs the Debian 12 packages that are missing,
# configures and builds pcl_live_cluster in ./build, then runs the demo on a
# scene the project generates itself (no network, no ../shared needed).
#   ./setup.sh            everything
#   ./setup.sh --no-demo  install and build only
set -euo pipefail
cd "$(dirname "$0")"

packages=(cmake g++ make pkg-config libpcl-dev libopencv-dev libopencv-contrib-dev libgtest-dev libbenchmark-dev
          libopenblas-serial-dev zlib1g-dev mcl xvfb xauth pcl-tools time
          clang libclang-rt-14-dev # clang: the ASan/UBSan + libFuzzer tree of run_tests.sh
          dpkg-dev # dpkg-shlibdeps: the Depends of the .deb (cpack -G DEB)
          libcombblas-dev libopenmpi-dev openmpi-bin) # optional pcl_live_cluster_mcl_mpi: MCL on CombBLAS under MPI
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo=sudo
  echo "== installing: ${missing[*]}"
  $sudo apt-get update
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y --no-install-recommends "${missing[@]}"
fi

echo "== configuring and building (build/, -j2)"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2

[ "${1:-}" = "--no-demo" ] && exit 0
bash data/demo.sh build
