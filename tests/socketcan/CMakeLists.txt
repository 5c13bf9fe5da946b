# SocketCAN inside an emulated Debian kernel (this host kernel has no CAN): a static probe
# program, booted in an initramfs by run-vm. Host preset only (a static x86-64 binary; the
# sanitizer build cannot link static).
if(NOT CELLA_PLATFORM STREQUAL "linux" OR CMAKE_CROSSCOMPILING OR CELLA_SANITIZE
   OR NOT CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  return()
endif()
add_executable(socketcan_probe socketcan_probe.cpp)
target_link_libraries(socketcan_probe PRIVATE cella_port_linux)
target_link_options(socketcan_probe PRIVATE -static)
add_test(NAME socketcan_vm
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-vm $<TARGET_FILE:socketcan_probe>
          ${CMAKE_BINARY_DIR}/socketcan/cache ${CMAKE_BINARY_DIR}/socketcan/vm)
set_tests_properties(socketcan_vm PROPERTIES LABELS socketcan TIMEOUT 400)
