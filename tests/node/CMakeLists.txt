# cella_node's configuration file and UDP point feed (port/linux/node), on real sockets.
if(NOT CELLA_PLATFORM STREQUAL "cortex_m")
  cella_add_gtest(node_io_test SOURCES node_config_test.cpp udp_point_source_test.cpp LIBS cella_node_io LABELS node)
  target_compile_definitions(node_io_test PRIVATE CELLA_NODE_EXAMPLE_CONF="${PROJECT_SOURCE_DIR}/port/linux/node/example.conf")
endif()
