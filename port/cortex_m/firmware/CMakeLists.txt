# cella_firmware: the planner application for the MPS2 boards (main.cpp) and its scenario
# headers (include/cella/firmware: platform-free, also compiled for host and TX2 by
# tests/firmware through cella_firmware_scenario). Its tests are in tests/firmware.
include(${CMAKE_CURRENT_SOURCE_DIR}/scenario.cmake)
cella_add_mcu_image(cella_firmware SOURCES main.cpp LIBS cella_firmware_scenario cella_core cella_drivers)
target_compile_definitions(cella_firmware PRIVATE CELLA_FIRMWARE_TARGET="${CELLA_MCU}")
# A trace build prints one line per control period on UART1 (mode, nodes, map queries,
# SysTick counts of the planning step): configure with -DCELLA_FIRMWARE_TRACE=ON.
option(CELLA_FIRMWARE_TRACE "cella_firmware prints a per-step trace on UART1" OFF)
if(CELLA_FIRMWARE_TRACE)
  target_compile_definitions(cella_firmware PRIVATE CELLA_FIRMWARE_TRACE)
endif()
