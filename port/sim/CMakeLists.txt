# port/sim: a virtual clock, an in-memory CAN bus and byte pipes with fault injection. No heap,
# no OS: it builds on every platform (host, tx2, Cortex-M), so tests and the simulator can run
# drivers and the scheduler deterministically anywhere.
cella_layer_library(cella_port_sim ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cella_port_sim PUBLIC cella_port)
cella_header_check(cella_port_sim ${CMAKE_CURRENT_SOURCE_DIR}/include)
