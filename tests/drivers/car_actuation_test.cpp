// The car's actuation on a recording CAN bus: rates, values on the wire (decoded with our
// vector-tested decoders), neutral on a stale command, refusals, telemetry in.
#include <gtest/gtest.h>

#include <limits>
#include <memory>

#include "alloc_guard.hpp"
#include "cella/drivers/byte_order.hpp"
#include "cella/drivers/car_actuation.hpp"
#include "test_doubles.hpp"

namespace {

using namespace cella::drivers;
namespace dc = cella::drivers::dronecan;
using cella::port::CanFrame;

struct CarRig {
  std::unique_ptr<cella::test::RecordingCanBus> bus = std::make_unique<cella::test::RecordingCanBus>();
  cella::test::ManualClock clock;
  std::unique_ptr<CarActuation> car;
  explicit CarRig(const CarActuationConfig& cfg) { car = std::make_unique<CarActuation>(*bus, clock, cfg); }
  void run_for(cella::port::Micros us, cella::port::Micros step = 5000) {
    const auto end = clock.now + us;
    while (clock.now < end) {
      {
        cella::test::AllocationGuard guard("CarActuation::poll");
        car->poll();
      }
      clock.now += step;
    }
  }
  // Reassembles every DroneCAN transfer of type `dtid` that was sent.
  template <class M>
  std::vector<M> sent_transfers() const {
    static const dc::DataTypeEntry types[] = {
        {dc::TransferKind::Message, M::kId, M::kSignature, static_cast<std::uint16_t>(M::kMaxPayload)}};
    dc::TransferReceiver<64, 2> rx(types, 1, 99);
    dc::Transfer<64> t;
    std::vector<M> out;
    for (std::size_t i = 0; i < bus->sent_count; ++i) {
      if (rx.accept(bus->sent[i], 0, t) == dc::Accept::Complete) {
        M m;
        EXPECT_TRUE(M::decode(t.payload, t.len, m));
        out.push_back(m);
      }
    }
    return out;
  }
  std::vector<CanFrame> vesc_frames(std::uint32_t packet, std::uint8_t id) const {
    std::vector<CanFrame> out;
    for (std::size_t i = 0; i < bus->sent_count; ++i) {
      if (bus->sent[i].id == ((packet << 8) | id)) out.push_back(bus->sent[i]);
    }
    return out;
  }
};

TEST(CarActuation, VescDriveAndDroneCanSteeringStreamAt50Hz) {
  CarActuationConfig cfg;
  cfg.vesc_controller_id = 42;
  cfg.vesc_max_duty = 0.4f;
  CarRig rig(cfg);
  ASSERT_EQ(rig.car->command(0.5f, -0.25f), ActuationError::None);
  for (int i = 0; i < 200; ++i) {  // the caller refreshes every 5 ms for 1 s
    rig.car->command(0.5f, -0.25f);
    rig.run_for(5000);
  }
  const auto duty = rig.vesc_frames(0, 42);
  EXPECT_GE(duty.size(), 50u);  // 50 Hz for 1 s
  EXPECT_LE(duty.size(), 51u);
  for (const CanFrame& f : duty) {
    EXPECT_TRUE(f.extended);
    EXPECT_EQ(f.dlc, 4);
    EXPECT_EQ(cella::drivers::get_i32_be(f.data), 20000);  // 0.5 * 0.4 duty * 1e5
  }
  const auto steer = rig.sent_transfers<dc::ArrayCommand>();
  EXPECT_EQ(steer.size(), duty.size());
  for (const auto& s : steer) {
    ASSERT_EQ(s.commands.size(), 1u);
    EXPECT_EQ(s.commands[0].command_type, dc::ActuatorCommand::kUnitless);
    EXPECT_EQ(s.commands[0].command_value, -0.25f);
  }
  const auto status = rig.sent_transfers<dc::NodeStatus>();
  EXPECT_EQ(status.size(), 1u);  // t = 0 only, the next is due at t = 1 s
  EXPECT_EQ(rig.car->counters().tx_failed, 0u);
}

TEST(CarActuation, StaleCommandBecomesNeutralAndTheStreamGoesOn) {
  CarActuationConfig cfg;
  cfg.vesc_mode = VescDriveMode::Current;
  cfg.vesc_max_current_a = 10.0f;
  CarRig rig(cfg);
  rig.car->command(1.0f, 0.5f);
  rig.run_for(3000000);  // nobody refreshes the command
  const auto cur = rig.vesc_frames(1, 1);
  ASSERT_GE(cur.size(), 149u);  // 50 Hz for 3 s, never a gap near the VESC's 1 s timeout
  EXPECT_EQ(cella::drivers::get_i32_be(cur.front().data), 10000);  // 10 A while fresh
  EXPECT_EQ(cella::drivers::get_i32_be(cur.back().data), 0);       // then zero current (coast)
  EXPECT_GT(rig.car->counters().neutral_periods, 130u);
  const auto steer = rig.sent_transfers<dc::ArrayCommand>();
  EXPECT_EQ(steer.back().commands[0].command_value, 0.0f);
  EXPECT_EQ(rig.sent_transfers<dc::NodeStatus>().size(), 3u);
  EXPECT_EQ(rig.sent_transfers<dc::NodeStatus>().back().uptime_sec, 2u);
}

TEST(CarActuation, RefusesNaNAndOutOfRangeAndKeepsTheLastCommand) {
  CarActuationConfig cfg;
  CarRig rig(cfg);
  ASSERT_EQ(rig.car->command(0.25f, 0.0f), ActuationError::None);
  {
    cella::test::AllocationGuard guard("command");
    EXPECT_EQ(rig.car->command(std::numeric_limits<float>::quiet_NaN(), 0.0f), ActuationError::NotFinite);
    EXPECT_EQ(rig.car->command(0.0f, std::numeric_limits<float>::infinity()), ActuationError::NotFinite);
    EXPECT_EQ(rig.car->command(1.5f, 0.0f), ActuationError::OutOfRange);
  }
  rig.run_for(10000);
  const auto duty = rig.vesc_frames(0, 1);
  ASSERT_FALSE(duty.empty());
  EXPECT_EQ(cella::drivers::get_i32_be(duty.back().data), 7500);  // 0.25 * 0.3 * 1e5
  EXPECT_EQ(rig.car->counters().commands_rejected, 3u);
}

TEST(CarActuation, BadConfigurationSendsNothing) {
  CarActuationConfig cfg;
  cfg.command_period_us = 100000;  // 10 Hz: too slow for the VESC keep-alive policy
  CarRig rig(cfg);
  EXPECT_EQ(rig.car->config_error(), ActuationError::BadConfig);
  EXPECT_EQ(rig.car->command(0.1f, 0.1f), ActuationError::BadConfig);
  rig.run_for(100000);
  EXPECT_EQ(rig.bus->sent_count, 0u);
}

TEST(CarActuation, DroneCanForBoth) {
  CarActuationConfig cfg;
  cfg.drive = DriveBackend::DroneCanEsc;
  cfg.esc_index = 2;
  cfg.steering_actuator_id = 3;
  CarRig rig(cfg);
  rig.car->command(0.5f, -1.0f);
  rig.run_for(100000);
  const auto raw = rig.sent_transfers<dc::RawCommand>();
  ASSERT_GE(raw.size(), 5u);
  ASSERT_EQ(raw[0].cmd.size(), 3u);
  EXPECT_EQ(raw[0].cmd[0], 0);
  EXPECT_EQ(raw[0].cmd[1], 0);
  EXPECT_EQ(raw[0].cmd[2], 4096);  // 0.5 * 8191 = 4095.5, nearest with ties away from zero
  const auto steer = rig.sent_transfers<dc::ArrayCommand>();
  EXPECT_EQ(steer[0].commands[0].actuator_id, 3u);
  EXPECT_EQ(steer[0].commands[0].command_value, -1.0f);
  // Transfer ids advance per subject.
  std::vector<std::uint8_t> tids;
  for (std::size_t i = 0; i < rig.bus->sent_count; ++i) {
    const CanFrame& f = rig.bus->sent[i];
    if (((f.id >> 8) & 0xFFFF) == dc::RawCommand::kId) tids.push_back(f.data[f.dlc - 1] & 0x1F);
  }
  for (std::size_t i = 1; i < tids.size(); ++i) EXPECT_EQ(tids[i], (tids[i - 1] + 1) % 32);
}

TEST(CarActuation, ReadsTelemetry) {
  CarActuationConfig cfg;
  cfg.vesc_controller_id = 7;
  CarRig rig(cfg);
  CanFrame st;  // STATUS 1 of controller 7: 12000 ERPM, 5.5 A, duty 0.5 (vector bytes)
  st.extended = true, st.id = 0x907, st.dlc = 8;
  const std::uint8_t d[8] = {0x00, 0x00, 0x2e, 0xe0, 0x00, 0x37, 0x01, 0xf4};
  std::copy(d, d + 8, st.data);
  rig.bus->inject(st);
  CanFrame other = st;
  other.id = 0x908;  // another controller: ignored
  rig.bus->inject(other);
  rig.run_for(10000);
  EXPECT_EQ(rig.car->counters().vesc_status_received, 1u);
  EXPECT_EQ(rig.car->vesc_telemetry().latest.erpm, 12000.0f);
  EXPECT_FLOAT_EQ(rig.car->vesc_telemetry().latest.current_a, 5.5f);
}

TEST(CarActuation, ReadsEscStatusOverDroneCan) {
  CarActuationConfig cfg;
  cfg.drive = DriveBackend::DroneCanEsc;
  cfg.esc_index = 1;
  CarRig rig(cfg);
  dc::EscStatus s;
  s.voltage = 16.0f, s.current = -2.5f, s.temperature = 300.0f, s.rpm = -12345, s.esc_index = 1;
  std::uint8_t payload[16];
  const std::size_t n = s.encode(payload, sizeof payload);
  dc::Publication pub{dc::TransferKind::Message, dc::EscStatus::kId, dc::EscStatus::kSignature};
  CanFrame frames[4];
  const std::size_t k = pub.encode(20, payload, n, frames, 4);
  ASSERT_EQ(k, 3u);
  for (std::size_t i = 0; i < k; ++i) rig.bus->inject(frames[i]);
  rig.run_for(10000);
  EXPECT_EQ(rig.car->counters().esc_status_received, 1u);
  EXPECT_EQ(rig.car->esc_status().rpm, -12345);
  EXPECT_EQ(rig.car->esc_status().voltage, 16.0f);
}

TEST(CarActuation, RefusedFrameDropsTheRestOfTheTransfer) {
  CarActuationConfig cfg;
  cfg.drive = DriveBackend::DroneCanEsc;
  cfg.esc_index = 7;  // 8 channels: a 3-frame RawCommand
  CarRig rig(cfg);
  rig.bus->refuse_after(1);
  rig.car->command(0.1f, 0.1f);
  rig.run_for(5000);
  EXPECT_EQ(rig.bus->sent_count, 1u);
  EXPECT_GE(rig.car->counters().tx_failed, 1u);
}

}  // namespace
