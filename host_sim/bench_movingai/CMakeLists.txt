# cella-bench (run any Moving AI map + scenario with any planner) and bench_movingai (the
# Moving AI part of `make bench`: astar_oracle, online, paper_tables). The paper tables' car and
# drone runs go through the simulator (cella_sim), which is host code with exceptions on.
add_library(cella_bench_suite STATIC bench_suite.cpp paper_tables.cpp sim_hybrid_car.cpp)
target_include_directories(cella_bench_suite PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cella_bench_suite PUBLIC cella_baselines cella_sim)
target_compile_definitions(cella_bench_suite PUBLIC CELLA_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
  CELLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_source_files_properties(paper_tables.cpp sim_hybrid_car.cpp PROPERTIES COMPILE_OPTIONS
  "-fexceptions;-frtti;-Wno-conversion;-Wno-sign-conversion;-Wno-double-promotion")

add_executable(cella-bench cella_bench_main.cpp)
target_link_libraries(cella-bench PRIVATE cella_bench_suite)
add_executable(bench_movingai bench_movingai_main.cpp)
target_link_libraries(bench_movingai PRIVATE cella_bench_suite)
