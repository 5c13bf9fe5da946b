# Simulator tests: worlds, scenarios, sensors, vehicles, the closed loop and the cella-sim CLI.
# Host only (host_sim is built by the host preset alone).
if(NOT TARGET cella_sim)
  return()
endif()
find_package(octomap REQUIRED)
set(sim_test_sources world_test.cpp scenario_test.cpp sensors_vehicles_test.cpp closed_loop_test.cpp
                     sim_px4_test.cpp sim_ardupilot_test.cpp)
cella_add_gtest(sim_test SOURCES ${sim_test_sources} LIBS cella_sim ${OCTOMAP_LIBRARIES} LABELS sim)
target_include_directories(sim_test SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_compile_definitions(sim_test PRIVATE CELLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                            CELLA_SIM_EXE="$<TARGET_FILE:cella-sim>")
add_dependencies(sim_test cella-sim)
cella_sim_sources(${sim_test_sources})
