# cella: thin wrapper over the CMake presets, in the PX4 style (`make px4_sitl`).
#   make demo   fly the shipped scenarios in the simulator and write out/demo/report.md
#   make test   every suite: host, host-asan, tx2 (qemu-aarch64), cortex-m4/m7 (QEMU)
#   make bench  benchmarks into out/bench/results.json
#   make host | host-asan | tx2 | cortex-m4 | cortex-m7   build one target
# Every target first runs toolchain/install-deps (quiet when all is installed).
SHELL := /bin/bash
PRESETS := host host-asan tx2 cortex-m4 cortex-m7

.PHONY: all deps demo test bench format tidy clean $(PRESETS)

all: host

deps:
	@toolchain/install-deps

$(PRESETS): deps
	@cmake --preset $@ >/dev/null
	@cmake --build --preset $@

test: deps
	@tests/run-suites $(SUITES)

demo: host
	@host_sim/run-demo

bench: host
	@host_sim/run-bench

format:
	@clang-format -i $$(git ls-files '*.cpp' '*.hpp' '*.h' '*.c')

tidy: host
	@clang-tidy -p build/host --quiet $$(git ls-files 'core/*.cpp')

clean:
	rm -rf build out
