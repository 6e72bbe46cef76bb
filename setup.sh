#!/usr/bin/env bash
# Sets up, builds and runs cellcal on Debian 12 (as root, or with sudo):
#   ./setup.sh demo   install what building and running need, build the engine, run the main job on the
#                     bundled paper cell (no test tool: no clang, Chromium or GoogleTest)
#   ./setup.sh test   install what is missing, build, run the test suite, then the sanitizer builds: the suite
#                     under AddressSanitizer + UndefinedBehaviorSanitizer with the readers' fuzzers, the
#                     threaded paths under ThreadSanitizer (CI runs exactly this)
#   ./setup.sh build  install what is missing and build
#   ./setup.sh sanitize  every default test under AddressSanitizer + UndefinedBehaviorSanitizer, the fuzzers,
#                     ThreadSanitizer (docs/testing.md)
# Installing is idempotent: apt-get runs only when a package is missing.
set -euo pipefail
cd "$(dirname "$0")"

# What building and running cellcal needs (the demo installs only these) ...
RUN_PACKAGES=(build-essential cmake ninja-build pkg-config ccache
  libeigen3-dev libceres-dev libsuitesparse-dev
  libopencv-dev libopencv-contrib-dev
  libgflags-dev libgoogle-glog-dev
  libyaml-cpp-dev nlohmann-json3-dev
  libjemalloc-dev  # the binary's allocator, with transparent huge pages (tools/allocator.cc)
  libjs-three libjs-chart.js)  # inlined into the HTML report
# ... and what the tests need besides: GoogleTest, Google Benchmark, clang with its sanitizer runtimes and
# clang-format, urdfdom and check_urdf to read the URDF export, Chromium to open the report, PyYAML to read the Kalibr export
# as Kalibr reads it.
TEST_PACKAGES=(libgtest-dev libgmock-dev libbenchmark-dev clang libclang-rt-14-dev clang-format
  liburdfdom-dev liburdfdom-tools libkdl-parser-dev liborocos-kdl-dev chromium python3-yaml)

install_missing() {  # install_missing PACKAGE...
  local missing=()
  for p in "$@"; do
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

# Compiles go through ccache: a second clone on the same machine (CI's fresh checkout) reuses what the first
# compiled. Paths are taken relative to the checkout and the build directory is not hashed, so clones at
# different places share the cache; a file whose command line names the checkout (the tests' paths to the
# binary and the data) compiles again.
export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
launcher() { command -v ccache >/dev/null && echo "-DCMAKE_CXX_COMPILER_LAUNCHER=ccache" || true; }

build() {  # build [cmake flags...]
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release $(launcher) "$@" >/dev/null
  cmake --build build -j"$(nproc)"
}

# Everything, tests included (a build directory the demo configured without them is switched back).
build_all() { build -DCELLCAL_BUILD_TESTS=ON -DCELLCAL_BUILD_BENCHMARKS=ON; }

# The sanitizer builds use clang (libFuzzer and the sanitizer runtimes come with it) with line tables, so that
# reports name the source line (-O2 where tests run long, -O1 where the build dominates); Ceres, OpenCV and the
# other libraries are Debian's, not instrumented.
sanitizer_build() {  # DIR SANITIZERS OPTIMIZATION [cmake flags...]
  local dir=$1 sanitizers=$2 opt=$3
  shift 3
  CXX=clang++ cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS="$opt -DNDEBUG -gline-tables-only" \
    -DCELLCAL_SANITIZE="$sanitizers" $(launcher) "$@" >/dev/null
}

# Test binaries under AddressSanitizer + UndefinedBehaviorSanitizer (any report fails): in CI those of the
# readers, the cell model, the residuals, the covariance and hostile input (about 3 minutes; the accuracy
# studies repeat the same code for minutes under the sanitizers); `./setup.sh sanitize` runs every default
# test. Then every reader's fuzz harness for CELLCAL_FUZZ_SECONDS (default 15) from its corpus.
ASAN_TESTS=(geometry_test camera_model_test targets_test residuals_test reprojection_cost_test intrinsics_io_test simulator_test
  dataset_io_test malformed_dataset_test covariance_test reliability_test kinematics_test kinematic_calibration_test)
ALL_TESTS=("${ASAN_TESTS[@]}" cli_test bundled_datasets_test solve_commands_test import_poses_test validation_test
  conventions_test detect_test detection_test intrinsics_test intrinsics_command_test intrinsics_through_solve_test
  rendered_boards_test coverage_test baseline_test regression_test guards_test solver_test montecarlo_test)
asan() {  # asan TEST...
  sanitizer_build build-asan address,undefined -O2 -DCELLCAL_FUZZ=ON
  local fuzzers=(fuzz_cell_yaml fuzz_snapshots_csv fuzz_observations_csv fuzz_pose_file fuzz_intrinsics_file
    fuzz_frame_file fuzz_image_manifest)
  cmake --build build-asan -j"$(nproc)" --target cellcal "${fuzzers[@]}" "$@"
  mkdir -p build-asan/logs
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  # Two binaries at a time; the reproducer of heavy pixel noise is an accuracy study, left to the full run.
  local filter='-Slow*:Slow/*'
  [ "$#" -eq "${#ALL_TESTS[@]}" ] || filter="$filter:*HeavyPixelNoise*:KinematicMonteCarlo.*"
  if ! printf '%s\n' "$@" | xargs -P"$(nproc)" -I{} sh -c \
    "build-asan/tests/{} --gtest_filter='$filter' --gtest_brief=1 >build-asan/logs/{}.log 2>&1 || { echo 'asan: {} FAILED' >&2; tail -40 build-asan/logs/{}.log >&2; exit 1; }"; then
    exit 1
  fi
  unset ASAN_OPTIONS UBSAN_OPTIONS
  echo "asan+ubsan: $# test binaries clean"
  tests/fuzz/run.sh build-asan "${CELLCAL_FUZZ_SECONDS:-15}"
}

# The threaded paths under ThreadSanitizer, through the binary as a user runs them: detection of rendered images
# on two threads, a solve with the solver's threads, Monte Carlo trials on two threads (any report fails).
tsan() {
  sanitizer_build build-tsan thread -O1 -DCELLCAL_BUILD_TESTS=OFF
  cmake --build build-tsan -j"$(nproc)" --target cellcal
  local c=build-tsan/tools/cellcal tmp
  tmp=$(mktemp -d)
  export TSAN_OPTIONS="halt_on_error=1 suppressions=$PWD/tests/tsan_suppressions.txt"
  $c simulate --scenario=eye_in_hand --seed=1 --snapshots=6 --out="$tmp/ds" >/dev/null
  $c render --dataset="$tmp/ds" >/dev/null
  $c detect --dataset="$tmp/ds" --threads=2 --quiet >/dev/null
  $c solve --dataset="$tmp/ds" --threads=2 --out="$tmp/r.yaml" --quiet >/dev/null
  $c montecarlo --scenario=eye_in_hand --snapshots=8 --trials=4 --threads=2 >/dev/null
  unset TSAN_OPTIONS
  rm -rf "$tmp"
  echo "tsan: detect, solve and montecarlo threads clean"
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
  # The demo needs no test tool: the engine alone, without the tests and the micro-benchmarks.
  demo) install_missing "${RUN_PACKAGES[@]}"; build -DCELLCAL_BUILD_TESTS=OFF -DCELLCAL_BUILD_BENCHMARKS=OFF; demo ;;
  test)
    # Each phase's wall time, so that CI's budget (25 minutes on 2 cores) can be kept.
    phase() { local t=$SECONDS; "$@"; echo "setup: $1 took $((SECONDS - t)) s"; }
    phase install_missing "${RUN_PACKAGES[@]}" "${TEST_PACKAGES[@]}"; phase check_format; phase build_all
    phase ctest --test-dir build --output-on-failure -j"$(nproc)" -LE slow
    phase asan "${ASAN_TESTS[@]}"; phase tsan ;;
  sanitize) install_missing "${RUN_PACKAGES[@]}" "${TEST_PACKAGES[@]}"; asan "${ALL_TESTS[@]}"; tsan ;;
  build) install_missing "${RUN_PACKAGES[@]}" "${TEST_PACKAGES[@]}"; build_all ;;
  *) echo "usage: ./setup.sh demo|test|build|sanitize" >&2; exit 2 ;;
esac
