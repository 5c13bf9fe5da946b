// The parts of the firmware's built-in scenario (port/cortex_m/firmware/include/cella/firmware):
// the box world's ray cast, the range fan, the MAVLink setpoint encoding, and the whole flight
// without a single allocation. Also checks that its world and tuning are the wall scenario of
// tests/planner (scenario.hpp), not a look-alike.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "alloc_guard.hpp"
#include "cella/firmware/box_world.hpp"
#include "cella/firmware/setpoint_stream.hpp"
#include "cella/firmware/wall_flight.hpp"
#include "scenario.hpp"

namespace {

using cella::Vec3;
using cella::firmware::WallFlight;
namespace mav = cella::drivers::mavlink;

TEST(BoxWorld, CastHitsTheNearFaceAndMissesBesideIt) {
  cella::firmware::BoxWorld<2> w;
  ASSERT_TRUE(w.add_box(Vec3(2.0f, -1.0f, -1.0f), Vec3(3.0f, 1.0f, 1.0f)));
  cella::test::AllocationGuard guard("BoxWorld::cast");
  EXPECT_FLOAT_EQ(w.cast(Vec3::Zero(), Vec3(1.0f, 0.0f, 0.0f), 10.0f), 2.0f);
  EXPECT_FLOAT_EQ(w.cast(Vec3(5.0f, 0.0f, 0.0f), Vec3(-1.0f, 0.0f, 0.0f), 10.0f), 2.0f);
  // Parallel to the x slab, outside it in y: never hits.
  EXPECT_FLOAT_EQ(w.cast(Vec3(0.0f, 1.5f, 0.0f), Vec3(1.0f, 0.0f, 0.0f), 10.0f), 10.0f);
  // Short of the box: max_t.
  EXPECT_FLOAT_EQ(w.cast(Vec3::Zero(), Vec3(1.0f, 0.0f, 0.0f), 1.5f), 1.5f);
  // Inside: 0.
  EXPECT_FLOAT_EQ(w.cast(Vec3(2.5f, 0.0f, 0.0f), Vec3(0.0f, 1.0f, 0.0f), 10.0f), 0.0f);
  // A diagonal ray enters through the corner edge at x = 2, y = 2 * 0.5 = 1.
  const Vec3 d = Vec3(1.0f, 0.5f, 0.0f).normalized();
  EXPECT_NEAR(w.cast(Vec3::Zero(), d, 10.0f), Vec3(2.0f, 1.0f, 0.0f).norm(), 1e-5f);
  EXPECT_TRUE(w.occupied(Vec3(2.5f, 0.5f, 0.5f)));
  EXPECT_FALSE(w.occupied(Vec3(1.9f, 0.0f, 0.0f)));
  EXPECT_FLOAT_EQ(w.clearance(Vec3(0.0f, 0.0f, 0.0f), 5.0f), 2.0f);
  EXPECT_FLOAT_EQ(w.clearance(Vec3(0.0f, 0.0f, 0.0f), 1.0f), 1.0f);
}

TEST(BoxWorld, RefusesBadBoxesAndStaysWithinCapacity) {
  cella::firmware::BoxWorld<1> w;
  EXPECT_FALSE(w.add_box(Vec3(1.0f, 0.0f, 0.0f), Vec3(0.0f, 1.0f, 1.0f)));  // lo > hi in x
  EXPECT_FALSE(w.add_box(Vec3(NAN, 0.0f, 0.0f), Vec3(1.0f, 1.0f, 1.0f)));
  EXPECT_EQ(w.size(), 0u);
  EXPECT_TRUE(w.add_box(Vec3::Zero(), Vec3::Ones()));
  EXPECT_FALSE(w.add_box(Vec3::Zero(), Vec3::Ones()));
  EXPECT_EQ(w.size(), 1u);
}

TEST(RangeFan, UnitRaysHitTheWallWhereItIs) {
  WallFlight::World world;
  WallFlight::build_world(world);
  auto fan = std::make_unique<WallFlight::Fan>();
  fan->configure(4.0f, 1.3f);
  Vec3 pts[WallFlight::Fan::kRays];
  cella::test::AllocationGuard guard("RangeFan::scan");
  ASSERT_EQ(fan->scan(world, WallFlight::start(), pts), WallFlight::Fan::kRays);
  int hits = 0;
  for (const Vec3& p : pts) {
    const float r = (p - WallFlight::start()).norm();
    // A hit lies on the wall's near face (x = 3.3); a miss one metre past the range.
    if (r < 4.0f + 1e-4f) {
      ++hits;
      EXPECT_NEAR(p.x(), 3.3f, 1e-4f);
    } else {
      EXPECT_NEAR(r, 5.0f, 1e-4f);
    }
  }
  // The middle elevation row looks straight ahead: ray 0 (azimuth 0) hits at 3.3 m.
  const std::size_t ahead = (WallFlight::Fan::kRays / 72 / 2) * 72;
  EXPECT_NEAR((pts[ahead] - WallFlight::start()).norm(), 3.3f, 1e-4f);
  EXPECT_GT(hits, 10);
}

// The firmware flies tests/planner's wall scenario: the same wall, start/goal, tuning.
TEST(WallFlight, IsThePlannerTestsWallScenario) {
  auto grid = std::make_unique<cella::test::WallWorld>(cella::test::wall_world_origin(), 0.2f);
  cella::test::add_paper_wall(*grid);
  WallFlight::World world;
  WallFlight::build_world(world);
  int occupied = 0;
  for (int z = 0; z < 25; ++z)
    for (int y = 0; y < 50; ++y)
      for (int x = 0; x < 55; ++x) {
        const Vec3 c = grid->centre(x, y, z);
        const bool truth = grid->truth_at(c) == cella::Occupancy::Occupied;
        occupied += truth ? 1 : 0;
        ASSERT_EQ(world.occupied(c), truth) << "voxel centre " << c.transpose();
      }
  EXPECT_GT(occupied, 0);
  const WallFlight::Stack::Config sc = WallFlight::stack_config();
  const cella::UavNavigatorConfig& a = sc.navigator;
  const cella::UavNavigatorConfig b = cella::test::scenario_uav_config();
  EXPECT_FLOAT_EQ(sc.body_radius + sc.safety_margin, b.search.vehicle_radius);  // the stack's inflation
  EXPECT_EQ(a.search.grid, b.search.grid);
  EXPECT_EQ(a.search.big_step, b.search.big_step);
  EXPECT_EQ(a.search.goal_tolerance, b.search.goal_tolerance);
  EXPECT_EQ(a.max_speed, b.max_speed);
  EXPECT_EQ(a.max_accel, b.max_accel);
  EXPECT_EQ(a.max_yaw_rate, b.max_yaw_rate);
  auto stack = std::make_unique<WallFlight::Stack>();
  ASSERT_EQ(stack->configure(sc, WallFlight::start()), cella::StackError::None);
  EXPECT_TRUE(stack->navigator().config().search.planar);  // the one difference: the MCU map is a 1.6 m slab
  EXPECT_EQ(stack->navigator().config().search.escape_lookahead, 3);
}

TEST(SetpointStream, EncodesNedFramesOurParserReadsBack) {
  cella::firmware::SetpointStream stream(7, 191, 1, 1);
  cella::UavSetpoint sp;
  sp.position = Vec3(1.0f, 2.0f, 3.0f);
  sp.velocity = Vec3(0.5f, -0.25f, 0.0f);
  sp.acceleration = Vec3(0.0f, 0.0f, 0.75f);
  sp.yaw = 0.0f;  // east
  std::uint8_t buf[2 * cella::firmware::SetpointStream::kMaxFrame];
  std::size_t n = 0;
  {
    cella::test::AllocationGuard guard("SetpointStream");
    n += stream.encode_setpoint(sp, 1234u, buf, sizeof buf);
    n += stream.encode_heartbeat(buf + n, sizeof buf - n);
  }
  ASSERT_GT(n, 0u);
  EXPECT_EQ(stream.encode_setpoint(sp, 1u, buf, 4), 0u);  // too small: nothing counted
  EXPECT_EQ(stream.hash().count(), 1u);
  mav::Parser parser;
  int setpoints = 0, heartbeats = 0;
  std::uint8_t last_seq = 255;
  cella::firmware::SetpointHash again;
  parser.push(buf, n, [&](const mav::Frame& f, mav::ParseResult r) {
    ASSERT_EQ(r, mav::ParseResult::Frame);
    EXPECT_EQ(f.sysid, 7);
    EXPECT_EQ(f.seq, static_cast<std::uint8_t>(last_seq + 1u));
    last_seq = f.seq;
    mav::SetPositionTargetLocalNed m;
    if (mav::decode_message(f, m)) {
      ++setpoints;
      EXPECT_EQ(m.time_boot_ms, 1234u);
      EXPECT_FLOAT_EQ(m.x, 2.0f);  // north = ENU y
      EXPECT_FLOAT_EQ(m.y, 1.0f);  // east = ENU x
      EXPECT_FLOAT_EQ(m.z, -3.0f);
      EXPECT_FLOAT_EQ(m.vx, -0.25f);
      EXPECT_FLOAT_EQ(m.vy, 0.5f);
      EXPECT_NEAR(m.yaw, 1.5707963f, 1e-6f);  // east is +90 degrees from north
      EXPECT_FLOAT_EQ(m.afz, -0.75f);         // up = -down
      EXPECT_EQ(m.type_mask, 0x0800u);  // only the yaw rate ignored: position, velocity, acceleration, yaw
      EXPECT_EQ(m.coordinate_frame, mav::kFrameLocalNed);
      again.add(m);
    }
    mav::Heartbeat hb;
    if (mav::decode_message(f, hb)) ++heartbeats;
  });
  EXPECT_EQ(setpoints, 1);
  EXPECT_EQ(heartbeats, 1);
  EXPECT_EQ(again.value(), stream.hash().value());
}

TEST(SetpointHash, SeesEveryBitAndTheOrder) {
  mav::SetPositionTargetLocalNed a, b;
  a.x = 1.0f;
  b.x = std::nextafter(1.0f, 2.0f);
  cella::firmware::SetpointHash ha, hb, hab, hba;
  ha.add(a);
  hb.add(b);
  hab.add(a);
  hab.add(b);
  hba.add(b);
  hba.add(a);
  EXPECT_NE(ha.value(), hb.value());
  EXPECT_NE(hab.value(), hba.value());
}

TEST(WallFlight, ArrivesClearOfTheWallWithoutAllocating) {
  auto flight = std::make_unique<WallFlight>();
  cella::test::AllocationGuard guard("WallFlight");
  ASSERT_TRUE(flight->begin());
  int avoid = 0;
  while (!flight->finished()) {
    const cella::firmware::FlightStep s = flight->step();
    ASSERT_TRUE(cella::all_finite(s.setpoint.position) && cella::all_finite(s.setpoint.velocity));
    if (s.planned && s.mode == cella::PlanMode::Avoid) ++avoid;
  }
  EXPECT_TRUE(flight->arrived());
  EXPECT_LT(flight->steps(), WallFlight::kMaxSteps);
  EXPECT_GT(avoid, 0);  // the wall is really avoided, not flown through
  EXPECT_GE(flight->min_clearance(), 0.3f);
  EXPECT_LT((flight->position() - WallFlight::goal()).norm(), 0.5f);
  EXPECT_GT(flight->map().count(cella::Occupancy::Occupied), 0u);
}

}  // namespace

// The firmware's planner has a compile-time step budget (a step within 50,000 M4
// instructions): no step of the whole flight (escape steps included, when it runs one)
// evaluates more nodes, or makes more map queries than 3 per node plus the step's 7 fixed ones
// plus the navigator's stopping check (kMaxGuardQueries).
TEST(WallFlight, EveryPlanningStepStaysWithinTheNodeBudget) {
  static_assert(WallFlight::Search::kMaxNodesPerStep < WallFlight::Search::kFullStepNodes,
                "the firmware's planner runs on a budget");
  auto flight = std::make_unique<WallFlight>();
  ASSERT_TRUE(flight->begin());
  unsigned max_nodes = 0;
  int escape = 0;
  while (!flight->finished()) {
    const cella::firmware::FlightStep s = flight->step();
    ASSERT_LE(s.nodes_evaluated, WallFlight::Search::kMaxNodesPerStep) << "step " << flight->steps();
    ASSERT_LE(s.map_queries, 3u * s.nodes_evaluated + 7u + WallFlight::Nav::kMaxGuardQueries)
        << "step " << flight->steps();
    max_nodes = s.nodes_evaluated > max_nodes ? s.nodes_evaluated : max_nodes;
    escape += s.mode == cella::PlanMode::Escape ? 1 : 0;
  }
  std::printf("wall flight: %u steps, max nodes %u of %zu, escape steps %d\n", flight->steps(), max_nodes,
              WallFlight::Search::kMaxNodesPerStep, escape);
  EXPECT_TRUE(flight->arrived());
}
