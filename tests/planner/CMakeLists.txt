# Planner and navigator: Cell A* (3-D and car), dead-end escape, the navigators. The fixed
# scenario's setpoint hash (expected_hash.hpp) is checked on host, tx2 and Cortex-M alike.
if(CELLA_PLATFORM STREQUAL "cortex_m")
  cella_add_mcu_image(mcu_planner SOURCES mcu_planner_main.cpp LIBS cella_core cella_mcu_check)
  target_include_directories(mcu_planner PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  cella_add_mcu_test(mcu_planner mcu_planner)
else()
  cella_add_gtest(planner_test SOURCES planner_test.cpp LIBS cella_core LABELS "planner;core")
  target_include_directories(planner_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  cella_add_gtest(planner_voxel_ring_test SOURCES voxel_ring_flight_test.cpp LIBS cella_core LABELS "planner;core;map")
  target_include_directories(planner_voxel_ring_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  cella_add_gtest(planner_escape_test SOURCES escape_test.cpp LIBS cella_core LABELS "planner;core")
  target_include_directories(planner_escape_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()
