# The drivers' fuzzers need cella_drivers itself instrumented: coverage feedback for libFuzzer
# and ASan/UBSan checks inside the parsers, not only in the harness.
include_guard(GLOBAL)
target_compile_options(cella_drivers PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                       -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
