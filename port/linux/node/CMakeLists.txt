# cella_node: the TX2 daemon. cella_node_io holds everything but main() (configuration, UDP
# point feed, priority, the task composition), so tests link it in-process.
# Linux only; allowed to allocate at start-up (not core, not the MCU port).
add_library(cella_node_io STATIC node_config.cpp udp_point_source.cpp realtime.cpp obstacle_distance.cpp
                                 node_loop.cpp node_devices.cpp bring_up_check.cpp)
target_include_directories(cella_node_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cella_node_io PUBLIC cella_drivers cella_core cella_port_linux)
target_compile_options(cella_node_io PRIVATE -Wall -Wextra -Werror -Wconversion -Wsign-conversion -Wshadow)

# The fuzz preset instruments the libraries for libFuzzer (only fuzzers link the runtime), so
# it builds cella_node_io for fuzz_node_config but not the daemon.
if(NOT CELLA_FUZZ)
  add_executable(cella_node main.cpp)
  target_link_libraries(cella_node PRIVATE cella_node_io)
  target_compile_options(cella_node PRIVATE -Wall -Wextra -Werror -Wconversion -Wsign-conversion -Wshadow)
endif()
