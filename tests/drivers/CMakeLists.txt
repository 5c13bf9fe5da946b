# Driver tests: protocol vectors (label protocol-vectors), parsers under garbage, the offboard
# link against a simulated autopilot, and independent peers (node-mavlink, can-utils).
if(CELLA_PLATFORM STREQUAL "cortex_m")
  cella_add_mcu_image(mcu_drivers SOURCES mcu_drivers_main.cpp LIBS cella_drivers cella_mcu_check)
  cella_add_mcu_test(mcu_drivers mcu_drivers)
  return()
endif()

cella_add_gtest(drivers_vectors_test
  SOURCES mavlink_vectors_test.cpp
  LIBS cella_drivers LABELS "drivers")
target_sources(drivers_vectors_test PRIVATE can_vectors_test.cpp)
# The whole vector suite as one ctest test under the label protocol-vectors (the discovered
# per-case tests cannot carry two labels: gtest_discover_tests splits list-valued properties).
add_test(NAME drivers_protocol_vectors COMMAND drivers_vectors_test)
set_tests_properties(drivers_protocol_vectors PROPERTIES LABELS "protocol-vectors")

cella_add_gtest(drivers_link_test
  SOURCES offboard_link_test.cpp ardupilot_link_test.cpp mission_client_test.cpp
  LIBS cella_drivers LABELS "drivers")
# The simulated autopilot's mission service (header only) is the client's peer.
target_include_directories(drivers_link_test PRIVATE ${PROJECT_SOURCE_DIR}/host_sim/sim/include)

cella_add_gtest(drivers_can_test
  SOURCES car_actuation_test.cpp dronecan_receiver_test.cpp can_node_test.cpp
  LIBS cella_drivers LABELS "drivers")
# The default software version in GetNodeInfo is checked against the project's version.
target_compile_definitions(drivers_can_test PRIVATE CELLA_VERSION_MAJOR=${PROJECT_VERSION_MAJOR}
  CELLA_VERSION_MINOR=${PROJECT_VERSION_MINOR})

cella_add_gtest(drivers_garbage_test
  SOURCES parser_garbage_test.cpp
  LIBS cella_drivers LABELS "drivers")

# Captures checked by independent peers (host only: Node.js and can-utils run natively).
if(NOT CMAKE_CROSSCOMPILING)
  set(_captures ${CMAKE_CURRENT_BINARY_DIR}/captures)
  file(MAKE_DIRECTORY ${_captures})
  add_executable(drivers_capture_writer capture_writer.cpp)
  target_link_libraries(drivers_capture_writer PRIVATE cella_test_support GTest::gtest_main cella_drivers)
  add_test(NAME drivers_capture_writer COMMAND drivers_capture_writer)
  set_tests_properties(drivers_capture_writer PROPERTIES ENVIRONMENT CELLA_CAPTURE_DIR=${_captures}
    FIXTURES_SETUP drivers_captures LABELS "drivers")

  find_program(CELLA_NODE node)
  find_program(CELLA_NPM npm)
  if(CELLA_NODE AND CELLA_NPM)
    set(_node_dir ${CMAKE_BINARY_DIR}/node-peers)
    add_test(NAME drivers_install_node_mavlink COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/peers/install-node-mavlink ${_node_dir})
    set_tests_properties(drivers_install_node_mavlink PROPERTIES FIXTURES_SETUP node_mavlink LABELS "drivers;peer"
      TIMEOUT 300 RESOURCE_LOCK npm)
    add_test(NAME drivers_tlog_read_by_node_mavlink
      COMMAND ${CELLA_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/peers/check_tlog.js ${_node_dir}
              ${_captures}/offboard.tlog ${_captures}/offboard.expected.json)
    set_tests_properties(drivers_tlog_read_by_node_mavlink PROPERTIES
      FIXTURES_REQUIRED "drivers_captures;node_mavlink" LABELS "drivers;peer")
  else()
    message(WARNING "node/npm not found: the node-mavlink peer test is not built (toolchain/install-deps installs them)")
  endif()

  find_program(CELLA_LOG2ASC log2asc)
  if(CELLA_LOG2ASC)
    add_test(NAME drivers_candump_read_by_log2asc
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/peers/check-candump ${_captures}/car.log ${_captures}/car.expected.txt)
    set_tests_properties(drivers_candump_read_by_log2asc PROPERTIES
      FIXTURES_REQUIRED drivers_captures LABELS "drivers;peer")
  else()
    message(WARNING "log2asc (can-utils) not found: the candump peer test is not built")
  endif()
endif()

cella_add_gtest(drivers_faulty_link_test
  SOURCES faulty_link_test.cpp
  LIBS cella_drivers cella_port_sim LABELS "drivers")
