# The scenario reader lives in host_sim/sim, which the fuzz preset does not build otherwise:
# add it here (clang, with coverage instrumentation) when no other preset option did.
if(NOT TARGET cella_sim)
  add_subdirectory(${PROJECT_SOURCE_DIR}/host_sim/sim ${CMAKE_BINARY_DIR}/fuzz_sim)
  target_compile_options(cella_sim PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
endif()
cella_add_fuzzer(scenario LIBS cella_sim)
