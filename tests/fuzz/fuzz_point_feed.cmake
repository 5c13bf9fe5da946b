cella_add_fuzzer(point_feed LIBS cella_drivers)
