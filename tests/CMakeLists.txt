# Host and TX2 suites use GoogleTest; Cortex-M suites are bare-metal images run under QEMU.
if(CELLA_PLATFORM STREQUAL "cortex_m")
  add_subdirectory(mcu)
  return()
endif()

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

if(CELLA_FAIL_ON_PURPOSE)
  add_compile_definitions(CELLA_FAIL_ON_PURPOSE)
endif()

# cella_add_gtest(<name> SOURCES <src>... [LIBS <lib>...] [LABELS <label>...])
function(cella_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE cella_test_support GTest::gtest_main ${ARG_LIBS})
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120
    PROPERTIES LABELS "${ARG_LABELS}")
endfunction()

cella_add_gtest(smoke_test SOURCES core/smoke_test.cpp LIBS cella_core LABELS core)
