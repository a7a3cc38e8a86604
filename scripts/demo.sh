#!/usr/bin/env bash
# Installs what is missing, builds Release, renders the built-in default scene headless into
# out/default.png (with its render graph as out/default.dot).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)" --target penumbra-view
mkdir -p out
build/bin/penumbra-view default --out out/default.png --graph-dot out/default.dot --width 1280 --height 720 "$@"
echo "wrote out/default.png"
