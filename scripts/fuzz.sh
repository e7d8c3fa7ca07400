#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, clang, preset "fuzz" in build-fuzz/) and runs each for
# FUZZ_SECONDS (default 60), all at once: first the regression inputs of tests/data/regress/,
# then fuzzing from seeds the project's tests write (tests/testsupport/fuzz_seed.h). Fails on any
# crash, sanitizer report, leak, hang (10 s per input) or allocation over 2 GiB, and says where
# the reproducer is and what to do with it.
# Usage: scripts/fuzz.sh [gltf|obj|cli_args|script ...]   (default: all four)
# The seeds come from the normal build's CPU tests, in CUBETRACE_BUILD_DIR (default build/).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh

seconds=${FUZZ_SECONDS:-60}
targets=("$@")
[[ ${#targets[@]} -gt 0 ]] || targets=(gltf obj cli_args script)
jobs=$(nproc)

cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j"$jobs"

run=build-fuzz/run
rm -rf "$run/seeds" "$run/artifacts" "$run/logs"
mkdir -p "$run/seeds" "$run/artifacts" "$run/logs"

# Seeds: the scene files the loader and robustness tests write, from the normal build's tests.
build_dir=${CUBETRACE_BUILD_DIR:-build}
if [[ -f $build_dir/CMakeCache.txt ]]; then
  cmake --build "$build_dir" --target cubetrace_tests -j"$jobs" >/dev/null
else
  scripts/build.sh -DCUBETRACE_BUILD_TESTS=ON >/dev/null
fi
CUBETRACE_FUZZ_SEED_DIR="$PWD/$run/seeds" "$build_dir"/tests/cubetrace_tests \
  --gtest_filter='GltfLoaderTest.*:ObjLoaderTest.*:Hostile*' >"$run/logs/seed-tests.log" 2>&1 ||
  { echo "fuzz: the tests that write the seeds failed, see $run/logs/seed-tests.log" >&2; exit 1; }

max_len() { case $1 in cli_args) echo 4096 ;; *) echo 16384 ;; esac; }

fuzz_one() {
  local t=$1 bin=build-fuzz/fuzz/fuzz_$1
  local regress=tests/data/regress/$t corpus=$run/corpus/$t
  mkdir -p "$corpus" "$run/seeds/$t"
  local flags=(-timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048 -max_len="$(max_len "$t")"
               -artifact_prefix="$run/artifacts/$t-" -print_final_stats=1)
  [[ -f fuzz/$t.dict ]] && flags+=(-dict="fuzz/$t.dict")
  # Replay every regression input once (a failure names the file), then fuzz.
  local inputs=()
  for f in "$regress"/*; do [[ -f $f && $(basename "$f") != README.md ]] && inputs+=("$f"); done
  if [[ ${#inputs[@]} -gt 0 ]]; then
    "$bin" "${flags[@]}" "${inputs[@]}" >"$run/logs/$t-regress.log" 2>&1 || return 1
  fi
  local dirs=("$corpus" "$run/seeds/$t")
  [[ -d fuzz/seeds/$t ]] && dirs+=("fuzz/seeds/$t")
  "$bin" "${flags[@]}" -max_total_time="$seconds" "${dirs[@]}" >"$run/logs/$t.log" 2>&1
}

start=$SECONDS
declare -A pids
for t in "${targets[@]}"; do
  fuzz_one "$t" &
  pids[$t]=$!
done
failed=()
for t in "${targets[@]}"; do
  if wait "${pids[$t]}"; then
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$run/logs/$t.log" | grep -o '[0-9]*$' || echo '?')
    cov=$(grep -o 'cov: [0-9]*' "$run/logs/$t.log" | tail -1 || true)
    echo "fuzz: $t: ok, $runs inputs, ${cov:-cov: ?} edges, corpus $(ls "$run/corpus/$t" | wc -l)"
  else
    failed+=("$t")
    # No fuzzing log: the replay of the regression inputs failed first.
    log=$run/logs/$t.log
    [[ -f $log ]] || log=$run/logs/$t-regress.log
    echo "fuzz: $t FAILED; the end of $log:" >&2
    tail -n 40 "$log" >&2 || true
  fi
done
echo "fuzz: ${#targets[@]} target(s), $((SECONDS - start)) s"
if [[ ${#failed[@]} -gt 0 ]]; then
  echo "fuzz: reproducers are in $run/artifacts/:" >&2
  ls -l "$run/artifacts/" >&2 || true
  echo "fuzz: replay one with build-fuzz/fuzz/fuzz_<target> <file>; after the fix, copy it into" \
       "tests/data/regress/<target>/ named after what it broke (robustness_test.cpp runs it)." >&2
  exit 1
fi
