// The Monte Carlo harness (host_sim/monte_carlo): its oracle, its replayability, a small run of
// 20 worlds per vehicle (bench_monte_carlo runs 500 each), and flights over a real scan
// (../shared/datasets/octomap beside the clone; bench_monte_carlo --scans flies 200).
#include <gtest/gtest.h>

#include <cmath>

#include <string>
#include <vector>

#include "cella/monte_carlo/monte_carlo.hpp"
#include "cella/sim/run.hpp"
#include "cella/sim/scenario.hpp"

namespace {

namespace mc = cella::monte_carlo;

std::string uav_world(const std::string& primitives) {
  return "vehicle: uav\nstart: [0, 0, 2]\ngoal: [10, 0, 2]\nworld:\n  ground: 0\n  primitives:\n" +
         primitives + "uav: {radius: 0.35}\n";
}

TEST(MonteCarloOracle, AWallAcrossTheWorldHasNoPathAGapHasOne) {
  EXPECT_TRUE(mc::oracle_path_exists(uav_world("    - cylinder: {center: [5, 0], radius: 1, z: [0, 20]}\n")));
  const std::string wall = "    - wall: {from: [5, -40], to: [5, 40], thickness: 0.3, z: [0, 20]}\n";
  EXPECT_FALSE(mc::oracle_path_exists(uav_world(wall)));
  // A 1.4 m gap between the walls' end points passes a 0.7 m body; a 0.6 m gap does not.
  const std::string gap14 =
      "    - wall: {from: [5, -40], to: [5, -0.7], thickness: 0.3, z: [0, 20]}\n"
      "    - wall: {from: [5, 0.7], to: [5, 40], thickness: 0.3, z: [0, 20]}\n";
  const std::string gap06 =
      "    - wall: {from: [5, -40], to: [5, -0.3], thickness: 0.3, z: [0, 20]}\n"
      "    - wall: {from: [5, 0.3], to: [5, 40], thickness: 0.3, z: [0, 20]}\n";
  EXPECT_TRUE(mc::oracle_path_exists(uav_world(gap14)));
  EXPECT_FALSE(mc::oracle_path_exists(uav_world(gap06)));
}

TEST(MonteCarlo, ASeededShareOfUavWorldsHoldsThinAndOverheadObstacles) {
  int thin = 0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    const std::string y = mc::world_yaml(mc::Vehicle::Uav, seed);
    const bool has = y.find("pole:") != std::string::npos;
    EXPECT_EQ(has, mc::thin_share(seed)) << seed;
    thin += has;
    if (has) EXPECT_NO_THROW(cella::sim::parse_scenario(y, "mc.yaml")) << seed;
  }
  EXPECT_NEAR(thin / 200.0, mc::kThinShare, 0.1);
  EXPECT_EQ(mc::world_yaml(mc::Vehicle::Car, 1).find("pole:"), std::string::npos);
}

// The goal with thin obstacles: poles 2-6 cm, beams and wires overhead, door frames; the dense
// camera maps them and the body never touches one (bench_monte_carlo --vehicles uav runs 300).
TEST(MonteCarlo, ZeroCollisionsOverEightWorldsWithThinObstacles) {
  int flown = 0, arrived = 0;
  for (std::uint64_t seed = 1; flown < 8; ++seed) {
    if (!mc::thin_share(seed)) continue;
    const mc::WorldRun w = mc::run_world(mc::Vehicle::Uav, seed);
    ++flown;
    arrived += w.success;
    EXPECT_EQ(w.collisions, 0) << "seed " << seed;
    EXPECT_GT(w.min_clearance_m, 0.0) << "seed " << seed;
  }
  EXPECT_GE(arrived, 6);
}

TEST(MonteCarlo, AWorldReplaysExactlyFromItsSeed) {
  EXPECT_EQ(mc::world_yaml(mc::Vehicle::Uav, 42), mc::world_yaml(mc::Vehicle::Uav, 42));
  EXPECT_NE(mc::world_yaml(mc::Vehicle::Uav, 42), mc::world_yaml(mc::Vehicle::Uav, 43));
  const mc::WorldRun a = mc::run_world(mc::Vehicle::Car, 3), b = mc::run_world(mc::Vehicle::Car, 3);
  EXPECT_EQ(a.outcome, b.outcome);
  EXPECT_EQ(a.path_length_m, b.path_length_m);
  EXPECT_EQ(a.mission_time_s, b.mission_time_s);
}

// The first 20 worlds of each vehicle, run once per process and shared by the tests below
// (about 3 s on the host preset; ctest runs each test in its own process, so both run them).
const std::vector<mc::WorldRun>& twenty(mc::Vehicle v) {
  static std::vector<mc::WorldRun> runs[2];
  auto& r = runs[v == mc::Vehicle::Uav ? 0 : 1];
  if (r.empty()) {
    for (std::uint64_t seed = 1; seed <= 20; ++seed) r.push_back(mc::run_world(v, seed));
  }
  return r;
}

// Every failure is classified, and consistently with the oracle; most worlds succeed.
void expect_classified(mc::Vehicle v) {
  int ok = 0;
  for (const mc::WorldRun& w : twenty(v)) {
    ok += w.success ? 1 : 0;
    if (w.success) {
      EXPECT_TRUE(w.failure.empty());
      EXPECT_TRUE(w.oracle_path) << "seed " << w.seed << ": arrived where the oracle finds no path";
    } else {
      EXPECT_EQ(w.failure, w.oracle_path ? "planner_failed" : "no_path_exists") << "seed " << w.seed;
    }
  }
  EXPECT_GE(ok, 10) << "fewer than half of 20 worlds succeeded";
}

TEST(MonteCarlo, TwentyWorldsEachAreClassified) {
  expect_classified(mc::Vehicle::Uav);
  expect_classified(mc::Vehicle::Car);
}

// The goal: zero collisions (bench_monte_carlo checks 1000 worlds each; this is the first 20,
// which hold worlds where a UAV and a car once touched obstacles: UAV seed 5, car 8, 9, 10).
TEST(MonteCarlo, ZeroCollisionsOverTwentyWorldsEach) {
  for (const mc::Vehicle v : {mc::Vehicle::Uav, mc::Vehicle::Car}) {
    for (const mc::WorldRun& w : twenty(v)) {
      EXPECT_EQ(w.collisions, 0) << (v == mc::Vehicle::Uav ? "uav" : "car") << " seed " << w.seed << ": "
                                 << w.outcome;
    }
  }
}

// Car world 519: without route guidance, greedy Cell A* sweeps to and fro in front of a gap for
// the whole 90 s; the visit memory (planner.visit_weight, default 0.2) makes the swept cells
// dearer and it gets through. The shipped profile's route guidance leads it through the gap
// with or without the visit memory.
TEST(MonteCarlo, TheCarsVisitMemoryEndsTheSweepInWorld519) {
  cella::sim::Scenario s = cella::sim::parse_scenario(mc::world_yaml(mc::Vehicle::Car, 519), "car_519.yaml");
  EXPECT_GT(s.planner.visit_weight, 0.0);
  const cella::sim::RunResult guided = cella::sim::run_scenario(s, 519, cella::sim::RunOptions{});
  s.planner.route_guidance = false;
  const cella::sim::RunResult with = cella::sim::run_scenario(s, 519, cella::sim::RunOptions{});
  s.planner.visit_weight = 0.0;
  const cella::sim::RunResult without = cella::sim::run_scenario(s, 519, cella::sim::RunOptions{});
  s.planner.route_guidance = true;
  const cella::sim::RunResult without_guided = cella::sim::run_scenario(s, 519, cella::sim::RunOptions{});
  EXPECT_TRUE(with.success) << with.outcome;
  EXPECT_EQ(with.collisions, 0);
  EXPECT_FALSE(without.success) << "world 519 no longer shows the sweep: pick another";
  EXPECT_TRUE(guided.success) << guided.outcome;
  EXPECT_TRUE(without_guided.success) << without_guided.outcome;
  EXPECT_EQ(guided.collisions + without_guided.collisions, 0);
}

const mc::Scan& geb079() {
  static const mc::Scan scan = [] {
    for (const mc::Scan& s : mc::shipped_scans(std::string(CELLA_SHARED_DIR) + "/datasets/octomap"))
      if (s.name == "geb079") return s;
    return mc::Scan{};
  }();
  return scan;
}

// The search on the scan: a drawn pair is reachable, no shorter than the straight line; a goal
// inside a wall of the scan, or above its roof where the scan saw nothing, is not.
TEST(ScanMonteCarlo, TheReachabilitySearchRejectsAGoalInAWallOrInUnseenSpace) {
  const cella::sim::OctreeLayer layer(geb079().file, cella::sim::Vec3d::Zero());
  const mc::ScanPair pair = mc::scan_pair(geb079(), layer, 1);
  EXPECT_TRUE(geb079().indoor);
  EXPECT_GE(pair.reference_m, (pair.goal - pair.start).norm() - 0.4);
  cella::sim::Bounds box;
  box.grow(pair.start.cwiseMin(pair.goal) - cella::sim::Vec3d(8, 8, 3));
  box.grow(pair.start.cwiseMax(pair.goal) + cella::sim::Vec3d(8, 8, 4));
  const mc::ScanReach reach(layer, box, 0.2, mc::scan_inflation(), 2.2);
  const auto len = reach.path_length(pair.start, pair.goal);
  ASSERT_TRUE(len.has_value());
  EXPECT_NEAR(*len, pair.reference_m, 1e-9);
  // A goal in the first wall level from the start: a voxel's depth past the ray's hit.
  const cella::sim::Vec3d d = (pair.goal - pair.start).normalized();
  const auto wall = layer.raycast(pair.start, cella::sim::Vec3d(d.x(), d.y(), 0).normalized(), 30.0);
  ASSERT_TRUE(wall.has_value());
  const cella::sim::Vec3d in_wall =
      pair.start + (*wall + 0.5 * layer.resolution()) * cella::sim::Vec3d(d.x(), d.y(), 0).normalized();
  EXPECT_TRUE(layer.occupied_at(in_wall));
  EXPECT_FALSE(reach.path_length(pair.start, in_wall).has_value());
  // Above the roof: the scan never saw it, and it is above the flight band.
  const cella::sim::Vec3d above = pair.start + cella::sim::Vec3d(0, 0, 3.5);
  EXPECT_FALSE(reach.open(above));
  EXPECT_FALSE(reach.path_length(pair.start, above).has_value());
}

// Flights over an indoor scan arrive without touching it, as bench_monte_carlo --scans flies them.
TEST(ScanMonteCarlo, ThreeFlightsOverAnIndoorScanArriveWithoutCollisions) {
  const cella::sim::OctreeLayer layer(geb079().file, cella::sim::Vec3d::Zero());
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const mc::ScanFlight f = mc::run_scan_flight(geb079(), layer, seed);
    EXPECT_EQ(f.profile, "tx2_uav");
    EXPECT_TRUE(f.success) << "geb079 seed " << seed << ": " << f.outcome << " " << f.failure;
    EXPECT_EQ(f.collisions, 0) << "geb079 seed " << seed;
    EXPECT_GT(f.min_clearance_m, 0.0) << "geb079 seed " << seed;
    EXPECT_GT(f.pair.reference_m, 2.5);
  }
  // The pair and the flight replay from the seed.
  EXPECT_EQ(mc::scan_yaml(geb079(), mc::scan_pair(geb079(), layer, 2), 2),
            mc::scan_yaml(geb079(), mc::scan_pair(geb079(), layer, 2), 2));
}

}  // namespace
