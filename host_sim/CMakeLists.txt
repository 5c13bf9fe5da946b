# host_sim: worlds, simulated sensors and vehicles, baselines, benchmarks, reports.
# Host only; may use the heap and host libraries. One folder per area, each with its own
# CMakeLists.txt. Benchmark executables are named bench_<what> and take `--json OUT`
# (host_sim/run-bench runs every build/host/bin/bench_* and merges their JSON objects).
file(GLOB areas LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS areas)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
