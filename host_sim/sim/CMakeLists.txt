# cella_sim: the simulator library (worlds, scenarios, sensors, vehicles, the closed loop).
# Host only: heap, exceptions and host libraries (yaml-cpp, liboctomap) are allowed here.
find_package(yaml-cpp REQUIRED)
find_package(octomap REQUIRED)

# cella_sim_sources(<source>...): host_sim code links the firmware libraries, whose usage
# requirements carry the firmware rules (-fno-exceptions -fno-rtti, conversion warnings as
# errors). Host code uses exceptions and the heap: turn them back on per source file (source
# options come after the target's on the command line, so they win).
function(cella_sim_sources)
  set_source_files_properties(${ARGN}
    PROPERTIES COMPILE_OPTIONS "-fexceptions;-frtti;-Wno-conversion;-Wno-sign-conversion;-Wno-double-promotion")
endfunction()

file(GLOB_RECURSE sim_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(cella_sim STATIC ${sim_sources})
target_include_directories(cella_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(cella_sim SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(cella_sim PUBLIC cella_core cella_port_sim cella_drivers cella_eigen PRIVATE yaml-cpp ${OCTOMAP_LIBRARIES})
cella_sim_sources(${sim_sources})
target_compile_options(cella_sim PRIVATE -Wall -Wextra -Werror -Wshadow)
