#!/usr/bin/env bash
# Packs the cubetrace tool for a machine with an NVIDIA GPU but no network and no package
# archive, where bench/gpu.sh runs it: the binary, and every shared library it links that such a
# machine cannot be expected to have, copied beside it.
#
#   bench/bundle.sh [BUILD_DIR] [OUT_DIR]      defaults: build/ and bench/bundle/
#
# Left out on purpose, so that the target's own are used: the C library family (it must match
# the target's dynamic loader) and the GL/EGL stack (libGL, libEGL, libOpenGL, libGLX,
# libGLdispatch, libnvidia-*, libcuda): the NVIDIA driver must be the target's. libglvnd's
# vendor-neutral dispatch libraries (libEGL.so.1, libOpenGL.so.0, ...) are copied aside into
# lib/glvnd/, which gpu.sh puts on the path only when the target has no libglvnd of its own.
# Mesa is never bundled: on the target, EGL must reach the NVIDIA driver.
#
# The target needs a glibc at least as new as the one this machine built against; the
# MANIFEST written into the bundle says which version that is.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(dirname "$here")
build=${1:-$root/build}
out=${2:-$here/bundle}
bin=$build/cubetrace

die() { echo "bundle.sh: $*" >&2; exit 3; }
[[ -x $bin ]] || die "$bin not found: build first (scripts/build.sh, or cmake --build <dir>) or name the build folder"
command -v ldd >/dev/null || die "ldd not found (Debian package libc-bin)"

rm -rf "$out"
mkdir -p "$out/bin" "$out/lib/glvnd"
cp "$bin" "$out/bin/cubetrace"
cp "$here/gpu.sh" "$out/gpu.sh"
# The bundle is a build product: keep it out of git wherever it is made.
printf '*\n' >"$out/.gitignore"

system='^(ld-linux[^ ]*|libc|libm|libmvec|libdl|libpthread|librt|libresolv|libutil|libanl|libnsl)\.so'
driver='^(libGL|libEGL|libGLX|libGLES[^ ]*|libOpenGL|libGLdispatch|libnvidia[^ ]*|libcuda|libEGL_[^ ]*|libGLX_[^ ]*|libgbm|libdrm[^ ]*)\.so'
glvnd='^(libEGL|libOpenGL|libGLdispatch|libGL|libGLX)\.so'
bundled=() left=()
while read -r name path; do
    [[ -n $path && -f $path ]] || continue
    if [[ $name =~ $system ]]; then
        left+=("$name")
    elif [[ $name =~ $driver ]]; then
        left+=("$name")
        [[ $name =~ $glvnd ]] && cp -L "$path" "$out/lib/glvnd/$name"
    else
        cp -L "$path" "$out/lib/$name"
        bundled+=("$name")
    fi
done < <(ldd "$bin" | awk '$2 == "=>" && $3 ~ /^\// { print $1, $3 }')

# libepoxy opens libEGL.so.1 and libOpenGL.so.0 (or libGL.so.1) at run time instead of linking
# them; their glvnd dispatch goes into the fallback folder too.
for name in libEGL.so.1 libOpenGL.so.0 libGL.so.1 libGLX.so.0 libGLdispatch.so.0; do
    [[ -e $out/lib/glvnd/$name ]] && continue
    path=$(ldconfig -p 2>/dev/null | awk -v n="$name" '$1 == n { print $NF; exit }')
    [[ -n $path && -f $path ]] && cp -L "$path" "$out/lib/glvnd/$name"
done

# The newest glibc symbol version any bundled file needs: the target's glibc must be at least that.
glibc=$( (objdump -T "$out/bin/cubetrace" "$out"/lib/*.so* 2>/dev/null || true) | grep -o 'GLIBC_[0-9][0-9.]*' | sort -uV | tail -1)
{
    echo "cubetrace bundle"
    echo "made:        $(date -u +%Y-%m-%dT%H:%M:%SZ) on $(. /etc/os-release 2>/dev/null && echo "$PRETTY_NAME") ($(uname -m))"
    echo "source:      $(git -C "$root" describe --always --dirty 2>/dev/null || echo unknown)"
    echo "version:     $("$out/bin/cubetrace" --version 2>/dev/null || echo unknown)"
    echo "needs glibc: ${glibc#GLIBC_} or newer (target: ldd --version)"
    echo "bundled:     ${bundled[*]}"
    echo "target's:    ${left[*]}"
    echo "glvnd/:      $(ls "$out/lib/glvnd" | tr '\n' ' ')(used only where the target has no libglvnd)"
} >"$out/MANIFEST"

cat "$out/MANIFEST"
echo "bundle.sh: $(du -sh "$out" | cut -f1) in $out"
echo "  copy it to the GPU machine (e.g. tar -C $(dirname "$out") -czf cubetrace-bundle.tar.gz $(basename "$out")),"
echo "  then run: $(basename "$out")/gpu.sh [OUT_DIR]"
