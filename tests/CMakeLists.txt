# Test suites, one folder per area (foundation, map, planner, port, drivers, ...). Each area's
# CMakeLists.txt serves every platform: on linux it adds GoogleTest executables with
# cella_add_gtest(); on cortex_m it adds bare-metal images with cella_add_mcu_image() and
# cella_add_mcu_test() (port/cortex_m/CMakeLists.txt).
if(CELLA_FAIL_ON_PURPOSE)
  add_compile_definitions(CELLA_FAIL_ON_PURPOSE)
endif()

if(CELLA_PLATFORM STREQUAL "cortex_m")
  add_compile_definitions(CELLA_MCU_NAME="${CELLA_MCU}")
  # The bare-metal check harness (tests/support/mcu_check.hpp).
  add_library(cella_mcu_check INTERFACE)
  target_include_directories(cella_mcu_check INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
else()
  if(CMAKE_CROSSCOMPILING)
    # No target GoogleTest package for aarch64: build Debian's sources with the cross compiler.
    set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
    set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
    add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
  else()
    find_package(GTest REQUIRED)
  endif()
  include(GoogleTest)

  # The allocation guard. An OBJECT library so its operator new and __wrap_malloc are always
  # linked in: --wrap needs __wrap_malloc even in a test that never opens a guard.
  add_library(cella_test_support OBJECT support/alloc_guard.cpp)
  target_include_directories(cella_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_link_libraries(cella_test_support PUBLIC GTest::gtest cella_eigen)
  target_link_options(cella_test_support INTERFACE
    -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc -Wl,--wrap=aligned_alloc -Wl,--wrap=posix_memalign)
  # Tests may read ../shared (the project's reference data) directly.
  set(CELLA_SHARED_DIR ${PROJECT_SOURCE_DIR}/../shared CACHE PATH "The read-only shared/ folder beside the clone")

  # cella_add_gtest(<name> SOURCES <src>... [LIBS <lib>...] [LABELS <label>...])
  # LABELS apply to every test of the calling directory (the area).
  # One executable; each of its tests becomes a ctest test (discovered at test time, through
  # the emulator on tx2). The tests get CELLA_SHARED_DIR as a compile definition.
  function(cella_add_gtest name)
    cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
    add_executable(${name} ${ARG_SOURCES})
    target_link_libraries(${name} PRIVATE cella_test_support GTest::gtest_main ${ARG_LIBS})
    target_compile_definitions(${name} PRIVATE CELLA_SHARED_DIR="${CELLA_SHARED_DIR}")
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120)
    # Labels go on the area's directory: gtest_discover_tests keeps only the first item of a
    # LABELS list it is given, and every test of an area shares its labels anyway.
    set_property(DIRECTORY APPEND PROPERTY LABELS ${ARG_LABELS})
  endfunction()
endif()

# tests/fuzz is not an area: the fuzz preset (clang) builds it on its own.
file(GLOB areas LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS areas)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt AND NOT dir MATCHES "/fuzz$")
    add_subdirectory(${dir})
  endif()
endforeach()
