# Baselines for the benchmarks (host only, heap allowed): Moving AI readers, grid A* (the
# optimality oracle and the replanning baseline), D* Lite, local hybrid A*, the sensor-revealed
# known map and the online navigation harness. Linking cella_core brings the firmware warning
# flags too, which this code keeps clean.
file(GLOB baselines_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(cella_baselines STATIC ${baselines_sources})
target_include_directories(cella_baselines PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cella_baselines PUBLIC cella_core)
