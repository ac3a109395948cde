#!/usr/bin/env bash
# One-time set-up on a fresh Debian 12 machine: system packages, the virtual environment at .venv/,
# the Python dependencies and the editable build of the C++ extension. Safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."

APT_PACKAGES=(
  build-essential python3-venv python3-dev clang-format
  libegl1 libegl-mesa0 libgl1-mesa-dri libosmesa6   # Mesa llvmpipe through EGL and OSMesa
  chromium                                           # the report is tested in a real browser
)

SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
missing=()
for pkg in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

[ -x .venv/bin/python ] || python3 -m venv .venv
PIP=".venv/bin/python -m pip"
$PIP install -q --upgrade pip
$PIP install -q -r requirements-dev.txt
# Build without isolation so that the build folder is reused; --no-deps since the requirements are installed
# above and pip would otherwise reinstall the PyOpenGL that pyrender pins.
$PIP install -q --no-build-isolation --no-deps -e .
# pyrender pins PyOpenGL 3.1.0, whose OSMesa platform is broken; 3.1.10 works with both EGL and OSMesa.
$PIP install -q "PyOpenGL==3.1.10"
# CGAL's meshes for the mesh stage, into the ignored .cache/ (apt-get download needs the package lists).
bash scripts/fetch_cgal_meshes.sh || { $SUDO apt-get update -q && bash scripts/fetch_cgal_meshes.sh; }
echo "set-up done: $(.venv/bin/python -c 'import cpu_renderer; print(cpu_renderer.__file__)')"
