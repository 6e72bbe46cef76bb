#!/usr/bin/env bash
# Sets up, builds and runs cellcal on Debian 12 (as root, or with sudo):
#   ./setup.sh demo   install what is missing, build, run the main job on the bundled paper cell
#   ./setup.sh test   install what is missing, build, run the test suite (CI runs exactly this)
#   ./setup.sh build  install what is missing and build
# Installing is idempotent: apt-get runs only when a package is missing.
set -euo pipefail
cd "$(dirname "$0")"

PACKAGES=(build-essential cmake ninja-build pkg-config
  libeigen3-dev libceres-dev libsuitesparse-dev
  libopencv-dev libopencv-contrib-dev
  libgflags-dev libgoogle-glog-dev libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev nlohmann-json3-dev)

install_missing() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]})); then
    echo "setup: installing ${missing[*]}"
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}"
  fi
}

build() {
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build build -j"$(nproc)"
}

demo() {
  local out=build/demo/paper_cell
  echo
  echo "== simulating the paper cell (Schmidt & Wang 2013): 2 global cameras, an arm camera, a box with 6 markers"
  build/tools/cellcal simulate --scenario=paper_cell --seed=1 --out="$out"
  echo
  echo "== validating it"
  build/tools/cellcal validate --dataset="$out"
  echo
  echo "== the bundled example datasets"
  for d in datasets/*/; do
    [ -f "$d/cell.yaml" ] && build/tools/cellcal validate --dataset="$d" | head -1 | sed "s|^|$d: |"
  done
  echo
  echo "The simulated dataset is in $out (cell.yaml, snapshots.csv, observations.csv, truth.yaml);"
  echo "docs/format.md explains every file. The joint bundle adjustment comes next (cellcal solve)."
}

case "${1:-}" in
  demo) install_missing; build; demo ;;
  test) install_missing; build; ctest --test-dir build --output-on-failure -j"$(nproc)" -LE slow ;;
  build) install_missing; build ;;
  *) echo "usage: ./setup.sh demo|test|build" >&2; exit 2 ;;
esac
