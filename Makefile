# cella: thin wrapper over the CMake presets, in the PX4 style (`make px4_sitl`).
#   make demo   fly the shipped scenarios in the simulator and write out/demo/report.md
#   make test   every suite: host, host-asan, tx2 (qemu-aarch64), cortex-m4/m7 (QEMU)
#   make bench  benchmarks into out/bench/results.json
#   make fuzz   long libFuzzer runs (FUZZ_SECONDS each)
#   make host | host-asan | tx2 | cortex-m4 | cortex-m7   build one target
# Every target first runs toolchain/install-deps (quiet when all is installed).
SHELL := /bin/bash
PRESETS := host host-asan tx2 cortex-m4 cortex-m7 fuzz
FUZZ_SECONDS ?= 600

.PHONY: all deps demo test bench fuzz format tidy clean $(PRESETS)

all: host

deps:
	@toolchain/install-deps

# `fuzz` has its own rule below (build, then run long).
$(filter-out fuzz,$(PRESETS)): deps
	@cmake --preset $@ >/dev/null
	@cmake --build --preset $@

test: deps
	@tests/run-suites $(SUITES)

demo: host
	@host_sim/run-demo

bench: host
	@host_sim/run-bench

# Long fuzzing runs: every fuzzer for FUZZ_SECONDS (default 600 s) each.
fuzz: deps
	@cmake --preset fuzz -DCELLA_FUZZ_SECONDS=$(FUZZ_SECONDS) >/dev/null
	@cmake --build --preset fuzz
	@ctest --preset fuzz --timeout $$(( $(FUZZ_SECONDS) + 120 ))
	@cmake --preset fuzz -DCELLA_FUZZ_SECONDS=10 >/dev/null

format:
	@clang-format -i $$(git ls-files '*.cpp' '*.hpp' '*.h' '*.c')

tidy: host
	@clang-tidy -p build/host --quiet $$(git ls-files 'core/*.cpp')

clean:
	rm -rf build out
