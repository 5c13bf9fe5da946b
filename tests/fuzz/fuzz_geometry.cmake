cella_add_fuzzer(geometry LIBS cella_core)
