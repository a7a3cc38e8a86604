#!/usr/bin/env bash
# Where the main pass's time goes (docs/shadow-maps.md): builds penumbra-view once per variant of
# the main pass with one feature compiled out (PENUMBRA_MEASURE_SKIP, shaders/CMakeLists.txt),
# then times every variant in alternating rounds (GPU timestamps, median of --frames per run) and
# prints each variant's median over the rounds, and its ratio to the full pass measured in the
# same rounds. The build directory is left configured with PENUMBRA_MEASURE_SKIP=0 and rebuilt.
#
#   scripts/measure-main-pass.sh [BUILD_DIR] [ROUNDS] [FRAMES]   (defaults build, 5, 9)
#   SCENES="default spotsoft" VIEW_ARGS="--technique box" scripts/measure-main-pass.sh ...
set -euo pipefail
build=${1:-build}
rounds=${2:-5}
frames=${3:-9}
scenes=${SCENES:-default spotsoft}
extra=${VIEW_ARGS:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# name:skip bits[:extra penumbra-view arguments]
variants=(
  "full:0"
  "no texture sample:1"
  "no alpha branch:2"
  "no planar mask fetch:4"
  "no light-map branch:8"
  "no derivative normal:16"
  "no cascade selection/blend:32"
  "no light-space matrix:64"
  "no normal offset:128"
  "no receiver-plane bias:256"
  "no filter lookups:512"
  "none of the above:1023"
  "with AOV outputs:0:--aov $work/aov.exr"
  "no shadows (--technique none):0:--technique none"
)

build_view() {  # $1: skip bits -> $work/view_$1
  [[ -x $work/view_$1 ]] && return
  cmake -DPENUMBRA_MEASURE_SKIP="$1" "$build" >/dev/null
  cmake --build "$build" --target penumbra-view >/dev/null
  cp "$build/bin/penumbra-view" "$work/view_$1"
}
for v in "${variants[@]}"; do IFS=: read -r _ bits _ <<<"$v"; build_view "$bits"; done
cmake -DPENUMBRA_MEASURE_SKIP=0 "$build" >/dev/null
cmake --build "$build" --target penumbra-view >/dev/null

for scene in $scenes; do
  : >"$work/times"
  for ((r = 0; r < rounds; ++r)); do
    for i in "${!variants[@]}"; do
      IFS=: read -r _ bits args <<<"${variants[$i]}"
      # shellcheck disable=SC2086
      ms=$("$work/view_$bits" "$scene" --width 1280 --height 720 --frames "$frames" --no-cache $extra $args |
           awk '$1 == "main" { print $2 }')
      echo "$r $i $ms" >>"$work/times"
    done
  done
  echo "scene $scene, 1280x720, $rounds rounds of $frames frames $extra"
  names=$(printf '%s\n' "${variants[@]}" | cut -d: -f1)
  # The ratio is taken within each round (the same minute of a shared machine), then the median.
  python3 - "$work/times" "$names" <<'PY'
import statistics, sys
rows = [line.split() for line in open(sys.argv[1])]
names = sys.argv[2].split("\n")
ms = {}
for r, i, t in rows: ms.setdefault(int(i), {})[int(r)] = float(t)
print("| variant | main ms | ratio to full |\n|---|---:|---:|")
for i, name in enumerate(names):
    ratio = statistics.median(ms[i][r] / ms[0][r] for r in ms[i])
    print(f"| {name} | {statistics.median(ms[i].values()):.2f} | {ratio:.2f} |")
PY
  echo
done
