# bench_map_update: one synthetic 320 x 240 depth frame (4.5 m range, 0.10 m voxels) into
# cella's Tx2VoxelRing and into OctoMap's insertPointCloud, in the same process; medians.
find_package(octomap REQUIRED)
add_executable(bench_map_update bench_map_update.cpp)
target_include_directories(bench_map_update PRIVATE ${PROJECT_SOURCE_DIR}/tests/map)
target_include_directories(bench_map_update SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(bench_map_update PRIVATE cella_core ${OCTOMAP_LIBRARIES})
