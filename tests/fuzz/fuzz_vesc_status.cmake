include(${CMAKE_CURRENT_LIST_DIR}/drivers_instrumentation.cmake)
cella_add_fuzzer(vesc_status LIBS cella_drivers)
