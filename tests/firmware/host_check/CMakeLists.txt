# firmware_check built for the build machine inside a cross build (tx2, cortex-m4/m7), so the
# cross presets judge their target's output with a native decoder and compare with a native
# run of the same scenario in the same test run. Same numeric rules as the top-level
# CMakeLists.txt: no contraction, no fast-math, scalar Eigen.
cmake_minimum_required(VERSION 3.23)
project(cella_firmware_check LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CELLA_SOURCE_DIR)
  message(FATAL_ERROR "set CELLA_SOURCE_DIR to the cella checkout")
endif()
add_compile_options(-ffp-contract=off -fno-fast-math)
file(GLOB _sources CONFIGURE_DEPENDS ${CELLA_SOURCE_DIR}/core/src/*.cpp ${CELLA_SOURCE_DIR}/drivers/src/*.cpp)
add_executable(firmware_check ${CELLA_SOURCE_DIR}/tests/firmware/check_main.cpp ${_sources})
target_include_directories(firmware_check PRIVATE ${CELLA_SOURCE_DIR}/core/include
  ${CELLA_SOURCE_DIR}/drivers/include ${CELLA_SOURCE_DIR}/port/include
  ${CELLA_SOURCE_DIR}/port/cortex_m/firmware/include)
target_include_directories(firmware_check SYSTEM PRIVATE /usr/include/eigen3)
target_compile_definitions(firmware_check PRIVATE EIGEN_DONT_VECTORIZE)
