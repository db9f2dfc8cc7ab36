# partrans: the two set-up commands are `make demo` and `make test`.
# Both install missing Debian packages first (scripts/install-deps.sh).
JOBS ?= $(shell nproc)
# CMakePresets.json: release (build/), dev (build-dev/, warnings are errors), asan (build-asan/,
# address and undefined-behaviour sanitizers). `make test PRESET=asan` runs every test there.
PRESET ?= release
BUILD_DIR := $(if $(filter release,$(PRESET)),build,build-$(PRESET))

.PHONY: all deps configure build test demo bench format-check clean

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake --preset $(PRESET) > /dev/null

build: configure
	@cmake --build --preset $(PRESET) -j $(JOBS)

test: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

# The jet in crossflow against OpenFOAM, coarse: the recommended settings (projection) and three other methods
# (docs/jet-in-crossflow.md).
demo: build
	@bash examples/04_jet_in_crossflow/run.sh --methods "projection plain rsf relax"

# Benchmarks and their peers (SciPy, PySPH): build/bench/results.json and the tables of
# docs/performance.md (bench/run_bench.py; about 10 minutes on 2 cores, best on an idle machine).
bench: build
	@/usr/bin/python3 bench/run_bench.py --build-dir $(BUILD_DIR)

# clang-format --dry-run --Werror (style: .clang-format) on the files listed in
# .clang-format-files, those already in that style; FORMAT_FILES="a.cpp b.hpp" checks others
# (docs/contributing.md). Reformats nothing.
FORMAT_FILES ?= $(shell grep -v '^\#' .clang-format-files)
format-check:
	@clang-format --dry-run --Werror $(FORMAT_FILES) && echo "format-check: $(words $(FORMAT_FILES)) files in the style of .clang-format"

clean:
	rm -rf build build-dev build-asan
