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
	$(MAKE) --no-print-directory fuzz FUZZ_SECONDS=30
	$(MAKE) --no-print-directory sanitize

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

# The whole suite against an ASan + UBSan build of the extension (scripts/sanitize.sh): part of `make test`.
sanitize: setup
	bash scripts/sanitize.sh -n $(JOBS)

# atheris on the OFF parser, the PPM reader and the scene loader, each for FUZZ_SECONDS (see fuzz/README.md).
fuzz:
	FUZZ_SECONDS=$(FUZZ_SECONDS) PY=$(PY) bash fuzz/run.sh

lint:  # ruff, mypy strict, clang-format: part of `make test`
	$(PY) -m ruff check . && $(PY) -m ruff format --check . && $(PY) -m mypy
	clang-format --dry-run --Werror cpu_renderer/_core.cpp cpu_renderer/bindings/*.cpp cpu_renderer/bindings/*.hpp cpu_renderer/core/*.cpp cpu_renderer/core/*.hpp

clean:
	rm -rf build reports/out .pytest_cache
