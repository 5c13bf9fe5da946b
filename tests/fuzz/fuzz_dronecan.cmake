include(${CMAKE_CURRENT_LIST_DIR}/drivers_instrumentation.cmake)
cella_add_fuzzer(dronecan LIBS cella_drivers)
