# Port layer tests: the sim implementations everywhere gtest runs; on Linux the POSIX clock,
# the termios serial on a real pty pair (label serial) and SocketCAN inside an emulated Debian
# kernel (label socketcan; tests/socketcan).
if(CELLA_PLATFORM STREQUAL "cortex_m")
  cella_add_mcu_image(mcu_uart_stream SOURCES mcu_uart_stream_main.cpp LIBS cella_port_cortex_m cella_port_sim)
  cella_add_mcu_test(mcu_uart_stream mcu_uart_stream)
  return()
endif()
cella_add_gtest(port_sim_test SOURCES sim_test.cpp LIBS cella_port_sim LABELS port)
cella_add_gtest(port_clock_test SOURCES posix_clock_test.cpp LIBS cella_port_linux LABELS port)
cella_add_gtest(serial_pty_test SOURCES serial_pty_test.cpp LIBS cella_port_linux LABELS serial)
if(CMAKE_CROSSCOMPILING)
  target_compile_definitions(serial_pty_test PRIVATE CELLA_TERMIOS_EMULATED_MAX_BAUD=460800u)
endif()
cella_add_gtest(port_socket_can_host_test SOURCES socket_can_host_test.cpp LIBS cella_port_linux LABELS port)
