# cella_firmware: the planner application for the MPS2 boards (main.cpp) and its scenario
# headers (include/cella/firmware: platform-free, also compiled for host and TX2 by
# tests/firmware through cella_firmware_scenario). Its tests are in tests/firmware.
include(${CMAKE_CURRENT_SOURCE_DIR}/scenario.cmake)
cella_add_mcu_image(cella_firmware SOURCES main.cpp LIBS cella_firmware_scenario cella_core cella_drivers)
target_compile_definitions(cella_firmware PRIVATE CELLA_FIRMWARE_TARGET="${CELLA_MCU}")
