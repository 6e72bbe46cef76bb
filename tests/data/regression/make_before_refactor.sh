#!/usr/bin/env bash
# Runs every case of cases.txt with the cellcal binary given (the one built before the refactor) and stores its
# output here: NAME.yaml for solve and baseline (the result file), NAME.json for intrinsics (its --json output).
# Usage: tests/data/regression/make_before_refactor.sh build/tools/cellcal ../shared
set -euo pipefail
cellcal=$(realpath "$1"); shared=$(realpath "$2")
here=$(cd "$(dirname "$0")" && pwd); source_dir=$(cd "$here/../../.." && pwd)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
grep -v '^#' "$here/cases.txt" | while IFS='|' read -r name sim edit cmd; do
  name=$(echo $name); sim=$(echo $sim); edit=$(echo $edit); cmd=$(echo "$cmd" | sed 's/^ *//;s/ *$//')
  ds="$tmp/$name"
  if [ "$sim" != "-" ]; then "$cellcal" simulate $sim --out="$ds" >/dev/null; fi
  if [ "$edit" = "sigma" ]; then
    sed -i 's/^    pixel_noise_px: \(.*\)$/    pixel_noise_px: \1\n    intrinsics_sigma: {focal_px: 5, center_px: 5, distortion: [0.05, 0.05, 0.001, 0.001, 0.01]}/' "$ds/cell.yaml"
  fi
  cmd=${cmd//DATASET/$ds}; cmd=${cmd//SOURCE/$source_dir}; cmd=${cmd//SHARED/$shared}
  case "$cmd" in
    intrinsics*) cmd=${cmd//OUT/$tmp/$name.yml}; eval "\"$cellcal\" $cmd" > "$here/$name.json" ;;
    *) cmd=${cmd//OUT/$here/$name.yaml}; eval "\"$cellcal\" $cmd" >/dev/null ;;
  esac
done
# The two largest results keep their frames but not their propagated points (which are checked on the others).
for f in large_cell_s1 multi_object_s1; do
  python3 -c "import sys; p=sys.argv[1]; t=open(p).read(); i=t.find('\\npoints:'); open(p,'w').write(t if i < 0 else t[:i+1] + '# points: left out to keep this file small\\n')" "$here/$f.yaml"
done
