#!/usr/bin/env bash
# Sets up, builds and runs cellcal on Debian 12 (as root, or with sudo):
#   ./setup.sh demo   install what is missing, build, run the main job on the bundled paper cell
#   ./setup.sh test   install what is missing, build, run the test suite (CI runs exactly this)
#   ./setup.sh build  install what is missing and build
# Installing is idempotent: apt-get runs only when a package is missing.
set -euo pipefail
cd "$(dirname "$0")"

PACKAGES=(build-essential cmake ninja-build pkg-config clang-format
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

# Every source file as clang-format (.clang-format) writes it; compiler warnings are errors (CMakeLists.txt).
check_format() {
  local files
  files=$(find problems solver detect io tools tests -name '*.cc' -o -name '*.h' | sort)
  if ! clang-format --dry-run --Werror $files 2>/tmp/cellcal-format.$$; then
    head -20 /tmp/cellcal-format.$$ >&2
    rm -f /tmp/cellcal-format.$$
    echo "setup: source files differ from clang-format's layout (run: clang-format -i \$(find problems solver detect io tools tests -name '*.cc' -o -name '*.h'))" >&2
    exit 1
  fi
  rm -f /tmp/cellcal-format.$$
}

build() {
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build build -j"$(nproc)"
}

demo() {
  local out=build/demo
  mkdir -p "$out"
  echo
  echo "== 1. simulating the paper cell (Schmidt & Wang 2013): two global cameras, an arm camera on the robot,"
  echo "      a box with six ArUco markers placed 0.5 mm / 0.3 deg off their CAD offsets, 30 robot snapshots"
  build/tools/cellcal simulate --scenario=paper_cell --seed=1 --out="$out/paper_cell"
  echo
  echo "== 2. joint bundle adjustment from no initial guess (every corner and every robot pose in one problem)"
  build/tools/cellcal solve --dataset="$out/paper_cell" --out="$out/paper_cell_result.yaml" --quiet
  echo
  echo "== 3. the result against the simulated truth"
  build/tools/cellcal compare --truth="$out/paper_cell/truth.yaml" --result="$out/paper_cell_result.yaml"
  echo
  echo "The dataset is in $out/paper_cell (docs/format.md explains every file), the result in"
  echo "$out/paper_cell_result.yaml: every estimated frame, reprojection RMS per camera, target and snapshot,"
  echo "the correction applied to each robot pose, and any observation dropped as an outlier."
}

case "${1:-}" in
  demo) install_missing; build; demo ;;
  test) install_missing; check_format; build; ctest --test-dir build --output-on-failure -j"$(nproc)" -LE slow ;;
  build) install_missing; build ;;
  *) echo "usage: ./setup.sh demo|test|build" >&2; exit 2 ;;
esac
