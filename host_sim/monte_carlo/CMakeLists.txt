# Monte Carlo over seeded random worlds (host only); bench_monte_carlo writes `monte_carlo`.
file(GLOB mc_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(cella_monte_carlo STATIC ${mc_sources})
target_include_directories(cella_monte_carlo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cella_monte_carlo PUBLIC cella_sim cella_baselines)
target_compile_options(cella_monte_carlo PRIVATE -Wall -Wextra -Werror -Wshadow)
add_executable(bench_monte_carlo bench_monte_carlo.cpp)
target_link_libraries(bench_monte_carlo PRIVATE cella_monte_carlo)
target_compile_options(bench_monte_carlo PRIVATE -Wall -Wextra -Werror -Wshadow)
# Host code: exceptions on again (as host_sim/sim/CMakeLists.txt; this folder is read first).
set_source_files_properties(${mc_sources} bench_monte_carlo.cpp PROPERTIES COMPILE_OPTIONS
  "-fexceptions;-frtti;-Wno-conversion;-Wno-sign-conversion;-Wno-double-promotion")
