#include "cella/drivers/dronecan.hpp"

#include <cmath>
#include <cstring>

#include "cella/drivers/crc16.hpp"

namespace cella::drivers::dronecan {

std::uint16_t float_to_half(float v) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  const auto sign = static_cast<std::uint16_t>((bits >> 16) & 0x8000u);
  const std::uint32_t exp = (bits >> 23) & 0xFFu;
  std::uint32_t mant = bits & 0x7FFFFFu;
  if (exp == 0xFFu) return static_cast<std::uint16_t>(sign | (mant != 0 ? 0x7E00u : 0x7C00u));
  const int e = static_cast<int>(exp) - 127 + 15;
  if (e >= 31) return static_cast<std::uint16_t>(sign | 0x7C00u);
  if (e <= 0) {
    if (e < -10) return sign;
    mant |= 0x800000u;
    const auto shift = static_cast<unsigned>(14 - e);
    std::uint32_t h = mant >> shift;
    const std::uint32_t rem = mant & ((1u << shift) - 1u), half = 1u << (shift - 1u);
    if (rem > half || (rem == half && (h & 1u) != 0)) ++h;
    return static_cast<std::uint16_t>(sign | h);
  }
  std::uint32_t h = (static_cast<std::uint32_t>(e) << 10) | (mant >> 13);
  const std::uint32_t rem = mant & 0x1FFFu;
  if (rem > 0x1000u || (rem == 0x1000u && (h & 1u) != 0)) ++h;  // a carry into the exponent is right
  return static_cast<std::uint16_t>(sign | h);
}

float half_to_float(std::uint16_t h) {
  const std::uint32_t sign = static_cast<std::uint32_t>(h & 0x8000u) << 16;
  const std::uint32_t exp = (h >> 10) & 0x1Fu, mant = h & 0x3FFu;
  std::uint32_t bits = 0;
  if (exp == 0) {
    const float mag = static_cast<float>(mant) * (1.0f / 16777216.0f);  // 2^-24, exact
    return (h & 0x8000u) ? -mag : mag;
  }
  if (exp == 31) {
    bits = sign | 0x7F800000u | (mant << 13);
  } else {
    bits = sign | ((exp - 15u + 127u) << 23) | (mant << 13);
  }
  float f = 0.0f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

bool BitWriter::write(std::uint64_t v, unsigned bits) {
  if (bits == 0 || bits > 64 || bits_ + bits > cap_bits_) return false;
  for (unsigned done = 0; done < bits;) {
    const unsigned chunk = bits - done >= 8u ? 8u : bits - done;
    const auto byte = static_cast<std::uint8_t>((v >> done) & ((1u << chunk) - 1u));
    for (unsigned i = chunk; i-- > 0;) {
      const std::size_t byte_index = bits_ / 8u;
      const auto mask = static_cast<std::uint8_t>(0x80u >> (bits_ % 8u));
      if ((static_cast<unsigned>(byte) >> i) & 1u) {
        buf_[byte_index] = static_cast<std::uint8_t>(buf_[byte_index] | mask);
      } else {
        buf_[byte_index] = static_cast<std::uint8_t>(buf_[byte_index] & ~mask);
      }
      ++bits_;
    }
    done += chunk;
  }
  return true;
}

std::uint64_t BitReader::read_unsigned(unsigned bits) {
  std::uint64_t v = 0;
  for (unsigned done = 0; done < bits && done < 64;) {
    const unsigned chunk = bits - done >= 8u ? 8u : bits - done;
    std::uint64_t byte = 0;
    for (unsigned i = 0; i < chunk; ++i) {
      unsigned bit = 0;
      if (pos_ < len_bits_) {
        bit = (static_cast<unsigned>(buf_[pos_ / 8u]) >> static_cast<unsigned>(7u - pos_ % 8u)) & 1u;
      } else {
        overrun_ = true;
      }
      ++pos_;
      byte = (byte << 1) | bit;
    }
    v |= byte << done;
    done += chunk;
  }
  return v;
}

std::int64_t BitReader::read_signed(unsigned bits) {
  const std::uint64_t u = read_unsigned(bits);
  if (bits == 0 || bits >= 64) return static_cast<std::int64_t>(u);
  const std::uint64_t sign = 1ull << (bits - 1u);
  return static_cast<std::int64_t>((u ^ sign) - sign);
}

std::uint32_t can_id(const TransferMeta& m) {
  const std::uint32_t prio = static_cast<std::uint32_t>(m.priority & 0x1Fu) << 24;
  if (m.kind == TransferKind::Message) {
    return prio | (static_cast<std::uint32_t>(m.data_type_id) << 8) | (m.source_node_id & 0x7Fu);
  }
  const std::uint32_t req = m.kind == TransferKind::Request ? 1u : 0u;
  return prio | (static_cast<std::uint32_t>(m.data_type_id & 0xFFu) << 16) | (req << 15) |
         (static_cast<std::uint32_t>(m.dest_node_id & 0x7Fu) << 8) | 0x80u | (m.source_node_id & 0x7Fu);
}

std::uint16_t signature_seed(std::uint64_t data_type_signature) {
  std::uint8_t b[8];
  for (unsigned i = 0; i < 8; ++i) b[i] = static_cast<std::uint8_t>(data_type_signature >> (8u * i));
  return crc16_ccitt_false(b, sizeof b);
}

std::size_t encode_transfer(const TransferMeta& meta, std::uint64_t data_type_signature,
                            const std::uint8_t* payload, std::size_t n, port::CanFrame* frames,
                            std::size_t cap) {
  const bool service = meta.kind != TransferKind::Message;
  if (meta.priority > 31 || meta.transfer_id > 31 || meta.source_node_id == 0 || meta.source_node_id > 127)
    return 0;
  if (service && (meta.data_type_id > 255 || meta.dest_node_id == 0 || meta.dest_node_id > 127)) return 0;
  const std::size_t count = frames_for(n);
  if (count > cap) return 0;
  const std::uint32_t id = can_id(meta);
  if (count == 1) {
    port::CanFrame& f = frames[0];
    f = port::CanFrame{};
    f.id = id;
    f.extended = true;
    if (n > 0) std::memcpy(f.data, payload, n);
    f.data[n] = static_cast<std::uint8_t>(0xC0u | meta.transfer_id);
    f.dlc = static_cast<std::uint8_t>(n + 1);
    return 1;
  }
  const std::uint16_t crc = crc16_ccitt_false(payload, n, signature_seed(data_type_signature));
  // The stream is [crc lo, crc hi, payload...], cut into 7-byte chunks.
  const std::size_t total = n + 2;
  bool toggle = false;
  for (std::size_t k = 0, offset = 0; k < count; ++k) {
    port::CanFrame& f = frames[k];
    f = port::CanFrame{};
    f.id = id;
    f.extended = true;
    const std::size_t chunk = total - offset < 7 ? total - offset : 7;
    for (std::size_t i = 0; i < chunk; ++i) {
      const std::size_t s = offset + i;
      f.data[i] = s == 0   ? static_cast<std::uint8_t>(crc)
                  : s == 1 ? static_cast<std::uint8_t>(crc >> 8)
                           : payload[s - 2];
    }
    std::uint8_t tail = static_cast<std::uint8_t>(meta.transfer_id | (toggle ? 0x20u : 0u));
    if (k == 0) tail = static_cast<std::uint8_t>(tail | 0x80u);
    if (k + 1 == count) tail = static_cast<std::uint8_t>(tail | 0x40u);
    f.data[chunk] = tail;
    f.dlc = static_cast<std::uint8_t>(chunk + 1);
    offset += chunk;
    toggle = !toggle;
  }
  return count;
}

std::size_t Publication::encode(std::uint8_t source_node_id, const std::uint8_t* payload, std::size_t n,
                                port::CanFrame* frames, std::size_t cap) {
  TransferMeta meta;
  meta.kind = kind;
  meta.data_type_id = data_type_id;
  meta.priority = priority;
  meta.source_node_id = source_node_id;
  meta.dest_node_id = dest_node_id;
  meta.transfer_id = next_transfer_id;
  const std::size_t count = encode_transfer(meta, signature, payload, n, frames, cap);
  if (count > 0) next_transfer_id = static_cast<std::uint8_t>((next_transfer_id + 1u) & 0x1Fu);
  return count;
}

std::size_t RawCommand::encode(std::uint8_t* out, std::size_t cap) const {
  BitWriter w(out, cap);
  for (std::int16_t c : cmd) {
    if (c < kMin || c > kMax) return 0;
    if (!w.write(static_cast<std::uint64_t>(static_cast<std::uint16_t>(c)) & 0x3FFFu, 14)) return 0;
  }
  return w.byte_length();
}

bool RawCommand::decode(const std::uint8_t* in, std::size_t n, RawCommand& out) {
  if (n > kMaxPayload) return false;
  BitReader r(in, n);
  RawCommand m;
  while (r.remaining_bits() >= 14) {
    if (!m.cmd.push_back(static_cast<std::int16_t>(r.read_signed(14)))) return false;
  }
  out = m;
  return true;
}

std::size_t ArrayCommand::encode(std::uint8_t* out, std::size_t cap) const {
  BitWriter w(out, cap);
  for (const ActuatorCommand& c : commands) {
    if (!std::isfinite(c.command_value)) return 0;
    if (!w.write(c.actuator_id, 8) || !w.write(c.command_type, 8) ||
        !w.write(float_to_half(c.command_value), 16)) {
      return 0;
    }
  }
  return w.byte_length();
}

bool ArrayCommand::decode(const std::uint8_t* in, std::size_t n, ArrayCommand& out) {
  if (n > kMaxPayload) return false;
  BitReader r(in, n);
  ArrayCommand m;
  while (r.remaining_bits() >= 32) {
    ActuatorCommand c;
    c.actuator_id = static_cast<std::uint8_t>(r.read_unsigned(8));
    c.command_type = static_cast<std::uint8_t>(r.read_unsigned(8));
    c.command_value = half_to_float(static_cast<std::uint16_t>(r.read_unsigned(16)));
    if (!m.commands.push_back(c)) return false;
  }
  out = m;
  return true;
}

std::size_t NodeStatus::encode(std::uint8_t* out, std::size_t cap) const {
  BitWriter w(out, cap);
  if (health > 3 || mode > 7 || sub_mode > 7) return 0;
  if (!w.write(uptime_sec, 32) || !w.write(health, 2) || !w.write(mode, 3) || !w.write(sub_mode, 3) ||
      !w.write(vendor_specific_status_code, 16)) {
    return 0;
  }
  return w.byte_length();
}

bool NodeStatus::decode(const std::uint8_t* in, std::size_t n, NodeStatus& out) {
  if (n < kMaxPayload) return false;
  BitReader r(in, n);
  out.uptime_sec = static_cast<std::uint32_t>(r.read_unsigned(32));
  out.health = static_cast<std::uint8_t>(r.read_unsigned(2));
  out.mode = static_cast<std::uint8_t>(r.read_unsigned(3));
  out.sub_mode = static_cast<std::uint8_t>(r.read_unsigned(3));
  out.vendor_specific_status_code = static_cast<std::uint16_t>(r.read_unsigned(16));
  return true;
}

std::size_t EscStatus::encode(std::uint8_t* out, std::size_t cap) const {
  BitWriter w(out, cap);
  if (rpm < -131072 || rpm > 131071 || power_rating_pct > 127 || esc_index > 31) return 0;
  if (!w.write(error_count, 32) || !w.write(float_to_half(voltage), 16) ||
      !w.write(float_to_half(current), 16) || !w.write(float_to_half(temperature), 16) ||
      !w.write(static_cast<std::uint64_t>(static_cast<std::uint32_t>(rpm)) & 0x3FFFFu, 18) ||
      !w.write(power_rating_pct, 7) || !w.write(esc_index, 5)) {
    return 0;
  }
  return w.byte_length();
}

bool EscStatus::decode(const std::uint8_t* in, std::size_t n, EscStatus& out) {
  if (n < kMaxPayload) return false;
  BitReader r(in, n);
  EscStatus m;
  m.error_count = static_cast<std::uint32_t>(r.read_unsigned(32));
  m.voltage = half_to_float(static_cast<std::uint16_t>(r.read_unsigned(16)));
  m.current = half_to_float(static_cast<std::uint16_t>(r.read_unsigned(16)));
  m.temperature = half_to_float(static_cast<std::uint16_t>(r.read_unsigned(16)));
  m.rpm = static_cast<std::int32_t>(r.read_signed(18));
  m.power_rating_pct = static_cast<std::uint8_t>(r.read_unsigned(7));
  m.esc_index = static_cast<std::uint8_t>(r.read_unsigned(5));
  out = m;
  return true;
}

namespace {
bool name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' || c == '-' || c == '_';
}
}  // namespace

bool valid_node_name(const char* text) {
  if (text == nullptr) return false;
  std::size_t n = 0;
  for (; text[n] != '\0'; ++n) {
    if (n == GetNodeInfoResponse::kMaxName) return false;
    if (!name_char(text[n])) return false;
  }
  return n > 0;
}

bool GetNodeInfoResponse::set_name(const char* text) {
  if (!valid_node_name(text)) return false;
  std::size_t n = 0;
  for (; text[n] != '\0'; ++n) name[n] = text[n];
  name_len = static_cast<std::uint8_t>(n);
  return true;
}

std::size_t GetNodeInfoResponse::encode(std::uint8_t* out, std::size_t cap) const {
  if (name_len == 0 || name_len > kMaxName || cap < kFixedBytes + name_len) return 0;
  for (std::size_t i = 0; i < name_len; ++i) {
    if (!name_char(name[i])) return 0;
  }
  if (status.encode(out, cap) != NodeStatus::kMaxPayload) return 0;
  BitWriter w(out + NodeStatus::kMaxPayload, cap - NodeStatus::kMaxPayload);
  const SoftwareVersion& sw = software_version;
  const HardwareVersion& hw = hardware_version;
  bool ok = w.write(sw.major, 8) && w.write(sw.minor, 8) && w.write(sw.optional_field_flags, 8) &&
            w.write(sw.vcs_commit, 32) && w.write(sw.image_crc, 64) && w.write(hw.major, 8) &&
            w.write(hw.minor, 8);
  for (std::uint8_t b : hw.unique_id) ok = ok && w.write(b, 8);
  ok = ok && w.write(0, 8);  // certificate_of_authenticity: uint8[<=255], length prefix 0
  for (std::size_t i = 0; i < name_len; ++i) ok = ok && w.write(static_cast<std::uint8_t>(name[i]), 8);
  return ok ? NodeStatus::kMaxPayload + w.byte_length() : 0;
}

TransferMeta response_meta(const TransferMeta& request, std::uint8_t local_node_id) {
  TransferMeta m;
  m.kind = TransferKind::Response;
  m.data_type_id = request.data_type_id;
  m.priority = request.priority;
  m.source_node_id = local_node_id;
  m.dest_node_id = request.source_node_id;
  m.transfer_id = request.transfer_id;
  return m;
}

bool NodeInfoServer::accept(const TransferMeta& t, const NodeStatus& status) {
  if (t.kind != TransferKind::Request || t.data_type_id != kGetNodeInfoId || t.dest_node_id != local_node_id_)
    return false;
  ++counters_.requests;
  if (pending()) {
    ++counters_.busy;
    return false;
  }
  info_.status = status;
  std::uint8_t payload[GetNodeInfoResponse::kMaxPayload];
  const std::size_t n = info_.encode(payload, sizeof payload);
  count_ = n == 0 ? 0
                  : encode_transfer(response_meta(t, local_node_id_), kGetNodeInfoSignature, payload, n,
                                    frames_, kMaxFrames);
  next_ = 0;
  if (count_ == 0) ++counters_.tx_failed;
  return count_ > 0;
}

void NodeInfoServer::flush(port::CanBus& bus) {
  while (next_ < count_) {
    const port::CanResult r = bus.send(frames_[next_]);
    if (r == port::CanResult::WouldBlock) return;
    if (r != port::CanResult::Ok) {
      ++counters_.tx_failed;  // the requester drops the incomplete transfer and asks again
      next_ = count_ = 0;
      return;
    }
    if (++next_ == count_) {
      ++counters_.responses;
      next_ = count_ = 0;
    }
  }
}

std::size_t encode_param_getset_read(std::uint16_t index, std::uint8_t* out, std::size_t cap) {
  if (index > 8191) return 0;
  BitWriter w(out, cap);
  if (!w.write(index, 13) || !w.write(0, 3)) return 0;  // union tag 0: Value.empty
  return w.byte_length();
}

}  // namespace cella::drivers::dronecan
