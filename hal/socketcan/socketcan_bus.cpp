// The only file (with monotonic_clock.cpp and tools/) that sees Linux headers.
#include "wheelload/hal/socketcan/socketcan_bus.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <net/if_arp.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include "wheelload/hal/socketcan/monotonic_clock.hpp"

namespace wheelload::hal::socketcan {
namespace {

std::string errno_text(int err) { return std::strerror(err); }

bool is_vcan_name(const std::string& ifname) { return ifname.rfind("vcan", 0) == 0; }

// What to type to make `ifname` exist or come up: the vcan recipe for vcan*, the CAN-adapter
// one otherwise (J1939 buses run at 250 kbit/s, newer trucks at 500 kbit/s).
std::string missing_hint(const std::string& ifname) {
  if (is_vcan_name(ifname)) {
    return "load vcan and create it: sudo modprobe vcan; sudo ip link add dev " + ifname +
           " type vcan; sudo ip link set up " + ifname;
  }
  return "check the adapter and its driver (ip -details link show lists the interfaces; CAN "
         "ones have 'link/can')";
}

std::string down_hint(const std::string& ifname) {
  if (is_vcan_name(ifname)) return "bring it up: sudo ip link set up " + ifname;
  return "bring it up with the bus's bit rate, e.g.: sudo ip link set " + ifname +
         " up type can bitrate 250000";
}

[[noreturn]] void throw_open_error(int fd, const std::string& message) {
  if (fd >= 0) ::close(fd);
  throw std::runtime_error(message);
}

std::uint64_t clock_us(clockid_t clock) noexcept {
  timespec ts{};
  ::clock_gettime(clock, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000u +
         static_cast<std::uint64_t>(ts.tv_nsec) / 1000u;
}

}  // namespace

SocketCanBus::SocketCanBus(const std::string& ifname, const SocketCanOptions& options)
    : ifname_(ifname), options_(options) {
  if (ifname.empty() || ifname.size() >= IFNAMSIZ) {
    throw std::runtime_error("'" + ifname + "' is not a valid network interface name (1 to " +
                             std::to_string(IFNAMSIZ - 1) + " characters)");
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    const int err = errno;
    if (err == EAFNOSUPPORT) {
      throw_open_error(-1,
                       "this kernel has no SocketCAN support (socket(AF_CAN) failed: " +
                           errno_text(err) +
                           "): load the CAN modules (sudo modprobe can_raw) or use a kernel "
                           "built with CONFIG_CAN; without one, run inside the project's VM: "
                           "tests/vcan/run-in-vm.sh -- CMD");
    }
    if (err == EPROTONOSUPPORT) {
      throw_open_error(-1, "this kernel has CAN but not its raw protocol (socket(AF_CAN, "
                           "CAN_RAW) failed: " + errno_text(err) + "): sudo modprobe can_raw");
    }
    throw_open_error(-1, "cannot open a CAN socket: " + errno_text(err));
  }

  ifreq ifr{};
  std::memcpy(ifr.ifr_name, ifname.c_str(), ifname.size() + 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    const int err = errno;
    if (err == ENODEV) throw_open_error(fd, "no CAN interface '" + ifname + "': " + missing_hint(ifname));
    throw_open_error(fd, "cannot look up interface '" + ifname + "': " + errno_text(err));
  }
  const int ifindex = ifr.ifr_ifindex;
  // The kernel's bind() answers a non-CAN interface with the same ENODEV as a missing one: ask
  // for the link type first so that the message can tell the two apart.
  if (::ioctl(fd, SIOCGIFHWADDR, &ifr) == 0 && ifr.ifr_hwaddr.sa_family != ARPHRD_CAN) {
    throw_open_error(fd, "'" + ifname + "' is not a CAN interface (link type " +
                             std::to_string(ifr.ifr_hwaddr.sa_family) +
                             "); CAN interfaces show 'link/can' in: ip link show");
  }
  std::memcpy(ifr.ifr_name, ifname.c_str(), ifname.size() + 1);
  if (::ioctl(fd, SIOCGIFFLAGS, &ifr) == 0 && (ifr.ifr_flags & IFF_UP) == 0) {
    throw_open_error(fd, "CAN interface '" + ifname + "' is down: " + down_hint(ifname));
  }
  // The interface's MTU says what it carries: CANFD_MTU (72) CAN FD and classic frames,
  // CAN_MTU (16) classic frames only (the kernel refuses an FD frame there with EINVAL).
  std::memcpy(ifr.ifr_name, ifname.c_str(), ifname.size() + 1);
  if (::ioctl(fd, SIOCGIFMTU, &ifr) < 0) {
    throw_open_error(fd, "cannot read the MTU of '" + ifname + "': " + errno_text(errno));
  }
  const bool fd_capable = ifr.ifr_mtu == static_cast<int>(CANFD_MTU);

  const can_err_mask_t err_mask = options.error_frames ? CAN_ERR_MASK : 0;
  const int recv_own = options.receive_own_frames ? 1 : 0;
  const int on = 1;
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0 ||
      ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &recv_own, sizeof recv_own) < 0 ||
      ::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on) < 0) {
    throw_open_error(fd, "cannot set the CAN socket options on '" + ifname + "': " + errno_text(errno));
  }
  if (fd_capable &&
      ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) < 0) {
    throw_open_error(fd, "cannot enable CAN FD frames (CAN_RAW_FD_FRAMES) on '" + ifname +
                             "' (MTU 72): " + errno_text(errno));
  }

  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifindex;
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) {
    const int err = errno;
    if (err == ENODEV) throw_open_error(fd, "no CAN interface '" + ifname + "': " + missing_hint(ifname));
    throw_open_error(fd, "cannot bind a CAN socket to '" + ifname + "': " + errno_text(err));
  }
  fd_ = fd;
  fd_capable_ = fd_capable;
}

SocketCanBus::~SocketCanBus() {
  if (fd_ >= 0) ::close(fd_);
}

CanStatus SocketCanBus::fail(int err) {
  counters_.last_errno = err;
  ++counters_.errors;
  // ENODEV comes once when the interface is unregistered (the kernel unbinds the socket), ENXIO
  // on sending from such an unbound socket: either way the interface is gone for good.
  if (err == ENODEV || err == ENXIO) closed_ = true;
  return closed_ ? CanStatus::kClosed : CanStatus::kError;
}

CanStatus SocketCanBus::send(const CanFrame& frame) {
  if (closed_) return CanStatus::kClosed;
  const std::uint32_t id_limit = frame.extended ? CAN_EFF_MASK : CAN_SFF_MASK;
  const bool length_ok = frame.fd ? is_fd_length(frame.dlc) : frame.dlc <= CAN_MAX_DLEN;
  // CAN FD has no remote frames; brs only means something on an FD frame.
  if (!length_ok || frame.id > id_limit || frame.error || (frame.fd && frame.remote) ||
      (!frame.fd && frame.brs)) {
    ++counters_.invalid_frames;
    return CanStatus::kError;
  }
  if (frame.fd && !fd_capable_) {
    // A classic-only interface (MTU 16): refuse the frame whole rather than truncate it.
    ++counters_.fd_refused;
    ++counters_.errors;
    counters_.last_errno = EINVAL;
    return CanStatus::kError;
  }
  // canfd_frame starts with can_frame's layout (id, len, then flags where can_frame pads), so
  // one buffer serves both; what is written is CAN_MTU or CANFD_MTU bytes.
  canfd_frame cf{};
  cf.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0u) | (frame.remote ? CAN_RTR_FLAG : 0u);
  cf.len = frame.dlc;
  if (frame.fd && frame.brs) cf.flags = CANFD_BRS;
  if (!frame.remote) std::memcpy(cf.data, frame.data, frame.dlc);
  const std::size_t size = frame.fd ? CANFD_MTU : CAN_MTU;

  ssize_t n;
  do {
    n = ::send(fd_, &cf, size, MSG_DONTWAIT);
  } while (n < 0 && errno == EINTR);
  if (n < 0) {
    const int err = errno;
    if (err == EAGAIN || err == EWOULDBLOCK || err == ENOBUFS) {
      counters_.last_errno = err;
      ++counters_.tx_full;
      return CanStatus::kFull;
    }
    return fail(err);
  }
  if (n != static_cast<ssize_t>(size)) return fail(EIO);
  ++counters_.frames_sent;
  if (frame.fd) ++counters_.fd_frames_sent;
  return CanStatus::kOk;
}

CanStatus SocketCanBus::receive(CanFrame& out) {
  if (closed_) return CanStatus::kClosed;
  canfd_frame cf{};
  iovec iov{&cf, sizeof cf};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timeval))];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;

  ssize_t n;
  do {
    n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
  } while (n < 0 && errno == EINTR);
  if (n < 0) {
    const int err = errno;
    if (err == EAGAIN || err == EWOULDBLOCK) return CanStatus::kEmpty;
    return fail(err);
  }
  // The read's size tells the frame's kind: CANFD_MTU bytes an FD frame (only with
  // CAN_RAW_FD_FRAMES on), CAN_MTU a classic one.
  if ((msg.msg_flags & MSG_TRUNC) != 0 ||
      (n != static_cast<ssize_t>(CANFD_MTU) && n != static_cast<ssize_t>(CAN_MTU))) {
    return fail(EIO);
  }
  const bool is_fd = n == static_cast<ssize_t>(CANFD_MTU);

  std::uint64_t stamp_rt_us = 0;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMP) {
      timeval tv{};
      std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
      stamp_rt_us = static_cast<std::uint64_t>(tv.tv_sec) * 1000000u +
                    static_cast<std::uint64_t>(tv.tv_usec);
    }
  }
  std::uint64_t stamp_us;
  if (options_.timestamps == SocketCanTimestamps::kRealtime) {
    stamp_us = stamp_rt_us != 0 ? stamp_rt_us : clock_us(CLOCK_REALTIME);
  } else {
    // The wall clock is read between two monotonic reads and set against their midpoint; a
    // preemption between the reads (common in a loaded or emulated guest) would otherwise shift
    // the stamp by its length. Of a few tries the tightest bracket is kept.
    std::uint64_t mono_now = 0;
    std::uint64_t rt_now = 0;
    std::uint64_t best_gap_us = ~std::uint64_t{0};
    for (int attempt = 0; attempt < 3 && best_gap_us > 2; ++attempt) {
      const std::uint64_t m0 = clock_us(CLOCK_MONOTONIC);
      const std::uint64_t r = clock_us(CLOCK_REALTIME);
      const std::uint64_t m1 = clock_us(CLOCK_MONOTONIC);
      if (m1 - m0 < best_gap_us) {
        best_gap_us = m1 - m0;
        mono_now = m0 + (m1 - m0) / 2;
        rt_now = r;
      }
    }
    // The frame's age on the wall clock is its age on the monotonic clock (no stamp, or a wall
    // clock stepped back since: age 0).
    const std::uint64_t age_us = (stamp_rt_us != 0 && stamp_rt_us <= rt_now) ? rt_now - stamp_rt_us : 0;
    stamp_us = age_us <= mono_now ? mono_now - age_us : 0;
    // One socket's queue is first in, first out, so its frames' stamps cannot go back; what is
    // left of the offset's read error (a microsecond or two, more after a wall-clock slew) could
    // make them, and a consumer that measures periods from them must never see a negative one.
    if (stamp_us < last_stamp_us_) stamp_us = last_stamp_us_;
    last_stamp_us_ = stamp_us;
  }

  CanFrame f;
  f.timestamp_us = stamp_us;
  const std::uint8_t max_len = is_fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN;
  f.dlc = cf.len > max_len ? max_len : cf.len;
  f.fd = is_fd;
  f.brs = is_fd && (cf.flags & CANFD_BRS) != 0;
  if ((cf.can_id & CAN_ERR_FLAG) != 0) {
    f.error = true;
    f.extended = false;
    f.id = cf.can_id & CAN_ERR_MASK;
    ++counters_.error_frames;
  } else {
    f.extended = (cf.can_id & CAN_EFF_FLAG) != 0;
    f.remote = (cf.can_id & CAN_RTR_FLAG) != 0;
    f.id = cf.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  }
  if (!f.remote) std::memcpy(f.data, cf.data, f.dlc);
  out = f;
  ++counters_.frames_received;
  if (is_fd) ++counters_.fd_frames_received;
  return CanStatus::kOk;
}

}  // namespace wheelload::hal::socketcan
