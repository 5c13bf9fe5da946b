# core: algorithms, map, scheduler, navigator. C++17 + Eigen only, no I/O, no heap.
file(GLOB CELLA_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(cella_core STATIC ${CELLA_CORE_SOURCES})
target_include_directories(cella_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cella_core PUBLIC cella_eigen)
cella_firmware_target(cella_core)
