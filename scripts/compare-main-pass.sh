#!/usr/bin/env bash
# The main pass of several penumbra-view builds side by side (docs/shadow-maps.md, "Where the main
# pass's time goes"): alternating rounds at 1280x720, GPU timestamps, the median of each build
# over the rounds and its ratio to the first build taken within each round, then the median.
#
#   scripts/compare-main-pass.sh "SCENE [VIEW ARGS]" ROUNDS FRAMES LABEL=PENUMBRA_VIEW...
#   e.g. scripts/compare-main-pass.sh "spotsoft" 7 9 before=/tmp/view.old after=build/bin/penumbra-view
set -euo pipefail
scene=$1 rounds=$2 frames=$3
shift 3
times=$(mktemp)
trap 'rm -f "$times"' EXIT
for ((r = 0; r < rounds; ++r)); do
  i=0
  for lv in "$@"; do
    # shellcheck disable=SC2086
    ms=$("${lv#*=}" $scene --width 1280 --height 720 --frames "$frames" --no-cache | awk '$1 == "main" { print $2 }')
    echo "$r $i $ms" >>"$times"
    i=$((i + 1))
  done
done
labels=$(printf '%s\n' "$@" | cut -d= -f1)
python3 - "$times" "$labels" "$scene" <<'PY'
import statistics, sys
ms = {}
for r, i, t in (line.split() for line in open(sys.argv[1])): ms.setdefault(int(i), {})[int(r)] = float(t)
for i, name in enumerate(sys.argv[2].split("\n")):
    ratio = statistics.median(ms[i][r] / ms[0][r] for r in ms[i])
    print(f"| {sys.argv[3]} | {name} | {statistics.median(ms[i].values()):.2f} | {ratio:.2f} |")
PY
