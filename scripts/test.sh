#!/usr/bin/env bash
# README command (b): install, build with warnings as errors, and run the whole test suite
# (CPU tests and GL tests on the headless EGL context; Mesa llvmpipe where there is no GPU).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh -DCUBETRACE_WERROR=ON -DCUBETRACE_BUILD_TESTS=ON
# A test that times out (tests/CMakeLists.txt: an llvmpipe deadlock seen on Debian 12) gets one
# more run; a test that fails does not.
ctest --test-dir build --output-on-failure -j"$(nproc)" --repeat after-timeout:2
# Robustness (README): each fuzzer for about a minute, then the whole suite, GL tests included,
# under ASan + UBSan (on 2 cores: about 5 minutes to build, 2 to run; the fuzzers about 3).
scripts/fuzz.sh
scripts/sanitize.sh
