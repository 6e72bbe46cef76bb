#!/usr/bin/env bash
# Runs every reader's libFuzzer harness for SECONDS each (default 30), seeded from the bundled datasets and
# from tests/fuzz/corpus/NAME/, whose files (hand-written seeds and every crash found before) are executed first
# as regression inputs. Usage: tests/fuzz/run.sh BUILD_DIR [SECONDS]. A crash, a sanitizer report, an
# exception other than the readers' InputError, a timeout (10 s per input) or more than 2 GB fails the run;
# the input is left in BUILD_DIR/fuzz-artifacts/ to be added to the corpus once fixed.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=$1 seconds=${2:-30}
out="$build/fuzz-artifacts"
mkdir -p "$out"
seeds=$(mktemp -d)
trap 'rm -rf "$seeds"' EXIT

seed() {  # seed NAME FILE...: the bundled files as seeds, observations and snapshots cut to 40 lines
  mkdir -p "$seeds/$1"
  local name=$1 f
  shift
  for f in "$@"; do head -40 "$f" >"$seeds/$name/$(echo "$f" | tr / _)"; done
}
seed cell_yaml datasets/*/cell.yaml
seed snapshots_csv datasets/*/snapshots.csv
seed observations_csv datasets/*/observations.csv
seed frame_file datasets/*/truth.yaml tests/data/regression/*_s1.yaml

# One harness per core at a time (each is single-threaded): the run takes SECONDS x harnesses / cores.
fuzz() {  # fuzz NAME: 0 when clean
  local name=$1 corpus=() log="$out/$1.log"
  mkdir -p "$seeds/$name" "$seeds/work_$name"
  [ -d "tests/fuzz/corpus/$name" ] && corpus=("tests/fuzz/corpus/$name")
  if "$build/tests/fuzz/fuzz_$name" -max_total_time="$seconds" -seed="${CELLCAL_FUZZ_SEED:-1}" -timeout=10 \
    -rss_limit_mb=2048 -max_len=16384 \
    -print_final_stats=1 -artifact_prefix="$out/$name-" "$seeds/work_$name" "$seeds/$name" \
    "${corpus[@]}" >"$log" 2>&1; then
    echo "fuzz $name: clean, $(grep -ao 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$') executions in ${seconds} s"
  else
    echo "fuzz $name: FAILED (log $log, input in $out/$name-*)" >&2
    grep -aE "ERROR|SUMMARY|terminate|what\(\)" "$log" | head -5 >&2 || true
    return 1
  fi
}

status=0
pids=()
for name in cell_yaml snapshots_csv observations_csv pose_file intrinsics_file frame_file image_manifest; do
  fuzz "$name" &
  pids+=($!)
  if ((${#pids[@]} >= $(nproc))); then
    wait "${pids[0]}" || status=1
    pids=("${pids[@]:1}")
  fi
done
for pid in "${pids[@]}"; do wait "$pid" || status=1; done
exit $status
