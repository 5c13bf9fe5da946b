cmake_minimum_required(VERSION 3.23)
project(cella VERSION 0.1.0 LANGUAGES C CXX)

# One build for every target. The platform comes from the toolchain file:
#   linux     host (x86-64) or TX2 (aarch64, static)
#   cortex_m  bare-metal Cortex-M4 / M7 on the QEMU MPS2 boards
set(CELLA_PLATFORM "linux" CACHE STRING "linux or cortex_m")
option(CELLA_TESTS "Build the tests" ON)
option(CELLA_SIM "Build host_sim (simulator, baselines, benchmarks); host only" OFF)
option(CELLA_SANITIZE "Build with ASan + UBSan" OFF)
option(CELLA_FUZZ "Build the libFuzzer targets (clang only) in tests/fuzz" OFF)
option(CELLA_FAIL_ON_PURPOSE "Test-only: make the smoke tests fail, to show a failure fails make test" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 11)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Same numbers on every target: no fused multiply-add, no fast-math, anywhere.
add_compile_options(-ffp-contract=off -fno-fast-math)

if(CELLA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Eigen is header-only; include it as a system directory so its own headers do not trip
# the strict warnings below (shared/docs/targets.md section 4).
add_library(cella_eigen INTERFACE)
target_include_directories(cella_eigen SYSTEM INTERFACE /usr/include/eigen3)
# Same bits on every target: Eigen's NEON packets (aarch64) use fused multiply-add intrinsics,
# which -ffp-contract=off cannot stop; scalar code is identical on x86-64, aarch64 and Cortex-M.
target_compile_definitions(cella_eigen INTERFACE EIGEN_DONT_VECTORIZE)
if(CELLA_PLATFORM STREQUAL "cortex_m")
  target_compile_definitions(cella_eigen INTERFACE EIGEN_NO_MALLOC EIGEN_NO_DEBUG)
elseif(CELLA_TESTS)
  # Host and TX2 tests: any hidden Eigen allocation inside a guarded scope is an error.
  target_compile_definitions(cella_eigen INTERFACE EIGEN_RUNTIME_NO_MALLOC)
endif()

# The firmware layers (core, drivers, port): strict warnings, no exceptions, no RTTI.
add_library(cella_firmware_flags INTERFACE)
target_compile_options(cella_firmware_flags INTERFACE
  -Wall -Wextra -Werror -Wconversion -Wsign-conversion -Wshadow -Wdouble-promotion
  $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti>)

# Apply the firmware rules to a target of core/, drivers/ or port/.
function(cella_firmware_target target)
  target_link_libraries(${target} PUBLIC cella_firmware_flags)
endfunction()

# cella_layer_library(<name> <dir>): a library of <dir>/include and every <dir>/src/**/*.cpp
# under the firmware rules (INTERFACE while it has no sources yet).
function(cella_layer_library name dir)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${dir}/src/*.cpp)
  if(sources)
    add_library(${name} STATIC ${sources})
    target_include_directories(${name} PUBLIC ${dir}/include)
    cella_firmware_target(${name})
  else()
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${dir}/include)
  endif()
endfunction()

# Every public header of core, drivers and port must compile on its own under the firmware
# rules on every target (templates only get checked where they are instantiated otherwise).
function(cella_header_check layer include_dir)
  file(GLOB_RECURSE headers CONFIGURE_DEPENDS RELATIVE ${include_dir} ${include_dir}/*.hpp)
  set(sources)
  foreach(h IN LISTS headers)
    string(MAKE_C_IDENTIFIER ${h} id)
    set(src ${CMAKE_BINARY_DIR}/header_check/${layer}/${id}.cpp)
    file(CONFIGURE OUTPUT ${src} CONTENT "#include \"${h}\"\n")
    list(APPEND sources ${src})
  endforeach()
  if(sources)
    add_library(${layer}_header_check OBJECT ${sources})
    target_link_libraries(${layer}_header_check PRIVATE ${layer})
    cella_firmware_target(${layer}_header_check)
  endif()
endfunction()

add_subdirectory(core)
add_subdirectory(port)
add_subdirectory(drivers)
cella_header_check(cella_core ${PROJECT_SOURCE_DIR}/core/include)
cella_header_check(cella_port ${PROJECT_SOURCE_DIR}/port/include)
cella_header_check(cella_drivers ${PROJECT_SOURCE_DIR}/drivers/include)
if(CELLA_SIM AND NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(host_sim)
endif()
if(CELLA_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CELLA_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
