#!/usr/bin/env bash
# README command (a): install, build, and render the default built-in scene with the best
# method so far. Writes out/sphere-room-<method>.png and .json and prints a summary.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
build/cubetrace render --scene sphere-room --size 512x512 "$@"
