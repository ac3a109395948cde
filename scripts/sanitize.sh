#!/usr/bin/env bash
# The sanitizer check: the C++ extensions (the renderer's core, the oracle's kernel) built with AddressSanitizer
# and UndefinedBehaviorSanitizer (any report aborts the run), and the whole test suite run against them. The
# instrumented modules go into a copy of the source tree, run by its own virtual environment .venv-asan (where the
# package is not installed, so nothing else can be imported in their place). Python is not instrumented, so the
# sanitizer runtimes are preloaded; leak checking is off (CPython and Mesa keep memory until exit by design).
set -euo pipefail
cd "$(dirname "$0")/.."
REPO=$(pwd)
VENV=$REPO/.venv-asan
[ -x "$VENV/bin/python" ] || python3 -m venv "$VENV"
"$VENV/bin/python" -m pip install -q --upgrade pip
"$VENV/bin/python" -m pip install -q -r requirements-dev.txt
"$VENV/bin/python" -m pip install -q "PyOpenGL==3.1.10"  # as scripts/setup.sh: pyrender pins 3.1.0
rm -rf build/asan-wheel
"$VENV/bin/python" -m pip wheel -q --no-build-isolation --no-deps -C cmake.define.CPU_RENDERER_SANITIZE=ON \
  -C cmake.build-type=RelWithDebInfo -C build-dir=build/asan -w build/asan-wheel .
tree=$(mktemp -d)
trap 'rm -rf "$tree"' EXIT
tar --exclude=./.venv --exclude=./.venv-asan --exclude=./build --exclude=./.cache --exclude=./.git -cf - . \
  | tar -xf - -C "$tree"
(cd "$tree" && "$VENV/bin/python" -m zipfile -e "$REPO"/build/asan-wheel/*.whl wheel)
cp "$tree"/wheel/cpu_renderer/_core*.so "$tree/cpu_renderer/"
cp "$tree"/wheel/reports/_oracle_kernel*.so "$tree/reports/"  # the judge's own C++ passes, sanitized too
rm -rf "$tree/wheel"
export CROSSCHECK_CGAL_MESHES="$REPO/.cache/cgal/meshes"
export PYTHONPATH="$tree"  # external candidate programs the tests start import the sanitized package too
export LD_PRELOAD="$(gcc -print-file-name=libasan.so) $(gcc -print-file-name=libubsan.so)"
# Reports go to files: a halted test process cannot hand pytest what it wrote to its captured stderr.
export ASAN_OPTIONS="detect_leaks=0:abort_on_error=1:halt_on_error=1:log_path=$tree/asan"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:log_path=$tree/ubsan"
cd "$tree"
"$VENV/bin/python" -c "import cpu_renderer._core as c; print('sanitized extension:', c.__file__)"
"$VENV/bin/python" -c "import reports._oracle_kernel as k; print('sanitized oracle kernel:', k.__file__)"
status=0
"$VENV/bin/python" -m pytest -q -p no:cacheprovider "$@" || status=$?
if ls "$tree"/asan.* "$tree"/ubsan.* >/dev/null 2>&1; then
  echo "sanitizer reports:" >&2
  cat "$tree"/asan.* "$tree"/ubsan.* 2>/dev/null | grep -v "^    #[0-9]* 0x[0-9a-f]* in _\?Py" | head -80 >&2
  status=1
fi
exit $status
