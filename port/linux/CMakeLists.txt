# port/linux: SocketCAN, termios serial and the POSIX monotonic clock (host and TX2).
cella_layer_library(cella_port_linux ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cella_port_linux PUBLIC cella_port)
cella_header_check(cella_port_linux ${CMAKE_CURRENT_SOURCE_DIR}/include)
