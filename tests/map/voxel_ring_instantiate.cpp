// Instantiates both named configurations and every member under the firmware warning rules
// (the header check only includes the header, which does not instantiate templates).
#include "cella/voxel_ring.hpp"

template class cella::VoxelRing<64, 64, 8>;
template class cella::VoxelRing<256, 256, 64>;
template class cella::VoxelRing<16, 16, 8>;
template class cella::VoxelRing<64, 64, 8, !cella::kVoxelRingLanes>;  // the other ray walk
