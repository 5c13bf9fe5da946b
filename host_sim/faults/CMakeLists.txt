# Fault injection (host only): runs of the closed loop with one fault each, checked at the
# wire; bench_faults writes the `faults` key of out/bench/results.json.
file(GLOB faults_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(cella_faults STATIC ${faults_sources})
target_include_directories(cella_faults PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cella_faults PUBLIC cella_sim)
target_compile_options(cella_faults PRIVATE -Wall -Wextra -Werror -Wshadow)

add_executable(bench_faults bench_faults.cpp)
target_link_libraries(bench_faults PRIVATE cella_faults)
# Host code: exceptions on again (as host_sim/sim/CMakeLists.txt; this folder is read first).
set_source_files_properties(${faults_sources} bench_faults.cpp PROPERTIES COMPILE_OPTIONS
  "-fexceptions;-frtti;-Wno-conversion;-Wno-sign-conversion;-Wno-double-promotion")
target_compile_options(bench_faults PRIVATE -Wall -Wextra -Werror -Wshadow)
