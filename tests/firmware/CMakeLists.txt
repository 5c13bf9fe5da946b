# The firmware (port/cortex_m/firmware) and its built-in scenario, judged the same way on every
# target by firmware_check (check_main.cpp): it decodes the target's binary MAVLink stream and
# compares the setpoint hash with a native run of the same scenario made in the same test run.
#   cortex-m4/m7: cella_firmware under QEMU, UART0's raw bytes (run-firmware)
#   host, tx2:    firmware_scenario (the same scenario code as a Linux program; tx2 under
#                 qemu-aarch64) writing the same stream to a file (run-scenario)
# In the cross presets firmware_check is built for the build machine (host_check/).
include(${PROJECT_SOURCE_DIR}/port/cortex_m/firmware/scenario.cmake)
set(_out ${CMAKE_CURRENT_BINARY_DIR}/out)

if(CMAKE_CROSSCOMPILING)
  include(ExternalProject)
  ExternalProject_Add(firmware_check_native
    SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/host_check
    BINARY_DIR ${CMAKE_CURRENT_BINARY_DIR}/host_check
    CMAKE_ARGS -DCELLA_SOURCE_DIR=${PROJECT_SOURCE_DIR} -DCMAKE_BUILD_TYPE=Release
    # Plain host compilers: the cross toolchain must not leak into this build.
    CMAKE_CACHE_ARGS -DCMAKE_CXX_COMPILER:FILEPATH=c++
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON)
  set(_check ${CMAKE_CURRENT_BINARY_DIR}/host_check/firmware_check)
endif()

if(CELLA_PLATFORM STREQUAL "cortex_m")
  add_test(NAME cella_firmware_${CELLA_MCU}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-firmware ${CELLA_QEMU_MACHINE} $<TARGET_FILE:cella_firmware>
      ${_check} ${_out})
  set_tests_properties(cella_firmware_${CELLA_MCU} PROPERTIES LABELS "mcu;firmware;${CELLA_MCU}" TIMEOUT 300)
  add_test(NAME cella_firmware_no_heap COMMAND ${PROJECT_SOURCE_DIR}/toolchain/check-no-heap $<TARGET_FILE:cella_firmware>)
  set_tests_properties(cella_firmware_no_heap PROPERTIES LABELS "mcu;no-heap;firmware")
  return()
endif()

add_executable(firmware_scenario scenario_main.cpp)
target_link_libraries(firmware_scenario PRIVATE cella_firmware_scenario)
if(NOT CMAKE_CROSSCOMPILING)
  add_executable(firmware_check check_main.cpp)
  target_link_libraries(firmware_check PRIVATE cella_firmware_scenario)
  set(_check $<TARGET_FILE:firmware_check>)
  set(_name host)
else()
  set(_name tx2)
endif()
add_test(NAME firmware_scenario_${_name}
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-scenario ${_check} ${_out}
    ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:firmware_scenario>)
set_tests_properties(firmware_scenario_${_name} PROPERTIES LABELS "firmware" TIMEOUT 300
  FIXTURES_SETUP firmware_stream_${_name})
# The judge can fail: doctored copies of that run (a flipped byte, a cut frame, a missing
# ending, a wrong printed hash) must each be rejected.
add_test(NAME firmware_check_rejects_doctored_runs_${_name}
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check-rejects ${_check} ${_out})
set_tests_properties(firmware_check_rejects_doctored_runs_${_name} PROPERTIES LABELS "firmware"
  FIXTURES_REQUIRED firmware_stream_${_name})

# Unit tests of the scenario's parts (world, range fan, setpoint encoding).
cella_add_gtest(firmware_scenario_test SOURCES scenario_test.cpp LIBS cella_firmware_scenario LABELS firmware)
target_include_directories(firmware_scenario_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/planner)
