#!/usr/bin/env bash
# Installs the dependencies (scripts/install-deps.sh) and builds cubetrace into build/.
# Extra arguments go to the CMake configure step, e.g. scripts/build.sh -DCUBETRACE_WERROR=ON
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build build -j"$(nproc)"
