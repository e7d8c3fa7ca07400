#!/usr/bin/env bash
# Installs a built tree into a temporary prefix and uses it as a user would (docs/install.md):
# the files land where they should, a separate CMake project finds the package with
# find_package(cubetrace 0.2 CONFIG REQUIRED) and its program renders a frame, the same program
# builds from the pkg-config file alone, examples/embed builds against it and matches `cubetrace
# render`, the installed tools run, and `cpack -G DEB` makes a Debian package with the right
# name, version and dependencies. ctest runs it (label install).
# Usage: scripts/check-install.sh [BUILD_DIR]   (default: build)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="$(cd "${1:-$root/build}" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
prefix="$work/prefix"
fail() { echo "check-install: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$prefix" > "$work/install.log" || { cat "$work/install.log"; fail "cmake --install failed"; }
for f in lib/libcubetrace.a include/cubetrace/renderer.h include/cubetrace/scene.h bin/cubetrace \
         lib/cmake/cubetrace/cubetraceConfig.cmake lib/cmake/cubetrace/cubetraceConfigVersion.cmake \
         lib/cmake/cubetrace/cubetraceTargets.cmake lib/pkgconfig/cubetrace.pc; do
  [[ -f "$prefix/$f" ]] || fail "not installed: $f"
done
# Public headers are the API: none may reach into the source tree's private headers or GL.
if grep -rnE '#include +[<"](gl/|passes/|methods/|reference/|scene/|util/|epoxy/|GL/|EGL/)' "$prefix/include"; then
  fail "an installed header includes a private or GL header"
fi
"$prefix/bin/cubetrace" --version > /dev/null || fail "the installed cubetrace does not run"

# CMake: a project of its own, the package found through CMAKE_PREFIX_PATH.
cmake -S "$root/tests/install/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release \
  > "$work/consumer.log" 2>&1 || { cat "$work/consumer.log"; fail "find_package(cubetrace 0.2) failed"; }
cmake --build "$work/consumer" > "$work/consumer-build.log" 2>&1 || { cat "$work/consumer-build.log"; fail "the consumer does not build"; }
"$work/consumer/consumer" "$work/cmake.png" || fail "the CMake-built consumer failed"
[[ -s "$work/cmake.png" ]] || fail "the consumer wrote no image"
# A version the package must refuse: 0.x promises compatibility only within a minor version.
mkdir -p "$work/old"
cat > "$work/old/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.25)
project(old LANGUAGES CXX)
find_package(cubetrace 0.1 CONFIG QUIET)
if(cubetrace_FOUND)
  message(FATAL_ERROR "cubetrace ${cubetrace_VERSION} claimed to be compatible with 0.1")
endif()
CMAKE
cmake -S "$work/old" -B "$work/old/build" -DCMAKE_PREFIX_PATH="$prefix" > "$work/old.log" 2>&1 || { cat "$work/old.log"; fail "the version check"; }

# examples/embed: a host with its own renderer and G-buffer, built against the package, run
# headless; its mirror pixels against `cubetrace render` of the same scene and view (the
# example's README says why 99 % within 2/255 and not all).
cmake -S "$root/examples/embed" -B "$work/embed" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release \
  > "$work/embed.log" 2>&1 || { cat "$work/embed.log"; fail "examples/embed does not configure"; }
cmake --build "$work/embed" > "$work/embed-build.log" 2>&1 || { cat "$work/embed-build.log"; fail "examples/embed does not build"; }
"$prefix/bin/cubetrace" render --scene torus --size 256x192 --probe-size 256 --out "$work/torus-render.png" > "$work/render.log" 2>&1 ||
  { cat "$work/render.log"; fail "the installed cubetrace render failed"; }
"$work/embed/embed" --scene torus --size 256x192 --probe-size 256 --frames 2 --screenshot "$work/torus-embed.png" \
  --compare-to "$work/torus-render.png" || fail "examples/embed's mirror pixels differ from cubetrace render's"

# pkg-config: the same program from the .pc file alone.
export PKG_CONFIG_PATH="$prefix/lib/pkgconfig"
[[ "$(pkg-config --modversion cubetrace)" == "0.2.0" ]] || fail "pkg-config version: $(pkg-config --modversion cubetrace)"
# shellcheck disable=SC2046
c++ -O1 "$root/tests/install/consumer/main.cpp" -o "$work/consumer-pc" $(pkg-config --cflags --libs cubetrace) \
  || fail "the consumer does not build from pkg-config"
"$work/consumer-pc" "$work/pc.png" || fail "the pkg-config-built consumer failed"

# The Debian package.
if command -v cpack > /dev/null && command -v dpkg-deb > /dev/null; then
  (cd "$work" && cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work/deb" > "$work/cpack.log" 2>&1) ||
    { cat "$work/cpack.log"; fail "cpack -G DEB failed"; }
  deb="$(ls "$work"/deb/cubetrace_0.2.0_*.deb 2>/dev/null | head -1)"
  [[ -n "$deb" ]] || fail "cpack made no cubetrace_0.2.0_*.deb"
  info="$(dpkg-deb --field "$deb" Package Version Depends)"
  grep -q '^Package: cubetrace$' <<< "$info" || fail "deb package name: $info"
  grep -q '^Version: 0.2.0$' <<< "$info" || fail "deb version: $info"
  for dep in libembree-dev libepoxy-dev libglm-dev libc6; do
    grep -q "$dep" <<< "$info" || fail "deb does not depend on $dep: $info"
  done
  contents="$(dpkg-deb --contents "$deb")"
  for f in 'libcubetrace\.a' 'cmake/cubetrace/cubetraceConfig\.cmake' 'pkgconfig/cubetrace\.pc' 'bin/cubetrace' \
           'include/cubetrace/renderer\.h'; do
    grep -qE "\./usr/.*$f\$" <<< "$contents" || fail "the deb lacks $f"
  done
fi
echo "check-install: installed, found by CMake and pkg-config, rendered, embedded (examples/embed), packaged (0.2.0)"
