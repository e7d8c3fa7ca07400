#!/usr/bin/env bash
# Builds the library, the tools and the whole test suite with AddressSanitizer +
# UndefinedBehaviorSanitizer (CMake preset "asan", in build-asan/) and runs every test under it,
# the GL ones included (Mesa llvmpipe; LeakSanitizer suppressions for Mesa in
# tests/sanitizers/lsan.supp). Extra arguments go to ctest, e.g. scripts/sanitize.sh -L cpu
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset asan >/dev/null
# The preset's environment (ASAN_OPTIONS, LSAN_OPTIONS, UBSAN_OPTIONS) also reaches the build,
# where gtest_discover_tests runs the instrumented test programs.
cmake --build --preset asan -j"$(nproc)"
ctest --preset asan -j"$(nproc)" --repeat after-timeout:2 "$@"  # as scripts/test.sh
