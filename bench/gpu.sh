#!/usr/bin/env bash
# The bench on a machine with an NVIDIA GPU, no network, no package archive and no X server:
# runs a bundle made beforehand on a Debian machine (bench/bundle.sh) through EGL's device
# platform, at 1920x1080 with 1024^2 probes, and prints a short table last.
#
#   gpu.sh [OUT_DIR] [more bench flags]     OUT_DIR default: gpu-bench-<UTC time>
#
# Environment (defaults in brackets): SIZE [1920x1080], PROBE_SIZES [1024], REPEAT [5],
# SCENES [every built-in scene], METHODS [every method], CUBETRACE_EGL_PLATFORM [device],
# CUBETRACE_BUNDLE [the folder this script is in if it holds bin/cubetrace, else ./bundle
# beside it]. Dry run on a machine without a GPU: CUBETRACE_EGL_PLATFORM=surfaceless SIZE=32x32
# PROBE_SIZES=16 REPEAT=1 bench/gpu.sh /tmp/gpu-dry
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
die() { echo "gpu.sh: $*" >&2; exit 3; }

bundle=${CUBETRACE_BUNDLE:-}
if [[ -z $bundle ]]; then
    for candidate in "$here" "$here/bundle"; do
        if [[ -x $candidate/bin/cubetrace ]]; then bundle=$candidate; break; fi
    done
fi
[[ -n $bundle && -x $bundle/bin/cubetrace ]] ||
    die "no bundle found (looked in $here and $here/bundle): run bench/bundle.sh on the build machine and copy bench/bundle here"
bin=$bundle/bin/cubetrace

export LD_LIBRARY_PATH="$bundle/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
# Machines with a bare driver install may lack libglvnd's dispatch libraries: use the copies.
if ! ldconfig -p 2>/dev/null | grep -q 'libEGL\.so\.1 '; then
    [[ -d $bundle/lib/glvnd ]] && LD_LIBRARY_PATH="$bundle/lib/glvnd:$LD_LIBRARY_PATH"
    echo "gpu.sh: no libEGL.so.1 on this machine; using the bundle's libglvnd dispatch" >&2
fi
# glvnd finds the NVIDIA EGL driver through a vendor file; some images keep it off the default path.
if [[ -z ${__EGL_VENDOR_LIBRARY_FILENAMES:-} ]] && ! compgen -G '/usr/share/glvnd/egl_vendor.d/*nvidia*' >/dev/null &&
    ! compgen -G '/etc/glvnd/egl_vendor.d/*nvidia*' >/dev/null; then
    for f in /usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json /usr/lib/x86_64-linux-gnu/nvidia/10_nvidia.json; do
        if [[ -f $f ]]; then export __EGL_VENDOR_LIBRARY_FILENAMES=$f; break; fi
    done
fi
export CUBETRACE_EGL_PLATFORM=${CUBETRACE_EGL_PLATFORM:-device}

if missing=$(ldd "$bin" 2>&1 | grep 'not found'); then
    die "libraries missing on this machine (make the bundle again, or install them):"$'\n'"$missing"
fi

out=${1:-gpu-bench-$(date -u +%Y%m%dT%H%M%SZ)}
[[ $# -gt 0 ]] && shift
mkdir -p "$out"
card=unknown
if command -v nvidia-smi >/dev/null; then
    card=$(nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader 2>/dev/null | head -1) || card=unknown
fi

args=(bench --size "${SIZE:-1920x1080}" --probe-sizes "${PROBE_SIZES:-1024}" --repeat "${REPEAT:-5}" --out "$out")
[[ -n ${SCENES:-} ]] && args+=(--scenes "$SCENES")
[[ -n ${METHODS:-} ]] && args+=(--methods "$METHODS")
echo "gpu.sh: $bin ${args[*]} $*" >&2
echo "gpu.sh: GPU: $card; EGL platform: $CUBETRACE_EGL_PLATFORM" >&2
start=$(date +%s)
set +e
"$bin" "${args[@]}" "$@" 2>&1 | tee "$out/gpu.log"
code=${PIPESTATUS[0]}
set -e
[[ $code -eq 0 ]] || die "the bench failed (exit $code); see $out/gpu.log"

renderer=$(sed -n 's/^  "gl_renderer": "\(.*\)",$/\1/p' "$out/results.json" | head -1)
echo
echo "== cubetrace bench: ${SIZE:-1920x1080}, probes ${PROBE_SIZES:-1024}², $(( $(date +%s) - start )) s =="
echo "GPU:         $card"
echo "GL renderer: $renderer"
case $renderer in
    *llvmpipe*|*softpipe*|*swrast*) echo "WARNING: software GL, not the GPU (CUBETRACE_EGL_PLATFORM=$CUBETRACE_EGL_PLATFORM)";;
esac
cat "$out/summary.txt"
echo "full results: $out/results.md, $out/results.csv, $out/report.html"
