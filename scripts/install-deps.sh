#!/usr/bin/env bash
# Installs everything cubetrace needs to build, test and run on Debian 12.
# Idempotent: packages already present are skipped; apt-get runs only when something is missing.
# Usage: scripts/install-deps.sh   (run as root, or with sudo available)
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libepoxy-dev libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri
  libglm-dev libembree-dev libtbb-dev
  libtinygltf-dev libtinyobjloader-dev libstb-dev
  libcli11-dev nlohmann-json3-dev libgtest-dev
  # the windowed context (viewer) and an X server to test it without a display
  libglfw3-dev libimgui-dev xvfb xauth
  # scripts/fuzz.sh: clang with libFuzzer and the sanitizer runtimes (GCC's ASan for
  # scripts/sanitize.sh comes with build-essential)
  clang libclang-rt-14-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  sudo=(sudo)
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -qq
"${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
