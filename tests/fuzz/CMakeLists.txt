# libFuzzer targets (preset `fuzz`, clang with ASan + UBSan). Each target is fuzz_<name> built
# from fuzz_<name>.cpp (LLVMFuzzerTestOneInput) with its seed corpus in corpus/<name>/.
#   make test: each runs briefly as a ctest test (CELLA_FUZZ_SECONDS, default 10 s)
#   make fuzz: each runs long (FUZZ_SECONDS, default 600 s)
# Any crash found becomes a file in corpus/<name>/ (a regression input replayed every run).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz preset needs clang (libFuzzer)")
endif()
set(CELLA_FUZZ_SECONDS 10 CACHE STRING "Seconds each fuzzer runs under ctest")
set(_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)

# cella_add_fuzzer(<name> LIBS <lib>...)
function(cella_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.cpp)
  target_compile_options(fuzz_${name} PRIVATE ${_fuzz_flags})
  target_link_options(fuzz_${name} PRIVATE ${_fuzz_flags})
  target_link_libraries(fuzz_${name} PRIVATE ${ARG_LIBS})
  set(seed ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  file(MAKE_DIRECTORY ${seed} ${work})
  # New inputs go to the build tree's corpus (first directory); the seeds are only read.
  add_test(NAME fuzz_${name}
    COMMAND fuzz_${name} -max_total_time=${CELLA_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
            -print_final_stats=1 ${work} ${seed})
  set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz TIMEOUT 600)
endfunction()

file(GLOB fuzzers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cmake)
foreach(f IN LISTS fuzzers)
  include(${f})
endforeach()
