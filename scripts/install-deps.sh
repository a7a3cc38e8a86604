#!/usr/bin/env bash
# Installs Penumbra's build and test dependencies from Debian 12 packages.
# Idempotent: when every package is already installed it only runs dpkg-query and exits.
set -euo pipefail

PACKAGES=(
  cmake ninja-build g++ pkg-config
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers vulkan-tools
  glslang-tools spirv-tools spirv-cross
  libglm-dev libmeshoptimizer-dev
  libtinygltf-dev libstb-dev nlohmann-json3-dev
  libopenexr-dev openexr
  libgtest-dev libgmock-dev libbenchmark-dev
  libglfw3-dev libx11-dev libxrandr-dev xvfb xauth libembree-dev
  clang-14 libclang-rt-14-dev llvm-14
  librenderdoc-dev renderdoccmd python3-renderdoc
  python3-matplotlib
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
