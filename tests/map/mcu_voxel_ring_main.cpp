// Cortex-M image: the McuVoxelRing (<= 64 KiB, in .bss) takes a small depth frame of a wall
// and reports the counts the frame implies; the planner's queries answer on the MCU too.
#include <cmath>

#include "cella/voxel_ring.hpp"
#include "mcu_check.hpp"

namespace {

cella::McuVoxelRing g_map;  // static storage: no heap, not on the 64 KiB stack

}  // namespace

int main() {
  using cella::Occupancy;
  using cella::Vec3;
  cella::board::uart_init();
  cella::board::uart_write("cella voxel ring on " CELLA_MCU_NAME "\r\n");

  MCU_CHECK(g_map.configure(0.1f, cella::MapParams{}, Vec3::Zero()) == cella::MapError::None);
  // A 16 x 4 "frame" of wall points at x = 2.05 m, one per voxel centre (y -0.75..0.75,
  // z -0.15..0.15), each seen twice, plus two NaN pixels.
  Vec3 frame[16 * 4 * 2 + 2];
  unsigned n = 0;
  for (int rep = 0; rep < 2; ++rep) {
    for (int iy = 0; iy < 16; ++iy) {
      for (int iz = 0; iz < 4; ++iz) {
        frame[n++] =
            Vec3(2.05f, -0.75f + 0.1f * static_cast<float>(iy), -0.15f + 0.1f * static_cast<float>(iz));
      }
    }
  }
  frame[n++] = Vec3(NAN, 0.0f, 0.0f);
  frame[n++] = Vec3(1.0f, INFINITY, 0.0f);
  const Vec3 origin(0.05f, 0.05f, 0.05f);
  auto r = g_map.insert(origin, frame, n);
  MCU_CHECK(r.has_value());
  const cella::InsertStats st = r.value();
  MCU_CHECK(st.points == 130u);
  MCU_CHECK(st.rejected == 2u);
  MCU_CHECK(st.rays_cast == 64u);
  MCU_CHECK(st.duplicate_ends == 64u);
  MCU_CHECK(st.rays_clipped == 0u);
  MCU_CHECK(st.occupied_updates == 64u);
  MCU_CHECK(g_map.count(Occupancy::Occupied) == 64u);
  MCU_CHECK(g_map.count(Occupancy::Free) == st.free_updates);
  // Every ray crosses 20 x slabs (keys 0..19) at least, and they overlap near the origin.
  MCU_CHECK(st.voxels_traversed >= 64u * 20u);
  MCU_CHECK(st.free_updates >= 20u && st.free_updates < st.voxels_traversed);
  MCU_CHECK(g_map.count(Occupancy::Unknown) == cella::McuVoxelRing::kVoxels - 64u - st.free_updates);
  for (int x = 0; x < 20; ++x) MCU_CHECK(g_map.at_key(cella::VoxelKey{x, 0, 0}) == Occupancy::Free);
  MCU_CHECK(g_map.at(Vec3(2.05f, 0.05f, 0.05f)) == Occupancy::Occupied);
  MCU_CHECK(g_map.at(Vec3(2.15f, 0.05f, 0.05f)) == Occupancy::Unknown);
  MCU_CHECK(g_map.around(Vec3(1.9f, 0.05f, 0.05f), 0.12f) == Occupancy::Occupied);
  MCU_CHECK(g_map.along(origin, Vec3(1.95f, 0.05f, 0.05f), 0.0f) == Occupancy::Free);
  MCU_CHECK(g_map.along(origin, Vec3(1.95f, 0.05f, 0.05f), 0.05f) != Occupancy::Free);

  // One voxel of motion clears one 64 x 8 slab; a long jump clears everything.
  auto c = g_map.recentre(Vec3(0.1f, 0.0f, 0.0f));
  MCU_CHECK(c.has_value() && c.value() == 64u * 8u);
  MCU_CHECK(g_map.at(Vec3(2.05f, 0.05f, 0.05f)) == Occupancy::Occupied);
  c = g_map.recentre(Vec3(100.0f, 0.0f, 0.0f));
  MCU_CHECK(c.has_value() && c.value() == cella::McuVoxelRing::kVoxels);
  MCU_CHECK(g_map.count(Occupancy::Unknown) == cella::McuVoxelRing::kVoxels);
  return cella::mcu_test::finish("voxel_ring");
}
