cella_add_fuzzer(navigator LIBS cella_core)
