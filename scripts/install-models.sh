#!/usr/bin/env bash
# Installs the real models of `cubetrace bench --scenes real` (docs/bench.md, "Real models"):
# downloads the Debian packages that ship them with apt-get and unpacks each, without its
# dependencies and without running its scripts, into DIR/<package>/, keeping of the package's
# file tree only the model's folder (its .mtl and textures) and the package's copyright file.
# Idempotent: a package already unpacked at the archive's version is skipped.
#
#   scripts/install-models.sh [DIR]     DIR default: $CUBETRACE_MODELS, else /usr/local/share/cubetrace-models
#
# The bench looks in $CUBETRACE_MODELS, then /usr/local/share/cubetrace-models, then in / (the
# same packages installed with apt-get install). Nothing here is vendored into the repository.
set -euo pipefail

dir=${1:-${CUBETRACE_MODELS:-/usr/local/share/cubetrace-models}}
# package, then the file of it the bench loads (keep in step with apps/cli/real_scenes.cpp)
models=(
  "assimp-testmodels usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb"
  "gltron usr/share/games/gltron/data/lightcycle-high.obj"
  "embree-tools usr/share/doc/embree3/models/cornell_box.obj"
)

die() { echo "install-models: $*" >&2; exit 1; }
command -v apt-get >/dev/null && command -v dpkg-deb >/dev/null || die "needs apt-get and dpkg-deb (Debian 12)"
mkdir -p "$dir" 2>/dev/null && [[ -w $dir ]] || die "cannot write to $dir (run as root, or give a DIR you own)"

candidate() { apt-cache policy "$1" 2>/dev/null | awk '/Candidate:/ {print $2}'; }
updated=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# apt-get download as root hands the transfer to the _apt user, who must be able to write here.
[[ $(id -u) -eq 0 ]] && id _apt >/dev/null 2>&1 && chown _apt "$tmp"

for entry in "${models[@]}"; do
  read -r pkg file <<<"$entry"
  stamp=$dir/$pkg/.cubetrace-version
  version=$(candidate "$pkg")
  if [[ ( -z $version || $version == "(none)" ) && $updated -eq 0 && $(id -u) -eq 0 ]]; then
    apt-get update -qq
    updated=1
    version=$(candidate "$pkg")
  fi
  [[ -n $version && $version != "(none)" ]] || die "$pkg: not in the package lists (run apt-get update as root first)"
  if [[ -f $stamp && $(cat "$stamp") == "$version" && -f $dir/$pkg/$file ]]; then
    echo "install-models: $pkg $version present"
    continue
  fi
  echo "install-models: $pkg $version: downloading"
  (cd "$tmp" && apt-get download -qq "$pkg=$version") || die "$pkg: apt-get download failed"
  deb=$(ls "$tmp"/"${pkg}"_*.deb)
  rm -rf "$tmp/tree" "$dir/$pkg.new"
  dpkg-deb -x "$deb" "$tmp/tree"
  [[ -f $tmp/tree/$file ]] || die "$pkg $version: has no $file"
  for keep in "$(dirname "$file")" "usr/share/doc/$pkg/copyright"; do
    mkdir -p "$dir/$pkg.new/$(dirname "$keep")"
    cp -a "$tmp/tree/$keep" "$dir/$pkg.new/$keep"
  done
  rm -rf "$tmp/tree" "$dir/$pkg"
  mv "$dir/$pkg.new" "$dir/$pkg"
  echo "$version" >"$stamp"
  rm -f "$deb"
  echo "install-models: $pkg $version: unpacked into $dir/$pkg"
done
echo "install-models: ${#models[@]} packages in $dir"
