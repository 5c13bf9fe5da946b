// The shipped profiles: every capacity a vehicle flies with, named in one place. A profile
// is a type (capacities are compile-time); the tuning within its limits comes from the
// vehicle's configuration file (cella_node's INI, a scenario's YAML), checked against the
// profile's limits at start-up. The simulator, the benchmarks, cella_node and the firmware all
// build VehicleStack<Profile> (vehicle_stack.hpp) from one of these.
//
//   profile      vehicle  map window (voxels)  planner                         for
//   mcu_uav      UAV      64 x 64 x 8          Cell A*, small escape, budget    Cortex-M4/M7 firmware
//   tx2_uav      UAV      256 x 256 x 64       guidance, Cell A*, escape + ...  cella_node (TX2), simulator
//   tx2_car      car      256 x 256 x 4        guidance, car Cell A*, visit     cella_node (TX2), simulator
//   paper_uav    UAV      256 x 256 x 64       Cell A* as published             the paper tables' rows
//   paper_car    car      256 x 256 x 4        car Cell A* as published         the paper tables' rows
//
// Each profile names: kName (as reports and configuration files spell it), kVehicle, Map,
// Search (the planner type), Guidance (the route guidance above it, route_guidance.hpp, or
// NoRouteGuidance), Navigator, and the two policies its capacities imply (the stack
// applies them whatever the configuration says): kPlanar (a UAV flies at its start altitude:
// the window is too shallow for climbing) and kEscapeLookahead (escape waypoints a following
// step tries; each is a long swept query, so a small MCU keeps it short). kPaperRules: the
// planner as published (Hao et al.): the sign follows each step's way-ahead answer, L is
// unsigned, no dead-end escape, no visit memory, no goal approach; only what keeps the body out
// of obstacles stays (inflation, the known-free policy, recovery, the stopping check). Additions beyond the
// paper that a profile's type carries (visit memory, learned cost-to-go, the escape's node store) only act
// when its configuration turns them on (visit_weight > 0, escape_enabled).
#pragma once

#include <cstddef>
#include <cstdint>

#include "cella/car_search.hpp"
#include "cella/cell_search.hpp"
#include "cella/navigator.hpp"
#include "cella/route_guidance.hpp"
#include "cella/voxel_ring.hpp"

namespace cella {

enum class VehicleKind : std::uint8_t { Uav, Car };

namespace profile {

template <class Search>
constexpr std::uint8_t max_cell_size_of() {
  return static_cast<std::uint8_t>(Search::kMaxCellSize);
}

/// The firmware's UAV: the MCU map (12.8 x 12.8 x 1.6 m at 0.2 m, so it flies planar), the
/// paper's cell size, a 256-node escape expanding 3 nodes per step and a budget of 24 nodes per
/// step, so the Cortex-M4's worst planning step stays under 50,000 instructions (about 1,600
/// instructions per short segment query, 5,300 for the escape's longest look-ahead). No route
/// guidance: its refresh queries alone would cost about 1,600 instructions each.
struct McuUav {
  static constexpr const char* kName = "mcu_uav";
  static constexpr VehicleKind kVehicle = VehicleKind::Uav;
  struct SearchCapacity : CellSearchCapacity {
    static constexpr std::size_t max_cell_size = 7;
    static constexpr std::size_t escape_nodes = 256;
    static constexpr std::size_t escape_step_expansions = 3;
    static constexpr std::size_t step_node_budget = 24;
  };
  using Map = VoxelRing<64, 64, 8>;
  using Search = CellSearch<SearchCapacity>;
  using Guidance = NoRouteGuidance;
  using Navigator = UavNavigator<Search, Guidance>;
  static constexpr bool kPlanar = true;                // the window is a 1.6 m slab
  static constexpr std::uint8_t kEscapeLookahead = 3;  // at most 4 long segment queries per step
  static constexpr bool kPaperRules = false;
};

/// The TX2's UAV: a 256 x 256 x 64 window (25.6 x 25.6 x 6.4 m at 0.1 m), up to 15 avoidance
/// layers, a 2,048-node escape with 8,192 slots each of visit memory and learned cost-to-go.
struct Tx2Uav {
  static constexpr const char* kName = "tx2_uav";
  static constexpr VehicleKind kVehicle = VehicleKind::Uav;
  struct SearchCapacity : CellSearchCapacity {
    static constexpr std::size_t max_cell_size = 15;
    static constexpr std::size_t escape_nodes = 2048;
    static constexpr std::size_t escape_step_expansions = 48;
    static constexpr std::size_t visit_slots = 8192;
    static constexpr std::size_t learn_slots = 8192;
  };
  /// Route guidance: 1024 x 1024 cells (666 m at the default 0.65 m cell), three altitude
  /// levels, at most 512 search expansions and 64 refresh queries per period (bench_movingai:
  /// 256 expansions leave a cut route stale for too many cells of travel on the large maps; a
  /// 256- or 512-cell window forgets the walls of a maze's dead ends once the vehicle leaves
  /// them, and the border's straight-line seeds send it back in).
  struct GuidanceCapacity : RouteGuidanceCapacity {
    static constexpr std::size_t cells_x = 1024;
    static constexpr std::size_t cells_y = 1024;
    static constexpr std::size_t expansions_per_step = 512;
    static constexpr std::size_t refresh_per_step = 64;
    static constexpr std::size_t max_levels = 3;
    static constexpr std::size_t max_lookahead = 16;
  };
  using Map = VoxelRing<256, 256, 64>;
  using Search = CellSearch<SearchCapacity>;
  using Guidance = RouteGuidance<GuidanceCapacity>;
  using Navigator = UavNavigator<Search, Guidance>;
  static constexpr bool kPlanar = false;
  static constexpr std::uint8_t kEscapeLookahead = max_cell_size_of<Search>();
  static constexpr bool kPaperRules = false;
};

/// Cell A* as published, on the TX2's map: the paper's cell size and none of the additions
/// beyond the paper (kPaperRules), so every paper table gets a row of the published planner
/// beside tx2_uav's. The escape's store is the least the type allows; the escape never runs.
struct PaperUav {
  static constexpr const char* kName = "paper_uav";
  static constexpr VehicleKind kVehicle = VehicleKind::Uav;
  struct SearchCapacity : CellSearchCapacity {
    static constexpr std::size_t max_cell_size = 7;
    static constexpr std::size_t escape_nodes = 8;
    static constexpr std::size_t escape_step_expansions = 1;
  };
  using Map = VoxelRing<256, 256, 64>;
  using Search = CellSearch<SearchCapacity>;
  using Guidance = NoRouteGuidance;
  using Navigator = UavNavigator<Search, Guidance>;
  static constexpr bool kPlanar = false;
  static constexpr std::uint8_t kEscapeLookahead = max_cell_size_of<Search>();
  static constexpr bool kPaperRules = true;
};

/// The TX2's car: its plane in a 256 x 256 x 4 window, chains of up to 8 primitives over 7
/// steering angles, 4,096 slots of visit memory.
struct Tx2Car {
  static constexpr const char* kName = "tx2_car";
  static constexpr VehicleKind kVehicle = VehicleKind::Car;
  struct SearchCapacity : CarSearchCapacity {
    static constexpr std::size_t max_layers = 8;
    static constexpr std::size_t steer_samples = 7;
    static constexpr std::size_t visit_slots = 4096;
  };
  /// Route guidance: tx2_uav's grid on the car's plane (one level), at most 128 expansions
  /// per period: bench_plan_step car_2d p99 27-33 us against 39-47 us with 512 (7 runs each);
  /// Monte Carlo car worlds (bench_monte_carlo, 1000): 999 arrive, 1000 with 512.
  struct GuidanceCapacity : Tx2Uav::GuidanceCapacity {
    static constexpr std::size_t max_levels = 1;
    static constexpr std::size_t expansions_per_step = 128;
  };
  using Map = VoxelRing<256, 256, 4>;
  using Search = CarSearch<SearchCapacity>;
  using Guidance = RouteGuidance<GuidanceCapacity>;
  using Navigator = CarNavigator<Search, Guidance>;
  static constexpr bool kPlanar = true;                // a car's map is its plane
  static constexpr std::uint8_t kEscapeLookahead = 0;  // the car has no escape
  static constexpr bool kPaperRules = false;
};

/// tx2_car's capacities with the car planner as published (kPaperRules): the sign follows each
/// step's answer, no visit memory. The paper's car table gets its row from it.
struct PaperCar {
  static constexpr const char* kName = "paper_car";
  static constexpr VehicleKind kVehicle = VehicleKind::Car;
  using SearchCapacity = Tx2Car::SearchCapacity;
  using Map = Tx2Car::Map;
  using Search = Tx2Car::Search;
  using Guidance = NoRouteGuidance;
  using Navigator = CarNavigator<Search, Guidance>;
  static constexpr bool kPlanar = true;
  static constexpr std::uint8_t kEscapeLookahead = 0;
  static constexpr bool kPaperRules = true;
};

/// What a Cortex-M4 image may spend on the stack's state (the MPS2-AN386 has 4 MiB of SRAM, a
/// typical flight controller's MCU 256 KiB; the firmware's budget is 128 KiB of RAM in all).
inline constexpr std::size_t kMcuStateBudgetBytes = std::size_t{112} * 1024u;
static_assert(sizeof(McuUav::Map) + sizeof(McuUav::Navigator) <= kMcuStateBudgetBytes,
              "mcu_uav's map and navigator must fit the MCU's RAM budget");
static_assert(McuUav::Search::kMaxNodesPerStep == 24, "mcu_uav's step budget bounds the planner");
/// The TX2 profiles' route guidance: 28 bytes per cell (16 of state, 12 of heap entry),
/// 1024 x 1024 cells.
inline constexpr std::size_t kTx2GuidanceBytes = std::size_t{28} * 1024u * 1024u + 256u;
static_assert(sizeof(Tx2Uav::Guidance) <= kTx2GuidanceBytes, "tx2_uav's route guidance is 28 MiB");
static_assert(sizeof(Tx2Car::Guidance) <= kTx2GuidanceBytes, "tx2_car's route guidance is 28 MiB");

}  // namespace profile
}  // namespace cella
