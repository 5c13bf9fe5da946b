target_compile_options(cella_node_io PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                       -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
cella_add_fuzzer(node_config LIBS cella_node_io)
