// The companion's mission client (mission download, progress, go-to) on an OffboardLink,
// against the simulated autopilot's mission service (host_sim's SimMission): items in order,
// retries over a lossy link, refusals answered with the right MAV_MISSION_RESULT, ArduPilot's
// home item, global items projected around the origin, and the ground station's go-to.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "alloc_guard.hpp"
#include "cella/drivers/mission_client.hpp"
#include "cella/drivers/offboard_link.hpp"
#include "cella/sim/sim_mission.hpp"
#include "test_doubles.hpp"

namespace {

using namespace cella::drivers;
namespace mav = cella::drivers::mavlink;
using cella::Vec3;
using cella::port::Micros;
using cella::sim::SimMission;

constexpr double kPi = 3.14159265358979323846;

// An autopilot that sends HEARTBEAT and runs the mission service; frames from the ground
// station (sysid 255) are forwarded to the companion as an autopilot's router does.
struct Autopilot {
  cella::port::SerialStream& serial;
  std::uint8_t kind;  // MAV_AUTOPILOT
  SimMission mission;
  mav::Parser parser;
  std::uint8_t seq = 0;
  Micros next_hb = 0;
  std::vector<mav::CommandAck> acks_seen;  // COMMAND_ACKs the companion sent (to anyone)

  void write(const std::uint8_t* buf, std::size_t n) {
    std::size_t off = 0;
    while (off < n) off += serial.write(buf + off, n - off).bytes;
  }
  template <class M>
  void send_as(std::uint8_t sysid, std::uint8_t compid, const M& m) {
    mav::FrameHeader h;
    h.seq = seq++;
    h.sysid = sysid;
    h.compid = compid;
    std::uint8_t buf[mav::kMaxFrameLen];
    write(buf, mav::encode_message(h, m, buf, sizeof buf));
  }
  template <class M>
  void send(const M& m) {
    send_as(1, 1, m);
  }
  void step(Micros now) {
    std::uint8_t in[4096];
    const auto io = serial.read(in, sizeof in);
    parser.push(in, io.bytes, [&](const mav::Frame& f, mav::ParseResult r) {
      if (r != mav::ParseResult::Frame) return;
      mav::CommandAck a;
      if (mav::decode_message(f, a)) acks_seen.push_back(a);
      mission.handle(f, [&](const auto& m) { send(m); });
    });
    if (now >= next_hb) {
      mav::Heartbeat hb;
      hb.type = 2;  // quadrotor
      hb.autopilot = kind;
      hb.system_status = mav::kMavStateActive;
      send(hb);
      next_hb = now + 1000000;
    }
  }
};

struct Rig {
  cella::test::ByteChannel<> up, down;  // up: companion -> autopilot
  cella::test::SerialEnd link_end{down, up}, ap_end{up, down};
  cella::test::ManualClock clock;
  std::unique_ptr<OffboardLink> link;
  std::unique_ptr<MissionClient> client;
  Autopilot ap{ap_end, mav::kMavAutopilotPx4, {}, {}, 0, 0, {}};

  explicit Rig(std::uint8_t kind = mav::kMavAutopilotPx4) {
    ap.kind = kind;
    OffboardConfig cfg;
    cfg.profile = kind == mav::kMavAutopilotPx4 ? AutopilotProfile::Px4 : AutopilotProfile::ArduCopter;
    link = std::make_unique<OffboardLink>(link_end, clock, cfg);
    client = std::make_unique<MissionClient>(*link, clock);
    EXPECT_EQ(client->configure(MissionClientConfig{}), MissionClientError::None);
    link->add_frame_sink(client.get());
    run_for(1500000);  // the first heartbeat
  }
  void run_for(Micros us) {
    const Micros end = clock.now + us;
    while (clock.now < end) {
      clock.now += 10000;
      ap.step(clock.now);
      cella::test::AllocationGuard guard("OffboardLink::poll + MissionClient::poll");
      link->poll();
      client->poll();
    }
  }
  // Downloads and returns the waypoints; fails the test when no mission comes.
  std::vector<Vec3> download(MissionClient::End* end = nullptr, Micros wait = 3000000) {
    EXPECT_EQ(client->download(), MissionClientError::None);
    run_for(wait);
    Vec3 wp[MissionClient::kMaxWaypoints];
    std::size_t n = 0;
    MissionClient::End e = MissionClient::End::None;
    if (!client->take_mission(wp, n, e)) return {};
    if (end != nullptr) *end = e;
    return std::vector<Vec3>(wp, wp + n);
  }
};

std::vector<Vec3> three() {
  return {Vec3(1.5f, 2.25f, 3.0f), Vec3(-4.0f, 5.0f, 2.5f), Vec3(7.0f, -8.125f, 1.0f)};
}

TEST(MissionClient, DownloadsTheWaypointsInOrder) {
  Rig rig;
  rig.ap.mission.items = SimMission::local_ned_waypoints(three());
  const auto wp = rig.download();
  ASSERT_EQ(wp.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_LT((wp[i] - three()[i]).norm(), 1e-4f) << i;
  EXPECT_EQ(rig.ap.mission.list_requests, 1u);
  EXPECT_EQ(rig.ap.mission.item_requests, 3u);
  EXPECT_EQ(rig.ap.mission.last_ack, static_cast<int>(mav::MissionResult::Accepted));
  EXPECT_EQ(rig.client->state(), MissionDownloadState::Done);
  EXPECT_EQ(rig.client->counters().retries, 0u);
  // Handed out once.
  Vec3 again[MissionClient::kMaxWaypoints];
  std::size_t n = 0;
  MissionClient::End e{};
  EXPECT_FALSE(rig.client->take_mission(again, n, e));
}

TEST(MissionClient, AsksAgainForLostAnswers) {
  Rig rig;
  rig.ap.mission.items = SimMission::local_ned_waypoints(three());
  rig.ap.mission.drop_answers = 3;  // the count and two items
  const auto wp = rig.download(nullptr, 6000000);
  ASSERT_EQ(wp.size(), 3u);
  EXPECT_EQ(rig.client->counters().retries, 3u);
  EXPECT_EQ(rig.ap.mission.list_requests + rig.ap.mission.item_requests, 3u + 1u + 3u);
}

TEST(MissionClient, GivesUpAfterMaxAttempts) {
  Rig rig;
  rig.ap.mission.items = SimMission::local_ned_waypoints(three());
  rig.ap.mission.drop_answers = 1000;
  EXPECT_TRUE(rig.download(nullptr, 8000000).empty());
  EXPECT_EQ(rig.client->state(), MissionDownloadState::Failed);
  EXPECT_EQ(rig.client->error(), MissionClientError::Timeout);
  EXPECT_EQ(rig.ap.mission.list_requests, 5u);  // max_attempts
  // A new download may start after a failure.
  rig.ap.mission.drop_answers = 0;
  EXPECT_EQ(rig.download().size(), 3u);
}

TEST(MissionClient, RefusesAMissionLargerThanItHolds) {
  Rig rig;
  std::vector<Vec3> many(MissionClient::kMaxItems + 1, Vec3(1, 1, 2));
  rig.ap.mission.items = SimMission::local_ned_waypoints(many);
  EXPECT_TRUE(rig.download().empty());
  EXPECT_EQ(rig.client->error(), MissionClientError::TooManyItems);
  EXPECT_EQ(rig.ap.mission.last_ack, static_cast<int>(mav::MissionResult::NoSpace));
  EXPECT_EQ(rig.ap.mission.item_requests, 0u);
}

TEST(MissionClient, ANonFiniteItemIsRefusedAndTheMissionKept) {
  Rig rig;
  rig.ap.mission.items = SimMission::local_ned_waypoints(three());
  ASSERT_EQ(rig.download().size(), 3u);
  rig.client->set_current(1);
  rig.ap.mission.items[1].z = std::nanf("");
  EXPECT_TRUE(rig.download().empty());
  EXPECT_EQ(rig.client->error(), MissionClientError::InvalidItem);
  EXPECT_EQ(rig.ap.mission.last_ack, static_cast<int>(mav::MissionResult::Invalid));
  // The mission being flown is unchanged: progress still names its item 1.
  rig.run_for(1500000);
  ASSERT_FALSE(rig.ap.mission.current.empty());
  EXPECT_EQ(rig.ap.mission.current.back(), 1u);
}

TEST(MissionClient, SkipsCommandsAndTakesTheEndFromTheLastItem) {
  Rig rig;
  auto items = SimMission::local_ned_waypoints(three());
  mav::MissionItemInt takeoff;
  takeoff.command = 22;  // NAV_TAKEOFF
  takeoff.frame = mav::kFrameLocalNed;
  takeoff.z = -2.0f;
  mav::MissionItemInt land;
  land.command = mav::kCmdNavLand;
  land.frame = mav::kFrameLocalNed;
  items.insert(items.begin(), takeoff);
  items.push_back(land);
  rig.ap.mission.items = items;
  MissionClient::End end = MissionClient::End::None;
  const auto wp = rig.download(&end);
  ASSERT_EQ(wp.size(), 3u);
  EXPECT_EQ(end, MissionClient::End::Land);
  EXPECT_EQ(rig.client->counters().items_skipped, 2u);
  // Progress reports the autopilot's item numbers: waypoint 0 is item 1 after the take-off.
  rig.client->reached(0);
  rig.client->set_current(1);
  rig.run_for(1200000);
  ASSERT_EQ(rig.ap.mission.reached.size(), 1u);
  EXPECT_EQ(rig.ap.mission.reached[0], 1u);
  ASSERT_FALSE(rig.ap.mission.current.empty());
  EXPECT_EQ(rig.ap.mission.current.back(), 2u);
}

TEST(MissionClient, ArduPilotsItemZeroIsHomeNotAWaypoint) {
  Rig rig(mav::kMavAutopilotArdupilotmega);
  auto items = SimMission::local_ned_waypoints({Vec3(0, 0, 0), Vec3(3, 4, 2), Vec3(6, 8, 2)});
  rig.ap.mission.items = items;
  const auto wp = rig.download();
  ASSERT_EQ(wp.size(), 2u);
  EXPECT_LT((wp[0] - Vec3(3, 4, 2)).norm(), 1e-4f);
}

TEST(MissionClient, ProjectsGlobalItemsAroundTheOrigin) {
  Rig rig;
  // PX4 SITL's default origin; home 0.5 m above it in the local frame.
  const double lat0 = 47.397742, lon0 = 8.545594;
  rig.ap.mission.has_origin = true;
  rig.ap.mission.origin.latitude = static_cast<std::int32_t>(std::lround(lat0 * 1e7));
  rig.ap.mission.origin.longitude = static_cast<std::int32_t>(std::lround(lon0 * 1e7));
  rig.ap.mission.origin.altitude = 488000;
  rig.ap.mission.has_home = true;
  rig.ap.mission.home.z = -0.5f;
  mav::MissionItemInt a;
  a.command = mav::kCmdNavWaypoint;
  a.frame = mav::kFrameGlobalRelativeAltInt;
  a.x = rig.ap.mission.origin.latitude + 1000;  // 1e-4 degrees north
  a.y = rig.ap.mission.origin.longitude;
  a.z = 3.0f;
  mav::MissionItemInt b = a;
  b.frame = mav::kFrameGlobalInt;
  b.x = rig.ap.mission.origin.latitude;
  b.y = rig.ap.mission.origin.longitude + 1000;  // 1e-4 degrees east
  b.z = 490.0f;                                  // AMSL
  rig.ap.mission.items = {a, b};
  const auto wp = rig.download();
  ASSERT_EQ(wp.size(), 2u);
  EXPECT_GE(rig.ap.mission.message_requests, 2u);  // origin and home were asked for
  // Small offsets on a sphere of 6,371 km: a meridian arc north, a parallel arc east.
  const double arc = 1e-4 * kPi / 180.0 * 6371000.0;
  EXPECT_NEAR(wp[0].y(), arc, 0.01);
  EXPECT_NEAR(wp[0].x(), 0.0, 0.01);
  EXPECT_NEAR(wp[0].z(), 3.5, 1e-4);
  EXPECT_NEAR(wp[1].x(), arc * std::cos(lat0 * kPi / 180.0), 0.01);
  EXPECT_NEAR(wp[1].y(), 0.0, 0.01);
  EXPECT_NEAR(wp[1].z(), 2.0, 1e-3);
}

TEST(MissionClient, AGlobalItemWithoutAnOriginFails) {
  Rig rig;
  mav::MissionItemInt a;
  a.command = mav::kCmdNavWaypoint;
  a.frame = mav::kFrameGlobalInt;
  a.x = 473977420;
  a.y = 85455940;
  rig.ap.mission.items = {a};
  EXPECT_TRUE(rig.download(nullptr, 8000000).empty());
  EXPECT_EQ(rig.client->error(), MissionClientError::Timeout);
  EXPECT_FALSE(rig.client->origin_known());
  EXPECT_GE(rig.ap.mission.message_requests, 5u);
}

TEST(MissionClient, AnUnknownFrameIsRefused) {
  Rig rig;
  auto items = SimMission::local_ned_waypoints(three());
  items[2].frame = mav::kFrameBodyNed;
  rig.ap.mission.items = items;
  EXPECT_TRUE(rig.download().empty());
  EXPECT_EQ(rig.client->error(), MissionClientError::UnsupportedFrame);
  EXPECT_EQ(rig.ap.mission.last_ack, static_cast<int>(mav::MissionResult::UnsupportedFrame));
}

TEST(MissionClient, TakesAGroundStationsGoTo) {
  Rig rig;
  const Vec3 dest(12.5f, -3.25f, 2.0f);
  rig.ap.send_as(255, 190, SimMission::goto_command(1, 191, dest));
  rig.run_for(50000);
  Vec3 got;
  ASSERT_TRUE(rig.client->take_goto(got));
  EXPECT_LT((got - dest).norm(), 1e-4f);
  EXPECT_FALSE(rig.client->take_goto(got));
  // Answered to the ground station.
  rig.run_for(50000);
  ASSERT_EQ(rig.ap.acks_seen.size(), 1u);
  EXPECT_EQ(rig.ap.acks_seen[0].command, mav::kCmdDoReposition);
  EXPECT_EQ(rig.ap.acks_seen[0].result, static_cast<std::uint8_t>(mav::MavResult::Accepted));
  EXPECT_EQ(rig.ap.acks_seen[0].target_system, 255u);

  // Another component's command is not ours; a NaN altitude is denied and changes nothing.
  rig.ap.send_as(255, 190, SimMission::goto_command(1, 1, Vec3(1, 1, 1)));
  auto bad = SimMission::goto_command(1, 191, Vec3(1, 1, 1));
  bad.z = std::nanf("");
  rig.ap.send_as(255, 190, bad);
  rig.run_for(100000);
  EXPECT_FALSE(rig.client->take_goto(got));
  ASSERT_EQ(rig.ap.acks_seen.size(), 2u);
  EXPECT_EQ(rig.ap.acks_seen[1].result, static_cast<std::uint8_t>(mav::MavResult::Denied));
  EXPECT_EQ(rig.client->counters().goto_accepted, 1u);
  EXPECT_EQ(rig.client->counters().goto_refused, 1u);

  // A position target addressed to the companion is a go-to as well (NED in, ENU out).
  mav::SetPositionTargetLocalNed t;
  t.target_system = 1;
  t.target_component = 191;
  t.x = 4.0f, t.y = 5.0f, t.z = -1.5f;
  t.type_mask = 0x0DF8;  // position only
  rig.ap.send_as(255, 190, t);
  rig.run_for(50000);
  ASSERT_TRUE(rig.client->take_goto(got));
  EXPECT_LT((got - Vec3(5.0f, 4.0f, 1.5f)).norm(), 1e-6f);
}

TEST(MissionClient, RefusesABadConfigurationAndADownloadWithoutAnAutopilot) {
  cella::test::ByteChannel<> a, b;
  cella::test::SerialEnd end{a, b};
  cella::test::ManualClock clock;
  OffboardLink link(end, clock, OffboardConfig{});
  MissionClient client(link, clock);
  MissionClientConfig bad;
  bad.max_attempts = 0;
  EXPECT_EQ(client.configure(bad), MissionClientError::BadConfig);
  EXPECT_EQ(client.download(), MissionClientError::NoAutopilot);
  EXPECT_EQ(client.state(), MissionDownloadState::Idle);
}

}  // namespace
