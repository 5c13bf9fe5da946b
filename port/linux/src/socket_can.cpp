#include "cella/port/linux/socket_can.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace cella::port::linux_port {
namespace {

// Which error classes to receive: everything that tells the controller's state.
constexpr can_err_mask_t kErrorMask = CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_PROT | CAN_ERR_TRX |
                                      CAN_ERR_ACK | CAN_ERR_BUSOFF | CAN_ERR_BUSERROR | CAN_ERR_RESTARTED;

int interface_index(int fd, const char* name) {
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, name, std::strlen(name) + 1u);  // open() checked the length
  if (ioctl(fd, SIOCGIFINDEX, &ifr) != 0) return -1;
  return ifr.ifr_ifindex;
}

/// 1 up, 0 down, -1 no such interface.
int interface_up(int fd, const char* name) {
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, name, std::strlen(name) + 1u);  // open() checked the length
  if (ioctl(fd, SIOCGIFFLAGS, &ifr) != 0) return -1;
  return (ifr.ifr_flags & IFF_UP) != 0 ? 1 : 0;
}

}  // namespace

CanOpenError SocketCan::open(const char* interface, const CanFilter* filters, std::size_t filter_count) {
  close();
  if (interface == nullptr) return CanOpenError::BadName;
  const std::size_t len = std::strlen(interface);
  if (len == 0u || len > kMaxNameLength) return CanOpenError::BadName;
  if (filter_count > kMaxFilters || (filter_count > 0u && filters == nullptr))
    return CanOpenError::TooManyFilters;
  std::memcpy(name_, interface, len + 1u);
  for (std::size_t i = 0; i < filter_count; ++i) filters_[i] = filters[i];
  filter_count_ = filter_count;
  counters_ = CanCounters{};
  link_ = CanLinkStats{};

  fd_ = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) return CanOpenError::SocketFailed;
  if (interface_index(fd_, name_) < 0) {
    close();
    return CanOpenError::NoSuchDevice;
  }
  if (!bind_socket()) {
    close();
    return CanOpenError::SetupFailed;
  }
  state_ = interface_up(fd_, name_) == 1 ? CanState::ErrorActive : CanState::Down;
  return CanOpenError::None;
}

bool SocketCan::bind_socket() {
  can_filter kernel_filters[kMaxFilters];
  for (std::size_t i = 0; i < filter_count_; ++i) {
    const CanFilter& f = filters_[i];
    kernel_filters[i].can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0u);
    // RTR always in the mask: remote frames never match (CanFrame has no RTR).
    kernel_filters[i].can_mask = (f.mask & CAN_EFF_MASK) | CAN_RTR_FLAG | (f.any_format ? 0u : CAN_EFF_FLAG);
  }
  const socklen_t filter_bytes = static_cast<socklen_t>(filter_count_ * sizeof(can_filter));
  if (filter_count_ > 0u && setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, kernel_filters, filter_bytes) != 0)
    return false;
  const can_err_mask_t err_mask = kErrorMask;
  if (setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) != 0) return false;
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = interface_index(fd_, name_);
  if (addr.can_ifindex < 0) return false;
  return bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
}

void SocketCan::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  state_ = CanState::Down;
}

void SocketCan::went_down() {
  if (state_ != CanState::Down) ++link_.downs;
  state_ = CanState::Down;
}

bool SocketCan::recover() {
  if (name_[0] == '\0') return false;
  // A socket to ask with: ours, or a fresh one if ours is gone.
  int probe = fd_;
  if (probe < 0) probe = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (probe < 0) return false;
  const bool up = interface_up(probe, name_) == 1;
  if (probe != fd_) ::close(probe);
  if (!up) return false;
  // Up again: a fresh socket drops frames from before the outage and re-reads the ifindex.
  if (fd_ >= 0) ::close(fd_);
  fd_ = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) return false;
  if (!bind_socket()) {
    ::close(fd_);
    fd_ = -1;
    return false;
  }
  state_ = CanState::ErrorActive;
  ++link_.reopens;
  return true;
}

void SocketCan::on_error_frame(std::uint32_t can_id, const std::uint8_t* data) {
  ++link_.error_frames;
  ++counters_.errors;
  if ((can_id & CAN_ERR_RESTARTED) != 0u) {
    ++link_.restarts;
    state_ = CanState::ErrorActive;
  }
  if ((can_id & CAN_ERR_CRTL) != 0u) {
    const std::uint8_t crtl = data[1];
    if ((crtl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0u && state_ != CanState::BusOff)
      state_ = CanState::ErrorPassive;
#ifdef CAN_ERR_CRTL_ACTIVE
    if ((crtl & CAN_ERR_CRTL_ACTIVE) != 0u) state_ = CanState::ErrorActive;
#endif
  }
  if ((can_id & CAN_ERR_BUSOFF) != 0u) {
    ++link_.bus_offs;
    state_ = CanState::BusOff;
  }
}

CanResult SocketCan::send(const CanFrame& frame) {
  if (!frame.valid()) return CanResult::InvalidFrame;
  if (state_ == CanState::Down && !recover()) {
    ++counters_.dropped;
    return CanResult::Down;
  }
  if (state_ == CanState::BusOff) {
    ++counters_.dropped;
    return CanResult::BusOff;
  }
  can_frame cf{};
  cf.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0u);
  cf.can_dlc = frame.dlc;
  std::memcpy(cf.data, frame.data, frame.dlc);
  const ssize_t r = ::write(fd_, &cf, sizeof cf);
  if (r == static_cast<ssize_t>(sizeof cf)) {
    ++counters_.sent;
    return CanResult::Ok;
  }
  ++counters_.dropped;
  if (r < 0 && (errno == ENOBUFS || errno == EAGAIN || errno == EWOULDBLOCK)) return CanResult::WouldBlock;
  if (r < 0 && (errno == ENETDOWN || errno == ENODEV || errno == ENXIO)) {
    went_down();
    return CanResult::Down;
  }
  return CanResult::IoError;
}

CanResult SocketCan::receive(CanFrame& out) {
  if (state_ == CanState::Down && !recover()) return CanResult::Down;
  for (int i = 0; i < kMaxReadsPerCall; ++i) {
    can_frame cf{};
    const ssize_t r = ::read(fd_, &cf, sizeof cf);
    if (r < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return CanResult::WouldBlock;
      if (errno == ENETDOWN || errno == ENODEV || errno == ENXIO) {
        went_down();
        return CanResult::Down;
      }
      return CanResult::IoError;
    }
    if (r != static_cast<ssize_t>(sizeof cf) || cf.can_dlc > 8u) {
      ++counters_.dropped;
      continue;
    }
    if ((cf.can_id & CAN_ERR_FLAG) != 0u) {
      on_error_frame(cf.can_id & CAN_ERR_MASK, cf.data);
      continue;
    }
    if ((cf.can_id & CAN_RTR_FLAG) != 0u) {
      ++link_.ignored;
      continue;
    }
    out.extended = (cf.can_id & CAN_EFF_FLAG) != 0u;
    out.id = cf.can_id & (out.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    out.dlc = cf.can_dlc;
    std::memset(out.data, 0, sizeof out.data);
    std::memcpy(out.data, cf.data, cf.can_dlc);
    ++counters_.received;
    return CanResult::Ok;
  }
  return CanResult::WouldBlock;  // only error/remote frames so far: more next call
}

}  // namespace cella::port::linux_port
