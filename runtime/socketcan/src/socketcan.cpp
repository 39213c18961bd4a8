#include "pendant/socketcan/socketcan.hpp"

#include "pendant/rt/clock.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <stdexcept>
#include <utility>

namespace pendant::socketcan {
namespace {

[[noreturn]] void fail(const std::string& iface, const char* what, int err) {
  throw std::runtime_error("socketcan: " + iface + ": " + what + ": " + std::strerror(err));
}

void set_opt(int fd, const std::string& iface, int level, int name, const void* value,
             socklen_t len, const char* what) {
  if (::setsockopt(fd, level, name, value, len) != 0) {
    const int err = errno;
    ::close(fd);
    fail(iface, what, err);
  }
}

}  // namespace

SocketCan SocketCan::open(const std::string& interface, const Options& options) {
  if (interface.empty() || interface.size() >= IFNAMSIZ) {
    throw std::runtime_error("socketcan: interface: '" + interface + "': invalid name");
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) fail(interface, "socket(PF_CAN, CAN_RAW)", errno);

  ifreq ifr{};
  std::memcpy(ifr.ifr_name, interface.c_str(), interface.size() + 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) != 0) {
    const int err = errno;
    ::close(fd);
    fail(interface, "no such CAN interface (SIOCGIFINDEX)", err);
  }

  // Filters: extended data frames only (the EFF and RTR flags are part of the match).
  std::vector<can_filter> filters;
  if (options.filters.empty()) {
    filters.push_back({CAN_EFF_FLAG, CAN_EFF_FLAG | CAN_RTR_FLAG});
  } else {
    for (const Filter& f : options.filters) {
      filters.push_back({(f.id & CAN_EFF_MASK) | CAN_EFF_FLAG,
                         (f.mask & CAN_EFF_MASK) | CAN_EFF_FLAG | CAN_RTR_FLAG});
    }
  }
  set_opt(fd, interface, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
          static_cast<socklen_t>(filters.size() * sizeof(can_filter)), "CAN_RAW_FILTER");
  const can_err_mask_t err_mask = options.receive_error_frames ? CAN_ERR_MASK : 0;
  set_opt(fd, interface, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask,
          "CAN_RAW_ERR_FILTER");
  const int own = options.receive_own_frames ? 1 : 0;
  set_opt(fd, interface, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof own,
          "CAN_RAW_RECV_OWN_MSGS");
  const int on = 1;
  set_opt(fd, interface, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on, "SO_TIMESTAMPNS");
  set_opt(fd, interface, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on, "SO_RXQ_OVFL");
  if (options.send_buffer_bytes > 0) {
    set_opt(fd, interface, SOL_SOCKET, SO_SNDBUF, &options.send_buffer_bytes,
            sizeof options.send_buffer_bytes, "SO_SNDBUF");
  }

  if (options.receive_buffer_bytes > 0) {
    // FORCE lifts the rmem_max cap when privileged; otherwise the capped size is still fine.
    if (::setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &options.receive_buffer_bytes,
                     sizeof options.receive_buffer_bytes) != 0) {
      set_opt(fd, interface, SOL_SOCKET, SO_RCVBUF, &options.receive_buffer_bytes,
              sizeof options.receive_buffer_bytes, "SO_RCVBUF");
    }
  }

  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const int err = errno;
    ::close(fd);
    fail(interface, "bind", err);
  }
  return SocketCan(fd, interface);
}

SocketCan SocketCan::adopt(int fd, std::string name) {
  if (fd < 0) throw std::runtime_error("socketcan: " + name + ": adopt: invalid fd");
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) != 0)
    fail(name, "fcntl(O_NONBLOCK)", errno);
  return SocketCan(fd, std::move(name));
}

SocketCan::SocketCan(SocketCan&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      name_(std::move(other.name_)),
      counters_(other.counters_),
      bus_(other.bus_),
      last_kernel_drops_(other.last_kernel_drops_) {}

SocketCan& SocketCan::operator=(SocketCan&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    name_ = std::move(other.name_);
    counters_ = other.counters_;
    bus_ = other.bus_;
    last_kernel_drops_ = other.last_kernel_drops_;
  }
  return *this;
}

SocketCan::~SocketCan() {
  if (fd_ >= 0) ::close(fd_);
}

SendResult SocketCan::send(const CanFrame& frame) noexcept {
  can_frame f{};
  f.can_id = (frame.id & CAN_EFF_MASK) | CAN_EFF_FLAG;
  f.len = frame.len > 8 ? 8 : frame.len;
  std::memcpy(f.data, frame.data, f.len);
  const ssize_t n = ::send(fd_, &f, sizeof f, MSG_DONTWAIT);
  if (n == static_cast<ssize_t>(sizeof f)) {
    ++counters_.tx_frames;
    return SendResult::kSent;
  }
  if (n < 0 && (errno == ENOBUFS || errno == EAGAIN)) {
    ++counters_.tx_dropped;
    return SendResult::kDropped;
  }
  ++counters_.tx_errors;
  return SendResult::kError;
}

std::size_t SocketCan::send_transfer(std::span<const CanFrame> frames) noexcept {
  std::size_t sent = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (send(frames[i]) != SendResult::kSent) {
      counters_.tx_dropped += frames.size() - i - 1;  // the rest of the transfer is stale too
      break;
    }
    ++sent;
  }
  return sent;
}

void SocketCan::handle_error_frame(std::uint32_t can_id, const std::uint8_t* data) noexcept {
  ++counters_.error_frames;
  bus_.last_error_class = can_id & CAN_ERR_MASK;
  if (can_id & CAN_ERR_BUSOFF) {
    if (!bus_.bus_off) ++counters_.bus_off_events;
    bus_.bus_off = true;
  }
  if (can_id & CAN_ERR_RESTARTED) {
    bus_.bus_off = false;
    bus_.error_passive = false;
    bus_.error_warning = false;
  }
  if (can_id & CAN_ERR_CRTL) {
    const std::uint8_t c = data[1];
    if (c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) bus_.error_passive = true;
    if (c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) bus_.error_warning = true;
    if (c & CAN_ERR_CRTL_ACTIVE) {
      bus_.error_passive = false;
      bus_.error_warning = false;
    }
  }
}

std::uint64_t realtime_to_monotonic_ns(std::uint64_t realtime_ns) noexcept {
  if (realtime_ns == 0) return 0;
  return realtime_ns - static_cast<std::uint64_t>(rt::realtime_minus_monotonic().offset_ns);
}

bool SocketCan::receive(RxFrame& out, int timeout_ms) noexcept {
  for (;;) {
    can_frame f{};
    iovec iov{&f, sizeof f};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN) {
        ++counters_.rx_errors;
        return false;
      }
      if (timeout_ms == 0) return false;
      pollfd p{fd_, POLLIN, 0};
      const int r = ::poll(&p, 1, timeout_ms);
      if (r <= 0) return false;  // timeout (or EINTR: the caller's loop decides)
      timeout_ms = 0;            // one wait only; then read what arrived
      continue;
    }
    if (n != static_cast<ssize_t>(sizeof f)) {
      ++counters_.rx_errors;
      continue;
    }
    std::uint64_t ts = 0;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level != SOL_SOCKET) continue;
      if (c->cmsg_type == SCM_TIMESTAMPNS) {
        timespec t{};
        std::memcpy(&t, CMSG_DATA(c), sizeof t);
        ts = static_cast<std::uint64_t>(t.tv_sec) * 1'000'000'000u +
             static_cast<std::uint64_t>(t.tv_nsec);
      } else if (c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t drops = 0;
        std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
        counters_.rx_kernel_drops +=
            drops - last_kernel_drops_;  // the kernel's count is cumulative
        last_kernel_drops_ = drops;
      }
    }
    if (f.can_id & CAN_ERR_FLAG) {
      handle_error_frame(f.can_id, f.data);
      continue;
    }
    if (!(f.can_id & CAN_EFF_FLAG) || (f.can_id & CAN_RTR_FLAG) || f.len > 8) {
      ++counters_.rx_ignored;
      continue;
    }
    out.frame.id = f.can_id & CAN_EFF_MASK;
    out.frame.len = f.len;
    std::memcpy(out.frame.data, f.data, 8);
    out.timestamp_ns = realtime_to_monotonic_ns(ts);
    ++counters_.rx_frames;
    return true;
  }
}

}  // namespace pendant::socketcan
