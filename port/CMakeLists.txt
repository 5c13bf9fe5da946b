# port/include: the hardware abstraction every platform implements (clock, CAN bus, serial
# stream). One folder per platform, each with its own CMakeLists.txt and entry point:
#   linux     SocketCAN, termios, POSIX clock (host and TX2)
#   sim       virtual clock, in-memory CAN bus and byte pipes with fault injection (any platform)
#   cortex_m  board support, startup, linker script, SysTick, CMSDK UART
add_library(cella_port INTERFACE)
target_include_directories(cella_port INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

if(CELLA_PLATFORM STREQUAL "cortex_m")
  add_subdirectory(cortex_m)
else()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/linux/CMakeLists.txt)
    add_subdirectory(linux)
  endif()
  # cella_node, the TX2 daemon (its own entry point, in the linux platform folder).
  add_subdirectory(linux/node)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sim/CMakeLists.txt)
  add_subdirectory(sim)
endif()
