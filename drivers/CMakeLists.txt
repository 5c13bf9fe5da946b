# drivers: MAVLink 2, VESC and DroneCAN on the port interfaces. Same rules as core.
cella_layer_library(cella_drivers ${CMAKE_CURRENT_SOURCE_DIR})
get_target_property(_type cella_drivers TYPE)
if(_type STREQUAL "INTERFACE_LIBRARY")
  target_link_libraries(cella_drivers INTERFACE cella_core cella_port)
else()
  target_link_libraries(cella_drivers PUBLIC cella_core cella_port)
endif()
