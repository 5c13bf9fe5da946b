# cella_firmware_scenario: the firmware's built-in scenario (world, range fan, wall flight,
# MAVLink setpoint stream) as a header-only library, for every platform (the Cortex-M image,
# and tests/firmware on host and TX2). Its headers compile on their own under the firmware
# rules on every preset.
if(NOT TARGET cella_firmware_scenario)
  add_library(cella_firmware_scenario INTERFACE)
  target_include_directories(cella_firmware_scenario INTERFACE ${CMAKE_CURRENT_LIST_DIR}/include)
  target_link_libraries(cella_firmware_scenario INTERFACE cella_core cella_drivers)
  cella_header_check(cella_firmware_scenario ${CMAKE_CURRENT_LIST_DIR}/include)
endif()
