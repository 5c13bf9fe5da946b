# cella_node: the TX2 daemon's host-side pieces (configuration, UDP point feed, priority).
# Linux only; allowed to allocate at start-up (not core, not the MCU port).
add_library(cella_node_io STATIC node_config.cpp udp_point_source.cpp realtime.cpp)
target_include_directories(cella_node_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cella_node_io PUBLIC cella_drivers)
target_compile_options(cella_node_io PRIVATE -Wall -Wextra -Werror -Wconversion -Wsign-conversion -Wshadow)
