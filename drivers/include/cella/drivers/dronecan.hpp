// DroneCAN (UAVCAN v0) over classic CAN: bit-exact DSDL serialization (libcanard's
// canardEncodeScalar bit order), single- and multi-frame transfers with the transfer CRC
// seeded by the data type signature, a bounded reassembler with per-session toggle and
// transfer-id checks, the data types cella sends (esc.RawCommand, actuator.ArrayCommand,
// NodeStatus) and reads (esc.Status), and a GetNodeInfo server (NodeInfoServer) so that the
// DroneCAN GUI tool and ArduPilot's node verification can identify the node. No heap: every
// buffer has a compile-time capacity.
#pragma once

#include <cstddef>
#include <cstdint>

#include "cella/drivers/crc16.hpp"
#include "cella/port/can_bus.hpp"
#include "cella/port/clock.hpp"
#include "cella/static_vector.hpp"

namespace cella::drivers::dronecan {

// ---- scalars ---------------------------------------------------------------------------

/// IEEE half precision, round to nearest even, overflow to infinity. O(1).
std::uint16_t float_to_half(float v);
/// O(1), exact.
float half_to_float(std::uint16_t h);

/// Writes DSDL fields into a caller buffer, MSB-first within each byte, values wider than 8
/// bits split little-endian byte by byte (canardEncodeScalar's order). O(bits) per call.
class BitWriter {
 public:
  BitWriter(std::uint8_t* buf, std::size_t cap_bytes) : buf_(buf), cap_bits_(cap_bytes * 8u) {}
  /// Writes the low `bits` (1..64) of v; false (nothing written) when it would overflow.
  bool write(std::uint64_t v, unsigned bits);
  [[nodiscard]] std::size_t bit_length() const { return bits_; }
  /// Whole bytes used; the padding bits of the last one are zero.
  [[nodiscard]] std::size_t byte_length() const { return (bits_ + 7u) / 8u; }

 private:
  std::uint8_t* buf_;
  std::size_t cap_bits_;
  std::size_t bits_ = 0;
};

/// Reads what BitWriter writes. Reads past the end give zero bits and set overrun().
/// O(bits) per read.
class BitReader {
 public:
  BitReader(const std::uint8_t* buf, std::size_t len_bytes) : buf_(buf), len_bits_(len_bytes * 8u) {}
  std::uint64_t read_unsigned(unsigned bits);
  std::int64_t read_signed(unsigned bits);
  [[nodiscard]] std::size_t remaining_bits() const { return pos_ < len_bits_ ? len_bits_ - pos_ : 0u; }
  [[nodiscard]] bool overrun() const { return overrun_; }

 private:
  const std::uint8_t* buf_;
  std::size_t len_bits_;
  std::size_t pos_ = 0;
  bool overrun_ = false;
};

// ---- transport ---------------------------------------------------------------------------

enum class TransferKind : std::uint8_t { Message, Request, Response };

constexpr std::uint8_t kPriorityHigh = 8;
constexpr std::uint8_t kPriorityMedium = 16;
constexpr std::uint8_t kPriorityLow = 24;

/// The 29-bit id and addressing of one transfer.
struct TransferMeta {
  TransferKind kind = TransferKind::Message;
  std::uint16_t data_type_id = 0;  ///< message: 16 bits; service: 8 bits
  std::uint8_t priority = kPriorityMedium;
  std::uint8_t source_node_id = 0;  ///< 1..127
  std::uint8_t dest_node_id = 0;    ///< services only
  std::uint8_t transfer_id = 0;     ///< 0..31
};

/// The 29-bit CAN id of a transfer. O(1).
std::uint32_t can_id(const TransferMeta& meta);

/// CRC-16/CCITT-FALSE over the 8 signature bytes, little-endian: the transfer CRC's start. O(1).
std::uint16_t signature_seed(std::uint64_t data_type_signature);

/// Splits one transfer into frames: one frame (payload <= 7 bytes) or CRC + 7-byte chunks,
/// toggle starting at 0. Returns the number of frames, 0 if `cap` frames cannot hold it or
/// meta is out of range. O(n).
std::size_t encode_transfer(const TransferMeta& meta, std::uint64_t data_type_signature,
                            const std::uint8_t* payload, std::size_t n, port::CanFrame* frames,
                            std::size_t cap);

/// Frames needed for an n-byte payload.
constexpr std::size_t frames_for(std::size_t n) {
  return n <= 7 ? 1 : (n + 2 + 6) / 7;
}

/// One data type a receiver accepts.
struct DataTypeEntry {
  TransferKind kind;
  std::uint16_t data_type_id;
  std::uint64_t signature;
  std::uint16_t max_payload;  ///< bytes, from the DSDL's max bit length
};

struct ReceiverCounters {
  std::uint32_t frames = 0;
  std::uint32_t transfers = 0;
  std::uint32_t not_for_us = 0;       ///< standard id, service for another node
  std::uint32_t unknown_type = 0;     ///< a data type not in the table
  std::uint32_t malformed = 0;        ///< dlc 0, toggle 1 in a start frame, multi-frame start without CRC
  std::uint32_t missed_start = 0;     ///< a continuation with no session (or another transfer id)
  std::uint32_t toggle_errors = 0;    ///< a repeated / out-of-order frame, ignored
  std::uint32_t crc_errors = 0;       ///< transfer CRC mismatch, transfer dropped
  std::uint32_t overflow = 0;         ///< longer than the type's max_payload, transfer dropped
  std::uint32_t no_free_session = 0;  ///< every session slot busy with a fresh transfer
  std::uint32_t timed_out = 0;        ///< sessions replaced after kSessionTimeoutUs of silence
};

/// A completed transfer.
template <std::size_t MaxPayload>
struct Transfer {
  TransferMeta meta;
  std::uint16_t len = 0;
  std::uint8_t payload[MaxPayload] = {};
};

enum class Accept : std::uint8_t { Incomplete, Complete, Rejected };

/// Reassembles transfers of the data types in a caller-owned table. `Sessions` multi-frame
/// transfers can be in flight at once. accept() is O(dlc + Sessions), plus O(len) for the
/// CRC on the last frame; never allocates.
template <std::size_t MaxPayload, std::size_t Sessions>
class TransferReceiver {
 public:
  static constexpr port::Micros kSessionTimeoutUs = 2000000;  // the spec's transfer timeout
  TransferReceiver(const DataTypeEntry* types, std::size_t n_types, std::uint8_t local_node_id)
      : types_(types), n_types_(n_types), local_node_id_(local_node_id) {}

  Accept accept(const port::CanFrame& frame, port::Micros now, Transfer<MaxPayload>& out);
  [[nodiscard]] const ReceiverCounters& counters() const { return counters_; }

 private:
  struct Session {
    bool used = false;
    TransferMeta meta;
    bool next_toggle = false;
    std::uint16_t crc = 0;  // the sender's CRC from the first frame
    std::uint16_t len = 0;
    std::uint16_t max_len = 0;
    std::uint64_t signature = 0;
    port::Micros last_frame = 0;
    std::uint8_t buf[MaxPayload] = {};
  };
  const DataTypeEntry* types_;
  std::size_t n_types_;
  std::uint8_t local_node_id_;
  Session sessions_[Sessions];
  ReceiverCounters counters_;
};

/// One subject this node sends: its data type and its own transfer-id counter.
struct Publication {
  TransferKind kind = TransferKind::Message;
  std::uint16_t data_type_id = 0;
  std::uint64_t signature = 0;
  std::uint8_t priority = kPriorityMedium;
  std::uint8_t dest_node_id = 0;
  std::uint8_t next_transfer_id = 0;
  /// Encodes the next transfer of this subject and advances the transfer id (mod 32).
  /// Returns the frame count, 0 on failure (the transfer id is then not used). O(n).
  std::size_t encode(std::uint8_t source_node_id, const std::uint8_t* payload, std::size_t n,
                     port::CanFrame* frames, std::size_t cap);
};

// ---- data types ------------------------------------------------------------------------
// encode() writes into a caller buffer and returns the byte count (0 on a bad value or a
// short buffer); decode() reads a reassembled payload. Both O(payload), no state.

struct RawCommand {
  static constexpr std::uint16_t kId = 1030;
  static constexpr std::uint64_t kSignature = 0x217F5C87D7EC951Dull;
  static constexpr std::size_t kMaxCmds = 20;
  static constexpr std::size_t kMaxPayload = 36;  // 285 bits
  static constexpr std::int16_t kMin = -8192, kMax = 8191;
  StaticVector<std::int16_t, kMaxCmds> cmd;
  /// Tail array optimisation: no length prefix. Returns bytes, 0 if a value is out of range.
  std::size_t encode(std::uint8_t* out, std::size_t cap) const;
  static bool decode(const std::uint8_t* in, std::size_t n, RawCommand& out);
};

struct ActuatorCommand {
  static constexpr std::uint8_t kUnitless = 0, kPosition = 1, kForce = 2, kSpeed = 3, kPwm = 4;
  std::uint8_t actuator_id = 0;
  std::uint8_t command_type = kUnitless;
  float command_value = 0;  ///< sent as float16
};

struct ArrayCommand {
  static constexpr std::uint16_t kId = 1010;
  static constexpr std::uint64_t kSignature = 0xD8A7486238EC3AF3ull;
  static constexpr std::size_t kMaxCommands = 15;
  static constexpr std::size_t kMaxPayload = 61;  // 484 bits
  StaticVector<ActuatorCommand, kMaxCommands> commands;
  /// Returns bytes, 0 when a value is not finite.
  std::size_t encode(std::uint8_t* out, std::size_t cap) const;
  static bool decode(const std::uint8_t* in, std::size_t n, ArrayCommand& out);
};

/// uavcan.protocol.NodeStatus health (uint2).
enum class Health : std::uint8_t { Ok = 0, Warning = 1, Error = 2, Critical = 3 };
/// uavcan.protocol.NodeStatus mode (uint3); 4..6 are reserved.
enum class Mode : std::uint8_t {
  Operational = 0,
  Initialization = 1,
  Maintenance = 2,
  SoftwareUpdate = 3,
  Offline = 7
};

/// The worse of two health values. O(1).
constexpr Health worse(Health a, Health b) {
  return static_cast<std::uint8_t>(a) >= static_cast<std::uint8_t>(b) ? a : b;
}

struct NodeStatus {
  static constexpr std::uint16_t kId = 341;
  static constexpr std::uint64_t kSignature = 0x0F0868D0C1A7C6F1ull;
  static constexpr std::size_t kMaxPayload = 7;
  static constexpr std::uint8_t kHealthOk = 0, kModeOperational = 0, kModeInitialization = 1;
  std::uint32_t uptime_sec = 0;
  std::uint8_t health = kHealthOk;       ///< 2 bits
  std::uint8_t mode = kModeOperational;  ///< 3 bits
  std::uint8_t sub_mode = 0;             ///< 3 bits
  std::uint16_t vendor_specific_status_code = 0;
  std::size_t encode(std::uint8_t* out, std::size_t cap) const;
  static bool decode(const std::uint8_t* in, std::size_t n, NodeStatus& out);
};

struct EscStatus {
  static constexpr std::uint16_t kId = 1034;
  static constexpr std::uint64_t kSignature = 0xA9AF28AEA2FBB254ull;
  static constexpr std::size_t kMaxPayload = 14;  // 110 bits
  std::uint32_t error_count = 0;
  float voltage = 0;                  ///< V
  float current = 0;                  ///< A
  float temperature = 0;              ///< K
  std::int32_t rpm = 0;               ///< int18
  std::uint8_t power_rating_pct = 0;  ///< 7 bits
  std::uint8_t esc_index = 0;         ///< 5 bits
  std::size_t encode(std::uint8_t* out, std::size_t cap) const;
  /// False when fewer than 110 bits arrived.
  static bool decode(const std::uint8_t* in, std::size_t n, EscStatus& out);
};

/// uavcan.protocol.param.GetSet request by index with an empty value and no name (reads a
/// parameter). 2 bytes. Returns bytes, 0 if cap < 2 or index > 8191.
std::size_t encode_param_getset_read(std::uint16_t index, std::uint8_t* out, std::size_t cap);
constexpr std::uint16_t kGetNodeInfoId = 1;
constexpr std::uint64_t kGetNodeInfoSignature = 0xEE468A8121C46A9Eull;

/// uavcan.protocol.SoftwareVersion.
struct SoftwareVersion {
  static constexpr std::uint8_t kFlagVcsCommit = 1, kFlagImageCrc = 2;
  std::uint8_t major = 0;
  std::uint8_t minor = 0;
  std::uint8_t optional_field_flags = 0;  ///< which of vcs_commit / image_crc are set
  std::uint32_t vcs_commit = 0;
  std::uint64_t image_crc = 0;
};

/// uavcan.protocol.HardwareVersion. The certificate of authenticity is always sent empty.
struct HardwareVersion {
  std::uint8_t major = 0;
  std::uint8_t minor = 0;
  std::uint8_t unique_id[16] = {};  ///< all zero means "undefined" (DSDL)
};

/// uavcan.protocol.GetNodeInfo response (service 1; the request is empty). Every field is
/// byte-aligned: NodeStatus (7 bytes), SoftwareVersion major, minor, optional_field_flags,
/// u32 vcs_commit, u64 image_crc (15), HardwareVersion major, minor, unique_id[16], the
/// certificate's uint8 length (0) (19), then name without a length prefix (the last field:
/// tail array optimisation).
struct GetNodeInfoResponse {
  static constexpr std::uint16_t kId = kGetNodeInfoId;
  static constexpr std::uint64_t kSignature = kGetNodeInfoSignature;
  static constexpr std::size_t kMaxName = 80;
  static constexpr std::size_t kFixedBytes = 7 + 15 + 19;
  static constexpr std::size_t kMaxPayload = kFixedBytes + kMaxName;  // 121 with an empty certificate
  NodeStatus status;
  SoftwareVersion software_version;
  HardwareVersion hardware_version;
  char name[kMaxName] = {};  ///< not terminated; name_len bytes
  std::uint8_t name_len = 0;
  /// Copies a valid node name (valid_node_name); false and unchanged otherwise. O(80).
  bool set_name(const char* text);
  /// Returns bytes (41 + name_len), 0 when the name is invalid, a status field is out of range
  /// or cap is short. O(kMaxPayload).
  std::size_t encode(std::uint8_t* out, std::size_t cap) const;
};

/// A DSDL node name: 1..80 characters of a-z, 0-9, '.', '-', '_' (a reversed domain name,
/// e.g. "org.cella.planner"). Null is invalid. O(80).
bool valid_node_name(const char* text);

/// The addressing of the response to `request` from `local_node_id`: same data type and
/// priority, destination = the requester, the request's transfer id echoed. O(1).
TransferMeta response_meta(const TransferMeta& request, std::uint8_t local_node_id);

/// Answers GetNodeInfo requests with a fixed identity and the caller's current NodeStatus.
/// The response (up to frames_for(121) = 18 frames) is held here and handed to the bus by
/// flush(), which resumes where a full transmit queue stopped it; a request that arrives while
/// a response is still going out is counted and dropped (the requester asks again).
class NodeInfoServer {
 public:
  static constexpr std::size_t kMaxFrames = frames_for(GetNodeInfoResponse::kMaxPayload);
  /// The receiver table entry for the (empty) request.
  static constexpr DataTypeEntry kRequestType{TransferKind::Request, kGetNodeInfoId, kGetNodeInfoSignature,
                                              0};

  struct Counters {
    std::uint32_t requests = 0;   ///< GetNodeInfo requests to this node
    std::uint32_t responses = 0;  ///< responses whose every frame the bus took
    std::uint32_t busy = 0;       ///< requests dropped while a response was still going out
    std::uint32_t tx_failed = 0;  ///< responses abandoned because the bus refused a frame for good
  };

  /// `identity`'s status is ignored: each response carries the status given to accept().
  NodeInfoServer(const GetNodeInfoResponse& identity, std::uint8_t local_node_id)
      : info_(identity), local_node_id_(local_node_id) {}

  /// Takes a completed transfer. A GetNodeInfo request to this node is encoded into the
  /// pending response; anything else is ignored (false). Cost: O(121) bytes encoded plus the
  /// transfer CRC over them, no heap.
  bool accept(const TransferMeta& transfer, const NodeStatus& status);
  /// Sends pending response frames until the bus refuses one. WouldBlock keeps the rest for
  /// the next call; any other refusal abandons the response. O(kMaxFrames).
  void flush(port::CanBus& bus);
  [[nodiscard]] bool pending() const { return next_ < count_; }
  [[nodiscard]] const Counters& counters() const { return counters_; }

 private:
  GetNodeInfoResponse info_;
  std::uint8_t local_node_id_;
  port::CanFrame frames_[kMaxFrames];
  std::size_t count_ = 0;
  std::size_t next_ = 0;
  Counters counters_;
};
constexpr std::uint16_t kParamGetSetId = 11;
constexpr std::uint64_t kParamGetSetSignature = 0xA7B622F939D1A4D5ull;

// ---- template implementation -----------------------------------------------------------

template <std::size_t MaxPayload, std::size_t Sessions>
Accept TransferReceiver<MaxPayload, Sessions>::accept(const port::CanFrame& frame, port::Micros now,
                                                      Transfer<MaxPayload>& out) {
  ++counters_.frames;
  if (!frame.extended || !frame.valid()) {
    ++counters_.not_for_us;
    return Accept::Rejected;
  }
  if (frame.dlc == 0) {
    ++counters_.malformed;
    return Accept::Rejected;
  }
  TransferMeta meta;
  const std::uint32_t id = frame.id;
  meta.priority = static_cast<std::uint8_t>((id >> 24) & 0x1Fu);
  meta.source_node_id = static_cast<std::uint8_t>(id & 0x7Fu);
  if ((id & 0x80u) != 0) {
    meta.kind = ((id >> 15) & 1u) ? TransferKind::Request : TransferKind::Response;
    meta.data_type_id = static_cast<std::uint16_t>((id >> 16) & 0xFFu);
    meta.dest_node_id = static_cast<std::uint8_t>((id >> 8) & 0x7Fu);
    if (meta.dest_node_id != local_node_id_) {
      ++counters_.not_for_us;
      return Accept::Rejected;
    }
  } else {
    meta.kind = TransferKind::Message;
    meta.data_type_id =
        static_cast<std::uint16_t>(meta.source_node_id == 0 ? (id >> 8) & 0x3u : (id >> 8) & 0xFFFFu);
  }
  const DataTypeEntry* type = nullptr;
  for (std::size_t i = 0; i < n_types_; ++i) {
    if (types_[i].kind == meta.kind && types_[i].data_type_id == meta.data_type_id) type = &types_[i];
  }
  if (type == nullptr) {
    ++counters_.unknown_type;
    return Accept::Rejected;
  }
  const std::uint16_t max_len =
      type->max_payload < MaxPayload ? type->max_payload : static_cast<std::uint16_t>(MaxPayload);
  const std::uint8_t tail = frame.data[frame.dlc - 1u];
  const bool sot = (tail & 0x80u) != 0, eot = (tail & 0x40u) != 0, toggle = (tail & 0x20u) != 0;
  meta.transfer_id = static_cast<std::uint8_t>(tail & 0x1Fu);
  const std::size_t data_len = frame.dlc - 1u;

  Session* s = nullptr;
  for (Session& c : sessions_) {
    if (c.used && c.meta.kind == meta.kind && c.meta.data_type_id == meta.data_type_id &&
        c.meta.source_node_id == meta.source_node_id) {
      s = &c;
    }
  }
  if (s != nullptr && now - s->last_frame > kSessionTimeoutUs) {
    s->used = false;
    ++counters_.timed_out;
    s = nullptr;
  }

  if (sot && eot) {
    if (toggle) {
      ++counters_.malformed;
      return Accept::Rejected;
    }
    if (data_len > max_len) {
      ++counters_.overflow;
      return Accept::Rejected;
    }
    if (s != nullptr) s->used = false;  // a new transfer supersedes an unfinished one
    out.meta = meta;
    out.len = static_cast<std::uint16_t>(data_len);
    for (std::size_t i = 0; i < data_len; ++i) out.payload[i] = frame.data[i];
    ++counters_.transfers;
    return Accept::Complete;
  }
  if (sot) {
    if (toggle || data_len < 3) {
      ++counters_.malformed;
      return Accept::Rejected;
    }
    if (s == nullptr) {
      for (Session& c : sessions_) {
        if (!c.used) {
          s = &c;
          break;
        }
        if (now - c.last_frame > kSessionTimeoutUs) {
          ++counters_.timed_out;
          s = &c;
          break;
        }
      }
    }
    if (s == nullptr) {
      ++counters_.no_free_session;
      return Accept::Rejected;
    }
    s->used = true;
    s->meta = meta;
    s->next_toggle = true;
    s->crc = static_cast<std::uint16_t>(frame.data[0] | (frame.data[1] << 8));
    s->len = 0;
    s->max_len = max_len;
    s->signature = type->signature;
    s->last_frame = now;
    for (std::size_t i = 2; i < data_len; ++i) s->buf[s->len++] = frame.data[i];
    return Accept::Incomplete;
  }
  if (s == nullptr || s->meta.transfer_id != meta.transfer_id) {
    ++counters_.missed_start;
    return Accept::Rejected;
  }
  if (toggle != s->next_toggle) {
    ++counters_.toggle_errors;
    return Accept::Rejected;
  }
  if (s->len + data_len > s->max_len) {
    ++counters_.overflow;
    s->used = false;
    return Accept::Rejected;
  }
  for (std::size_t i = 0; i < data_len; ++i) s->buf[s->len++] = frame.data[i];
  s->next_toggle = !s->next_toggle;
  s->last_frame = now;
  if (!eot) return Accept::Incomplete;
  s->used = false;
  const std::uint16_t crc = crc16_ccitt_false(s->buf, s->len, signature_seed(s->signature));
  if (crc != s->crc) {
    ++counters_.crc_errors;
    return Accept::Rejected;
  }
  out.meta = s->meta;
  out.len = s->len;
  for (std::size_t i = 0; i < s->len; ++i) out.payload[i] = s->buf[i];
  ++counters_.transfers;
  return Accept::Complete;
}

}  // namespace cella::drivers::dronecan
