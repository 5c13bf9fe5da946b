# The hardware abstraction (interfaces every platform implements) and one folder per platform.
add_library(cella_port INTERFACE)
target_include_directories(cella_port INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

if(CELLA_PLATFORM STREQUAL "cortex_m")
  add_subdirectory(cortex_m)
endif()
