// Cortex-M image: the drivers give the same bytes on the MCU (soft double on the M4, FPU
// float, little-endian ARM) as the golden vectors, which are copied here as data because the
// image cannot read the JSON files (names refer to shared/protocol-vectors/*.json).
#include <cstring>

#include "cella/drivers/byte_order.hpp"
#include "cella/drivers/car_actuation.hpp"
#include "cella/drivers/crc16.hpp"
#include "cella/drivers/dronecan.hpp"
#include "cella/drivers/mavlink_messages.hpp"
#include "cella/drivers/vesc.hpp"
#include "mcu_check.hpp"
#include "test_doubles.hpp"

namespace {

namespace mav = cella::drivers::mavlink;
namespace dc = cella::drivers::dronecan;
namespace vesc = cella::drivers::vesc;

std::size_t from_hex(const char* h, std::uint8_t* out) {
  std::size_t n = 0;
  auto nib = [](char c) { return static_cast<std::uint8_t>(c <= '9' ? c - '0' : c - 'a' + 10); };
  for (; h[0] && h[1]; h += 2) out[n++] = static_cast<std::uint8_t>((nib(h[0]) << 4) | nib(h[1]));
  return n;
}
bool same(const std::uint8_t* a, std::size_t na, const char* hex) {
  std::uint8_t b[300];
  const std::size_t nb = from_hex(hex, b);
  return na == nb && std::memcmp(a, b, na) == 0;
}

cella::test::RecordingCanBus g_bus;  // large: static storage, not the stack

void mavlink_vectors() {
  const std::uint8_t digits[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  MCU_CHECK(cella::drivers::crc16_mcrf4xx(digits, 9) == 0x6F91);
  MCU_CHECK(cella::drivers::crc16_ccitt_false(digits, 9) == 0x29B1);
  MCU_CHECK(cella::drivers::crc16_xmodem(digits, 9) == 0x31C3);

  std::uint8_t out[mav::kMaxFrameLen];
  mav::FrameHeader h;
  h.seq = 1;
  mav::SetPositionTargetLocalNed sp;  // set_position_target_local_ned_pos_yaw
  sp.time_boot_ms = 123456, sp.target_system = 1, sp.target_component = 1, sp.coordinate_frame = 1;
  sp.type_mask = 2552, sp.x = 1.5f, sp.y = -2.25f, sp.z = -3.0f, sp.yaw = 0.5f;
  std::size_t n = mav::encode_message(h, sp, out, sizeof out);
  MCU_CHECK(
      same(out, n,
           "fd3500000101bf54000040e201000000c03f000010c0000040c000000000000000000000000000000000000000000000"
           "00000000003f00000000f8090101011d85"));
  mav::Parser parser;
  mav::Frame f;
  MCU_CHECK(parser.feed(out, n) == n);
  MCU_CHECK(parser.next(f) == mav::ParseResult::Frame);
  mav::SetPositionTargetLocalNed back;
  MCU_CHECK(mav::decode_message(f, back) && back.y == -2.25f && back.type_mask == 2552);

  h.seq = 39, h.sysid = 1, h.compid = 1;
  mav::CommandAck ack;  // command_ack_truncated
  ack.command = 400;
  n = mav::encode_message(h, ack, out, sizeof out);
  MCU_CHECK(same(out, n, "fd0200002701014d000090017b46"));

  h.seq = 5, h.compid = 191;
  mav::CommandLong cl;  // command_long_do_set_mode_px4_offboard
  cl.command = 176, cl.target_system = 1, cl.target_component = 1, cl.param[0] = 1.0f, cl.param[1] = 6.0f;
  n = mav::encode_message(h, cl, out, sizeof out);
  MCU_CHECK(same(out, n,
                 "fd2000000501bf4c00000000803f0000c0400000000000000000000000000000000000000000b000010107d6"));
}

void can_vectors() {
  // esc_rawcommand_8ch_multiframe
  dc::RawCommand raw;
  const std::int16_t cmds[] = {100, 200, 300, 400, -100, -200, -300, -400};
  for (std::int16_t c : cmds) (void)raw.cmd.push_back(c);
  std::uint8_t payload[64];
  const std::size_t n = raw.encode(payload, sizeof payload);
  MCU_CHECK(same(payload, n, "64032002c064019cfce3fd4f9c3e"));
  dc::TransferMeta meta;
  meta.data_type_id = dc::RawCommand::kId, meta.priority = 16, meta.source_node_id = 10, meta.transfer_id = 7;
  cella::port::CanFrame frames[4];
  MCU_CHECK(dc::encode_transfer(meta, dc::RawCommand::kSignature, payload, n, frames, 4) == 3);
  MCU_CHECK(frames[0].id == 0x1004060Au && same(frames[0].data, frames[0].dlc, "fdfa64032002c087"));
  MCU_CHECK(same(frames[1].data, frames[1].dlc, "64019cfce3fd4f27"));
  MCU_CHECK(same(frames[2].data, frames[2].dlc, "9c3e47"));
  static const dc::DataTypeEntry types[] = {{dc::TransferKind::Message, dc::RawCommand::kId,
                                             dc::RawCommand::kSignature, dc::RawCommand::kMaxPayload}};
  dc::TransferReceiver<64, 2> rx(types, 1, 1);
  dc::Transfer<64> t;
  MCU_CHECK(rx.accept(frames[0], 0, t) == dc::Accept::Incomplete);
  MCU_CHECK(rx.accept(frames[1], 0, t) == dc::Accept::Incomplete);
  MCU_CHECK(rx.accept(frames[2], 0, t) == dc::Accept::Complete);
  dc::RawCommand got;
  MCU_CHECK(dc::RawCommand::decode(t.payload, t.len, got) && got.cmd.size() == 8 && got.cmd[7] == -400);

  // actuator_arraycommand_steer_throttle payload (float16 -0.75 and 1500)
  dc::ArrayCommand arr;
  (void)arr.commands.push_back(dc::ActuatorCommand{2, 0, -0.75f});
  (void)arr.commands.push_back(dc::ActuatorCommand{3, 4, 1500.0f});
  MCU_CHECK(same(payload, arr.encode(payload, sizeof payload), "020000ba0304dc65"));

  // VESC: the rounding policy on soft double (M4) and hardware double (M7).
  auto fw = vesc::set_current(1, -3.3f, vesc::Rounding::TowardZeroLikeFirmware);
  auto near = vesc::set_current(1, -3.3f, vesc::Rounding::Nearest);
  MCU_CHECK(fw && same(fw.value().data, 4, "fffff31d") && fw.value().id == 0x101u);
  MCU_CHECK(near && same(near.value().data, 4, "fffff31c"));
  auto duty = vesc::set_duty(42, -0.5f);
  MCU_CHECK(duty && duty.value().id == 0x2Au && same(duty.value().data, 4, "ffff3cb0"));
  cella::port::CanFrame st;  // status1_negative_id7
  st.extended = true, st.id = 0x907,
  st.dlc = static_cast<std::uint8_t>(from_hex("fffff448ff86ff83", st.data));
  auto s = vesc::decode_status(st);
  MCU_CHECK(s && s.value().erpm == -3000.0f && s.value().duty == -0.125f && s.value().controller_id == 7);
}

void car_keepalive() {
  cella::test::ManualClock clock;
  cella::drivers::CarActuationConfig cfg;
  cella::drivers::CarActuation car(g_bus, clock, cfg);
  for (int i = 0; i < 200; ++i) {
    car.command(0.5f, 0.25f);
    car.poll();
    clock.now += 5000;
  }
  std::size_t duty = 0;
  for (std::size_t i = 0; i < g_bus.sent_count; ++i) {
    if (g_bus.sent[i].id == 0x001u && cella::drivers::get_i32_be(g_bus.sent[i].data) == 15000) ++duty;
  }
  MCU_CHECK(duty == 50);  // 50 Hz for one second, 0.5 * 0.3 duty
  MCU_CHECK(car.counters().node_status_sent == 1);
}

}  // namespace

int main() {
  cella::board::uart_init();
  cella::board::uart_write("cella drivers on " CELLA_MCU_NAME "\r\n");
  mavlink_vectors();
  can_vectors();
  car_keepalive();
  return cella::mcu_test::finish("mcu_drivers");
}
