# bench_scheduler: wake-up jitter of the scheduler's 400 Hz base tick on the POSIX clock.
add_executable(bench_scheduler bench_scheduler.cpp)
target_link_libraries(bench_scheduler PRIVATE cella_core cella_port_linux)
