# bench_plan_step: per-step time and node counts of the navigators (Cell A* fast/avoid 3-D, car 2-D)
# on VoxelRing maps filled by a simulated range sensor. `make bench` runs it.
add_executable(bench_plan_step bench_plan_step.cpp)
target_link_libraries(bench_plan_step PRIVATE cella_core)
