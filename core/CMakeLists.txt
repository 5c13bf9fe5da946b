# core: algorithms, map, scheduler, navigator. C++17 + Eigen only, no I/O, no heap.
cella_layer_library(cella_core ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cella_core PUBLIC cella_eigen)
