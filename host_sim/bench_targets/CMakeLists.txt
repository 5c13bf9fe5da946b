# bench_targets: the Cortex-M4 firmware's flash, RAM, stack and per-step instruction budgets,
# measured on the real image (it builds build/cortex-m4's cella_firmware and runs it on QEMU).
add_executable(bench_targets bench_targets.cpp)
target_compile_definitions(bench_targets PRIVATE CELLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
