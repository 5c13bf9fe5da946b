cella_add_fuzzer(voxel_ring LIBS cella_core)
