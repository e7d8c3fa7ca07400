#!/usr/bin/env bash
# README command (a): install, build, and render the default built-in scene with the best
# method so far. Writes out/sphere-room-<method>.png and .json and prints a summary.
set -euo pipefail
cd "$(dirname "$0")/.."
# The demo needs the library and the tools, not the test suite (scripts/test.sh builds that).
scripts/build.sh -DCUBETRACE_BUILD_TESTS=OFF
build/cubetrace render --scene sphere-room --size 512x512 "$@"
