# Protocols on the port interfaces: MAVLink 2, VESC and DroneCAN over CAN.
add_library(cella_drivers INTERFACE)
target_include_directories(cella_drivers INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cella_drivers INTERFACE cella_core cella_port)
