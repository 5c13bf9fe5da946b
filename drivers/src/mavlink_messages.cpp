#include "cella/drivers/mavlink_messages.hpp"

namespace cella::drivers::mavlink {

namespace {
template <class M>
constexpr MessageInfo info_of() {
  return MessageInfo{M::kId, M::kCrcExtra, M::kMaxLen};
}
constexpr MessageInfo kMessages[] = {
    info_of<Heartbeat>(),
    info_of<SetMode>(),
    info_of<Attitude>(),
    info_of<LocalPositionNed>(),
    info_of<CommandLong>(),
    info_of<CommandAck>(),
    info_of<SetPositionTargetLocalNed>(),
    info_of<PositionTargetLocalNed>(),
    info_of<ObstacleDistance>(),
    info_of<Odometry>(),
    info_of<Timesync>(),
    info_of<Statustext>(),
    info_of<MissionCurrent>(),
    info_of<MissionRequestList>(),
    info_of<MissionCount>(),
    info_of<MissionItemReached>(),
    info_of<MissionAck>(),
    info_of<GpsGlobalOrigin>(),
    info_of<MissionRequestInt>(),
    info_of<MissionItemInt>(),
    info_of<CommandInt>(),
    info_of<HomePosition>(),
};

}  // namespace

const MessageInfo* find_message_info(std::uint32_t msgid) {
  for (const MessageInfo& m : kMessages) {
    if (m.msgid == msgid) return &m;
  }
  return nullptr;
}

}  // namespace cella::drivers::mavlink
