# partrans: the two set-up commands are `make demo` and `make test`.
# Both install missing Debian packages first (scripts/install-deps.sh).
JOBS ?= $(shell nproc)
PRESET ?= release
BUILD_DIR := build

.PHONY: all deps configure build test demo bench clean

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake --preset $(PRESET) > /dev/null

build: configure
	@cmake --build --preset $(PRESET) -j $(JOBS)

test: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

demo: build
	@bash examples/01_swirl_2d/run.sh

bench: build
	@mkdir -p $(BUILD_DIR)/bench
	@$(BUILD_DIR)/bin/partrans_bench --benchmark_out=$(BUILD_DIR)/bench/results.json --benchmark_out_format=json

clean:
	rm -rf build build-dev build-asan
