# Voxel ring map: unit and property tests (host, tx2), the OctoMap oracle (host only: there
# is no aarch64 liboctomap), and a Cortex-M image with the McuVoxelRing.
if(CELLA_PLATFORM STREQUAL "cortex_m")
  cella_add_mcu_image(mcu_voxel_ring SOURCES mcu_voxel_ring_main.cpp LIBS cella_core cella_mcu_check)
  cella_add_mcu_test(mcu_voxel_ring mcu_voxel_ring)
else()
  # Every member of the named configurations, compiled under the firmware warning rules.
  add_library(voxel_ring_instantiate OBJECT voxel_ring_instantiate.cpp)
  target_link_libraries(voxel_ring_instantiate PRIVATE cella_core)
  cella_firmware_target(voxel_ring_instantiate)
  cella_add_gtest(voxel_ring_test SOURCES voxel_ring_test.cpp voxel_ring_property_test.cpp
    $<TARGET_OBJECTS:voxel_ring_instantiate> LIBS cella_core LABELS core map)
  if(NOT CMAKE_CROSSCOMPILING)
    find_package(octomap QUIET)
    if(octomap_FOUND AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/voxel_ring_octomap_test.cpp)
      cella_add_gtest(voxel_ring_octomap_test SOURCES voxel_ring_octomap_test.cpp LIBS cella_core LABELS core map)
      target_include_directories(voxel_ring_octomap_test SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
      target_link_libraries(voxel_ring_octomap_test PRIVATE ${OCTOMAP_LIBRARIES})
    endif()
  endif()
endif()
