#!/usr/bin/env bash
# Installs the built Python module (build/python/proprio) into an interpreter's own
# site-packages, such as a virtual environment's, without any network:
#   bash scripts/install-python.sh [PYTHON] [BUILD_DIR]
# PYTHON defaults to the virtual environment's python when one is active, else python3; BUILD_DIR
# to build/. The module must have been built for PYTHON's version (cmake -DPROPRIO_PYTHON=PYTHON):
# a module of another version is refused, as is an interpreter without NumPy (a virtual
# environment made with --system-site-packages sees Debian's python3-numpy).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
py=${1:-${VIRTUAL_ENV:+$VIRTUAL_ENV/bin/python}}
py=${py:-python3}
build=${2:-$root/build}
src="$build/python/proprio"
if [ ! -f "$src/__init__.py" ] || ! ls "$src"/_core*.so >/dev/null 2>&1; then
  echo "install-python: $src holds no built module: build first (bash scripts/build.sh)" >&2
  exit 1
fi
if ! command -v "$py" >/dev/null 2>&1; then
  echo "install-python: no interpreter '$py'" >&2
  exit 1
fi
built=$(sed -n 's/^_BUILT_VERSION = "\(.*\)"$/\1/p' "$src/__init__.py")
have=$("$py" -c 'import sys; print("%d.%d" % sys.version_info[:2])')
if [ "$built" != "$have" ]; then
  echo "install-python: $src was built for Python $built, $py is Python $have:" \
    "configure with -DPROPRIO_PYTHON=$py and build again" >&2
  exit 1
fi
if ! "$py" -c 'import numpy' >/dev/null 2>&1; then
  echo "install-python: $py cannot import NumPy (Debian: apt-get install python3-numpy; a" \
    "virtual environment needs --system-site-packages to see it)" >&2
  exit 1
fi
dest=$("$py" -c 'import sysconfig; print(sysconfig.get_path("platlib"))')
mkdir -p "$dest"
# Into a fresh folder first, then renamed over the old one: an interrupted copy leaves the
# installed module as it was.
tmp=$(mktemp -d "$dest/.proprio.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
cp "$src/__init__.py" "$src"/_core*.so "$tmp/"
rm -rf "$dest/proprio.old"
[ -d "$dest/proprio" ] && mv "$dest/proprio" "$dest/proprio.old"
mv "$tmp" "$dest/proprio"
rm -rf "$dest/proprio.old"
trap - EXIT
echo "install-python: proprio installed into $dest/proprio for $py" >&2
