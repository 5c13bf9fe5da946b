# Planner and navigator, one test program per unit: Cell A* (cell_search_test), the car
# (car_search_test), the navigators and the shared scenario hashes (navigator_test), the
# dead-end escape (escape_test), the vehicle stack (stack_test), the route guidance
# (route_guidance_test), plus the VoxelRing flights and
# the step budget. The fixed scenarios' setpoint hashes (expected_hash.hpp) are checked on host
# and tx2 by navigator_test and on Cortex-M by the mcu_planner image.
if(CELLA_PLATFORM STREQUAL "cortex_m")
  cella_add_mcu_image(mcu_planner SOURCES mcu_planner_main.cpp LIBS cella_core cella_mcu_check)
  target_include_directories(mcu_planner PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  cella_add_mcu_test(mcu_planner mcu_planner)
else()
  foreach(unit cell_search car_search navigator escape stack budget route_guidance)
    cella_add_gtest(planner_${unit}_test SOURCES ${unit}_test.cpp LIBS cella_core LABELS "planner;core")
    target_include_directories(planner_${unit}_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  endforeach()
  cella_add_gtest(planner_voxel_ring_test SOURCES voxel_ring_flight_test.cpp LIBS cella_core LABELS "planner;core;map")
  target_include_directories(planner_voxel_ring_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()
