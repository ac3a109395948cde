# The two commands of the README: `make report` (the cross-check, writing reports/out/) and `make test`.
# Both run scripts/setup.sh first, which installs what is missing (apt packages, .venv, the editable build).
PY := .venv/bin/python
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
PLATFORM ?= egl

.PHONY: setup build report test test-egl test-osmesa bench stubs lint fuzz sanitize clean
FUZZ_SECONDS ?= 60

setup:
	bash scripts/setup.sh

# Rebuild the C++ extension after a change (incremental, in build/).
build:
	$(PY) -m pip install -q --no-build-isolation --no-deps -e .

report: setup
	$(PY) -m crosscheck run --jobs $(JOBS) --platform $(PLATFORM) --junit reports/out/junit.xml

test: setup
	$(MAKE) --no-print-directory lint test-egl test-osmesa
	$(MAKE) --no-print-directory fuzz FUZZ_SECONDS=15
	$(MAKE) --no-print-directory sanitize SANITIZE_TESTS="$(CORE_TESTS)"

# The tests that drive the C++ core (or the oracle's kernel) directly: what `make test` runs against the sanitized
# build (`make sanitize` alone runs the whole suite there).
CORE_TESTS := tests/test_image.py tests/test_mesh.py tests/test_lines.py tests/test_triangles.py \
	tests/test_interpolation.py tests/test_zbuffer.py tests/test_projection.py tests/test_shading.py \
	tests/test_halfspace.py tests/test_texture.py tests/test_programmable.py tests/test_extremes.py \
	tests/test_raster_properties.py tests/test_bad_input.py tests/test_hostile.py tests/test_knobs.py \
	tests/test_scene_geometry.py tests/test_threads.py tests/test_render_outputs.py tests/test_oracle_kernel.py

# The whole suite on EGL, then everything that draws with OpenGL again on OSMesa.
test-egl:
	CROSSCHECK_PLATFORM=egl $(PY) -m pytest -n $(JOBS)

test-osmesa:
	CROSSCHECK_PLATFORM=osmesa $(PY) -m pytest -n $(JOBS) -m gl

# pytest-benchmark timings of the core, then the trade page (every knob combination against GL): reports/out/trade.html.
bench: setup
	$(PY) -m pytest benchmarks --benchmark-only --benchmark-columns=min,median,max,rounds
	$(PY) -m crosscheck bench --platform $(PLATFORM) --out reports/out

stubs: build
	$(PY) -m nanobind.stubgen -q -m cpu_renderer._core -o cpu_renderer/_core.pyi
	$(PY) -m nanobind.stubgen -q -m reports._oracle_kernel -o reports/_oracle_kernel.pyi

# The whole suite against an ASan + UBSan build of the extension (scripts/sanitize.sh): part of `make test`.
sanitize: setup
	bash scripts/sanitize.sh -n $(JOBS) $(SANITIZE_TESTS)

# atheris on the OFF, PPM and PNG readers, the scene loader and scene -> render, each for FUZZ_SECONDS
# (see fuzz/README.md).
fuzz:
	FUZZ_SECONDS=$(FUZZ_SECONDS) PY=$(PY) bash fuzz/run.sh

lint:  # ruff, mypy strict, clang-format: part of `make test`
	$(PY) -m ruff check . && $(PY) -m ruff format --check . && $(PY) -m mypy
	clang-format --dry-run --Werror cpu_renderer/_core.cpp cpu_renderer/bindings/*.cpp cpu_renderer/bindings/*.hpp cpu_renderer/core/*.cpp cpu_renderer/core/*.hpp

clean:
	rm -rf build reports/out .pytest_cache
