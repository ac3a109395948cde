#!/usr/bin/env bash
# CGAL's classic meshes (elephant, cow, camel, armadillo, ChineseDragon, ...) from Debian's libcgal-demo package,
# unpacked into the ignored cache .cache/cgal/meshes/ without installing the package or its dependencies.
# Scenes name them as `cgal = "elephant"`. Third-party data: never committed. Safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."
DEST=.cache/cgal/meshes
[ -f "$DEST/armadillo.off" ] && exit 0
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
(cd "$work" && apt-get download -q libcgal-demo 2>&1 | grep -v "^W: Download is performed unsandboxed" || true)
deb=$(ls "$work"/libcgal-demo_*.deb 2>/dev/null | head -1)
if [ -z "$deb" ]; then
  echo "could not download libcgal-demo (apt-get download libcgal-demo); the CGAL mesh scenes need it" >&2
  exit 1
fi
dpkg -x "$deb" "$work/x"
mkdir -p "$DEST"
tar -xzf "$work/x/usr/share/doc/libcgal-dev/data.tar.gz" -C "$work" --wildcards 'data/meshes/*.off'
mv "$work"/data/meshes/*.off "$DEST"/
echo "CGAL meshes: $(ls "$DEST" | wc -l) OFF files in $DEST"
