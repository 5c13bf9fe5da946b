# cella-sim: the simulator's command line (Debian's CLI11).
find_package(CLI11 REQUIRED)
add_executable(cella-sim main.cpp)
target_link_libraries(cella-sim PRIVATE cella_sim CLI11::CLI11)
target_compile_definitions(cella-sim PRIVATE CELLA_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/host_sim/plot/plot_run.py")
target_compile_options(cella-sim PRIVATE -Wall -Wextra -Werror -Wshadow)
# Host code: exceptions on again (see host_sim/sim/CMakeLists.txt; this folder is read first).
set_source_files_properties(main.cpp PROPERTIES COMPILE_OPTIONS
  "-fexceptions;-frtti;-Wno-conversion;-Wno-sign-conversion;-Wno-double-promotion")
