include(${CMAKE_CURRENT_LIST_DIR}/drivers_instrumentation.cmake)
cella_add_fuzzer(mavlink LIBS cella_drivers)
