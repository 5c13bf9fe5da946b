# cella_node (port/linux/node): its configuration file and UDP point feed on real sockets, and
# the daemon itself end to end against host_sim's simulated PX4 on a real pty pair.
if(NOT CELLA_PLATFORM STREQUAL "cortex_m")
  cella_add_gtest(node_io_test SOURCES node_config_test.cpp udp_point_source_test.cpp obstacle_distance_test.cpp
                  LIBS cella_node_io LABELS node)
  target_compile_definitions(node_io_test PRIVATE CELLA_NODE_EXAMPLE_CONF="${PROJECT_SOURCE_DIR}/port/linux/node/example.conf")

  # The command line: --help, bad configurations (message names the key, status 2), missing devices (3).
  add_test(NAME node_cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/node_cli_test.sh $<TARGET_FILE:cella_node>
                                    ${CMAKE_CURRENT_BINARY_DIR}/cli)
  if(CMAKE_CROSSCOMPILING_EMULATOR)
    set_tests_properties(node_cli PROPERTIES ENVIRONMENT "CELLA_EMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}")
  endif()
  set_tests_properties(node_cli PROPERTIES LABELS node)

  set(flight_args --scenario ${CMAKE_CURRENT_SOURCE_DIR}/pillar.yaml)
  if(TARGET cella_sim)
    # Host preset: the peer (simulated PX4 + multicopter + depth camera) and the native node.
    add_executable(node_flight_peer node_flight_peer.cpp flight_peer.cpp)
    target_link_libraries(node_flight_peer PRIVATE cella_sim cella_port_linux)
    cella_sim_sources(node_flight_peer.cpp flight_peer.cpp)
    foreach(run arrive_sigterm midflight_sigint)
      file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/${run})
    endforeach()
    add_test(NAME node_flight_arrive_sigterm
             COMMAND node_flight_peer --node $<TARGET_FILE:cella_node> ${flight_args}
                     --workdir ${CMAKE_CURRENT_BINARY_DIR}/arrive_sigterm --stop-when arrived --signal term)
    add_test(NAME node_flight_midflight_sigint
             COMMAND node_flight_peer --node $<TARGET_FILE:cella_node> ${flight_args}
                     --workdir ${CMAKE_CURRENT_BINARY_DIR}/midflight_sigint --stop-when moving --signal int)
    set_tests_properties(node_flight_arrive_sigterm node_flight_midflight_sigint
                         PROPERTIES LABELS node TIMEOUT 180 RUN_SERIAL ON)

    # In-process: the composition's loop under the allocation guard, and the UDP feed's
    # security rules seen at the map (the forked child is the vehicle side).
    cella_add_gtest(node_loop_test SOURCES node_loop_test.cpp flight_peer.cpp LIBS cella_node_io cella_sim cella_port_sim
                    LABELS node)
    cella_sim_sources(node_loop_test.cpp)
    target_compile_definitions(node_loop_test PRIVATE CELLA_NODE_SCENARIO="${CMAKE_CURRENT_SOURCE_DIR}/pillar.yaml"
                                                     CELLA_NODE_CAR_SCENARIO="${CMAKE_CURRENT_SOURCE_DIR}/car_box.yaml")

    # cella_node --check against host_sim's PX4, the ArduPilot-like peer and a silent VESC on
    # simulated links (a virtual clock: the 5 s windows take milliseconds).
    cella_add_gtest(bring_up_check_test SOURCES bring_up_check_test.cpp LIBS cella_node_io cella_sim cella_port_sim
                    LABELS node)
    cella_sim_sources(bring_up_check_test.cpp)

    # One stack: cella_node's loop flies shipped scenarios (wall, car_goal_30_43) through the
    # simulator's links and sends the vehicle the same stream as cella-sim's run of them.
    cella_add_gtest(node_path_test SOURCES node_path_test.cpp LIBS cella_node_io cella_sim LABELS node)
    cella_sim_sources(node_path_test.cpp)
    target_compile_definitions(node_path_test PRIVATE CELLA_SCENARIOS="${PROJECT_SOURCE_DIR}/host_sim/scenarios"
                                                     CELLA_NODE_CONFS="${CMAKE_CURRENT_SOURCE_DIR}")
  elseif(CMAKE_CROSSCOMPILING)
    # tx2 preset: the static aarch64 cella_node under qemu-aarch64 against the host preset's
    # peer (tests/run-suites builds and runs host before tx2). The pty pair and the UDP socket
    # connect the native peer and the emulated node exactly as they would two native processes.
    # 460800 baud: qemu-user's termios table stops there (tests/port); a pty ignores the rate.
    # SCHED_FIFO off: an emulated loop at real-time priority would starve the shared machine.
    set(CELLA_HOST_FLIGHT_PEER ${PROJECT_SOURCE_DIR}/build/host/bin/node_flight_peer CACHE FILEPATH
        "node_flight_peer from the host preset, for the tx2 end-to-end test")
    file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/qemu_arrive_sigterm)
    list(GET CMAKE_CROSSCOMPILING_EMULATOR 0 emu)
    set(emu_args)
    list(SUBLIST CMAKE_CROSSCOMPILING_EMULATOR 1 -1 emu_rest)
    foreach(arg IN LISTS emu_rest)
      list(APPEND emu_args --emulator-arg ${arg})
    endforeach()
    add_test(NAME node_flight_qemu_arrive_sigterm
             COMMAND sh -c "test -x \"$0\" || { echo \"$0 missing: build the host preset first\"; exit 77; }; exec \"$0\" \"$@\""
                     ${CELLA_HOST_FLIGHT_PEER} --node $<TARGET_FILE:cella_node> --emulator ${emu} ${emu_args}
                     ${flight_args} --fifo-priority 0 --baud 460800 --workdir ${CMAKE_CURRENT_BINARY_DIR}/qemu_arrive_sigterm
                     --stop-when arrived --signal term)
    set_tests_properties(node_flight_qemu_arrive_sigterm PROPERTIES LABELS node TIMEOUT 240 RUN_SERIAL ON
                         SKIP_RETURN_CODE 77)
  endif()
endif()
