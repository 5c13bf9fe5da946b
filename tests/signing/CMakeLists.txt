# SHA-256 and MAVLink 2 message signing (drivers/include/cella/drivers/mavlink_signing.hpp), and
# OffboardLink on a signed link (tests/drivers' simulated PX4 behind a signing tap).
if(NOT CELLA_PLATFORM STREQUAL "cortex_m")
  cella_add_gtest(signing_test SOURCES signing_test.cpp offboard_signing_test.cpp LIBS cella_drivers
                  LABELS "drivers;security")
endif()

# The independent peer (host only): node-mavlink signs frames for the link and checks the
# link's own signed output. Shares tests/drivers' node-mavlink install (fixture node_mavlink).
find_program(CELLA_NODE node)
find_program(CELLA_NPM npm)
if(NOT CMAKE_CROSSCOMPILING AND CELLA_NODE AND CELLA_NPM)
  set(_node_dir ${CMAKE_BINARY_DIR}/node-peers)
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/peer)
  file(MAKE_DIRECTORY ${_dir})
  add_test(NAME signing_node_mavlink_signs
    COMMAND ${CELLA_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/node_signer.js ${_node_dir} gen ${_dir}/node_signed.bin)
  set_tests_properties(signing_node_mavlink_signs PROPERTIES FIXTURES_REQUIRED node_mavlink
    FIXTURES_SETUP node_signed LABELS "security;peer")
  add_test(NAME signing_link_reads_node_mavlink
    COMMAND signing_test --gtest_filter=SignedOffboardLinkPeer.*)
  set_tests_properties(signing_link_reads_node_mavlink PROPERTIES FIXTURES_REQUIRED node_signed
    FIXTURES_SETUP link_signed ENVIRONMENT
    "CELLA_NODE_SIGNED=${_dir}/node_signed.bin;CELLA_LINK_SIGNED_OUT=${_dir}/link_signed.bin"
    LABELS "security;peer")
  add_test(NAME signing_node_mavlink_verifies_link
    COMMAND ${CELLA_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/node_signer.js ${_node_dir} check ${_dir}/link_signed.bin)
  set_tests_properties(signing_node_mavlink_verifies_link PROPERTIES FIXTURES_REQUIRED link_signed
    LABELS "security;peer")
endif()
