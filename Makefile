# Thin wrapper around the CMake presets (CMakePresets.json). Quick start:
#   make demo     # installs the Debian packages if needed, builds (release) and runs the demo
#   make test     # the whole test suite: release build + ctest, then ASan/UBSan build + ctest
# Other targets: deps, build, build-<preset>, test-<preset> (preset: release, debug, asan),
# build-fuzz, fuzz (each reader fuzzer for a bounded number of executions; part of `make test`),
# fuzz-long (>= 10^6 executions each), bench, bench-large, bench-huge (huge-mesh: only its mesh), bench-isotropic, clean. Every target stops at the first
# failing command with a non-zero status.
SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
.NOTPARALLEL:
.DEFAULT_GOAL := build

PRESETS := release debug asan

# The demo the README's quick start runs (written by the CLI's owner; change it here).
DEMO_CMD ?= ./build/release/apps/dd_opt demo
# `make bench`: the DOT paper's scenes x methods (docs in README.md), from the shared data set.
DATA_DIR ?= ../shared/data
BENCH_SCENES ?= $(DATA_DIR)/dot-scenes/bunny5K_LTSS_DOT.txt \
                $(DATA_DIR)/dot-scenes/tb3_LTSS_TSS/horse7K_LTSS_DOT.txt \
                $(DATA_DIR)/dot-scenes/tb2_monkey_mat_dt/monkey18K_TSS_DOT.txt
BENCH_ARGS ?= --frames 40 --repeats 3 --methods dot,pn,lbfgs-pd,lbfgs-h
BENCH_CMD ?= ./build/release/apps/dd_opt bench $(BENCH_SCENES) --data-dir $(DATA_DIR) --out bench_out $(BENCH_ARGS)
# `make bench-large`: the 310K-tet armadillo stretch (bench/README.md), 10 frames, medians of 3.
BENCH_LARGE_CMD ?= ./build/release/apps/dd_opt bench bench/scenes/armadillo310K_stretch_DOT.txt --data-dir $(DATA_DIR) \
                   --out bench_large_out --frames 10 --repeats 3 --methods dot,pn,lbfgs-pd,lbfgs-h

# `make bench-huge`: a million-tet armadillo generated here (bench/README.md): TetGen meshes the
# boundary of the shared 310K-tet armadillo with a volume bound, into $(HUGE_DIR)/tet; the same
# stretch, 10 frames, the four methods.
HUGE_DIR ?= build/bench-huge
HUGE_MAX_VOLUME ?= 1.3e-7
HUGE_MESH := $(HUGE_DIR)/tet/armadillo_tetgen1M.1.ele
BENCH_HUGE_ARGS ?= --frames 10 --repeats 3 --methods dot,pn,lbfgs-pd,lbfgs-h
BENCH_HUGE_CMD ?= ./build/release/apps/dd_opt bench bench/scenes/generated/armadillo1M_stretch_DOT.txt --data-dir $(HUGE_DIR) \
                  --out bench_huge_out $(BENCH_HUGE_ARGS)

# `make bench-isotropic`: ns/element of the isotropic energies (problems/isotropic/bench_isotropic.cpp):
# elements, repetitions.
BENCH_ISOTROPIC_ARGS ?= 50000 7

# `make fuzz` / `make fuzz-long`: the libFuzzer targets of fuzz/ (preset `fuzz`, clang-14), run by
# fuzz/run.sh: executions per fuzzer, wall-clock cap per fuzzer (s, 0 = none), largest input (bytes).
FUZZ_RUNS ?= 20000
FUZZ_TIME ?= 60
FUZZ_LONG_RUNS ?= 1000000
FUZZ_LONG_TIME ?= 0
FUZZ_ARGS ?=

.PHONY: deps build demo test bench bench-large bench-huge huge-mesh bench-isotropic clean build-fuzz fuzz fuzz-long $(addprefix build-,$(PRESETS)) $(addprefix test-,$(PRESETS))

deps:
	bash scripts/install-deps.sh

$(addprefix build-,$(PRESETS)): build-%: deps
	cmake --preset $*
	cmake --build --preset $*

$(addprefix test-,$(PRESETS)): test-%: build-%
	ctest --preset $*

build: build-release

demo: build-release
	@if [ -x "$(firstword $(DEMO_CMD))" ]; then \
	  echo "+ $(DEMO_CMD)"; $(DEMO_CMD); \
	else \
	  echo "make demo: $(firstword $(DEMO_CMD)) was not built (the dd_opt command-line tool in apps/ is not there yet); set DEMO_CMD in the Makefile." >&2; \
	  exit 1; \
	fi

test: test-release test-asan fuzz

build-fuzz: deps
	cmake --preset fuzz
	cmake --build --preset fuzz

fuzz: build-fuzz
	bash fuzz/run.sh --runs $(FUZZ_RUNS) --time $(FUZZ_TIME) $(FUZZ_ARGS)

fuzz-long: build-fuzz
	bash fuzz/run.sh --runs $(FUZZ_LONG_RUNS) --time $(FUZZ_LONG_TIME) --keep $(FUZZ_ARGS)

bench: build-release
	$(BENCH_CMD)

bench-large: build-release
	$(BENCH_LARGE_CMD)

$(HUGE_MESH):
	bash scripts/install-deps.sh --bench
	mkdir -p $(HUGE_DIR)/tet
	python3 bench/msh_boundary_to_off.py $(DATA_DIR)/tet/armadillo_tetgen310K.msh $(HUGE_DIR)/tet/armadillo_tetgen1M.off
	tetgen -pYq1.4a$(HUGE_MAX_VOLUME) -Q $(HUGE_DIR)/tet/armadillo_tetgen1M.off

huge-mesh: $(HUGE_MESH)

bench-huge: build-release $(HUGE_MESH)
	$(BENCH_HUGE_CMD)

bench-isotropic: build-release
	cmake --build --preset release --target bench_isotropic
	./build/release/problems/isotropic/bench_isotropic $(BENCH_ISOTROPIC_ARGS)

clean:
	rm -rf $(addprefix build/,$(PRESETS) fuzz)
