// wheelload-socketcan-check: checks SocketCanBus against a real CAN interface (vcan0 in the
// project's VM: tests/vcan/run-in-vm.sh -- build/bin/wheelload-socketcan-check vcan0).
//
//   wheelload-socketcan-check IFNAME               send/receive checks on IFNAME (must be up)
//   wheelload-socketcan-check --down-test IFNAME   also takes IFNAME down and up again (root)
//   wheelload-socketcan-check --remove-test IFNAME also deletes IFNAME at the end (root, vcan
//                                                  only: runs `ip link delete dev IFNAME`)
//   wheelload-socketcan-check --open IFNAME        only opens IFNAME; prints why it cannot
//
// First the shared hal::CanBus contract (tests/contract/can_bus_contract.hpp, the checks every
// backend runs) on two SocketCanBus on IFNAME; then the SocketCAN-specific checks:
// frames sent on one SocketCanBus arrive on a second one with the same id, flags
// and data, stamped between send and receive on CLOCK_MONOTONIC (and on the wall clock with
// SocketCanTimestamps::kRealtime); the sender does not get its own frames back; an error frame
// arrives with error=true; on an interface with MTU 72 a 64-byte CAN FD frame from a raw socket
// arrives whole and SocketCanBus's FD frames go out as canfd_frames, on MTU 16 an FD frame is
// refused with kError; the open errors say what to do.
// Exit status: 0 all passed, 1 a check failed, 2 usage, 77 the kernel has no SocketCAN.
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "can_bus_contract.hpp"
#include "contract_report.hpp"

#include "wheelload/hal/socketcan/monotonic_clock.hpp"
#include "wheelload/hal/socketcan/socketcan_bus.hpp"

namespace hal = wheelload::hal;
namespace sc = wheelload::hal::socketcan;

namespace {

int g_pass = 0;
int g_fail = 0;

void check(bool ok, const std::string& what) {
  std::printf("%s - %s\n", ok ? "ok  " : "FAIL", what.c_str());
  ++(ok ? g_pass : g_fail);
}

std::string describe(const hal::CanFrame& f) {
  char buf[96];
  int n = std::snprintf(buf, sizeof buf, "%s%s%s%0*X [%u]", f.fd ? (f.brs ? "FD BRS " : "FD ") : "",
                        f.error ? "ERR " : "", f.remote ? "RTR " : "", f.extended || f.error ? 8 : 3,
                        static_cast<unsigned>(f.id), static_cast<unsigned>(f.dlc));
  if (!f.remote) {
    for (unsigned i = 0; i < f.dlc && i < 8 && n < 90; ++i) {
      n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n), " %02X", f.data[i]);
    }
  }
  return buf;
}

bool same_frame(const hal::CanFrame& a, const hal::CanFrame& b) {
  if (a.id != b.id || a.extended != b.extended || a.remote != b.remote || a.error != b.error ||
      a.dlc != b.dlc || a.fd != b.fd || a.brs != b.brs) {
    return false;
  }
  return a.remote || std::memcmp(a.data, b.data, a.dlc) == 0;
}

// Polls until a frame arrives or `timeout_us` passes (a TCG guest is slow: be generous).
hal::CanStatus receive_within(sc::SocketCanBus& bus, hal::CanFrame& out, std::uint64_t timeout_us) {
  const std::uint64_t end_us = sc::monotonic_now_us() + timeout_us;
  for (;;) {
    const hal::CanStatus s = bus.receive(out);
    if (s != hal::CanStatus::kEmpty || sc::monotonic_now_us() >= end_us) return s;
    sc::sleep_until_us(sc::monotonic_now_us() + 200);
  }
}

void drain(sc::SocketCanBus& bus) {
  hal::CanFrame f;
  while (bus.receive(f) == hal::CanStatus::kOk) {
  }
}

// Expects the constructor to throw with a message containing `expected`.
void check_open_error(const std::string& ifname, const std::string& expected) {
  try {
    sc::SocketCanBus bus(ifname);
    check(false, "opening '" + ifname + "' should fail");
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    check(msg.find(expected) != std::string::npos,
          "opening '" + ifname + "' fails with: " + msg);
  }
}

hal::CanFrame make_frame(std::uint32_t id, bool extended, std::uint8_t dlc, std::uint8_t seed,
                         bool remote = false) {
  hal::CanFrame f;
  f.id = id;
  f.extended = extended;
  f.remote = remote;
  f.dlc = dlc;
  if (!remote) {
    for (std::uint8_t i = 0; i < dlc; ++i) f.data[i] = static_cast<std::uint8_t>(seed + 0x11 * i);
  }
  return f;
}

bool set_link_up(const std::string& ifname, bool up) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, ifname.c_str(), IFNAMSIZ - 1);
  bool ok = ::ioctl(fd, SIOCGIFFLAGS, &ifr) == 0;
  if (ok) {
    if (up) {
      ifr.ifr_flags = static_cast<short>(ifr.ifr_flags | IFF_UP);
    } else {
      ifr.ifr_flags = static_cast<short>(ifr.ifr_flags & ~IFF_UP);
    }
    ok = ::ioctl(fd, SIOCSIFFLAGS, &ifr) == 0;
  }
  ::close(fd);
  return ok;
}

// A raw socket of our own, for what SocketCanBus deliberately cannot do: send an error frame or
// a CAN FD frame.
int open_raw(const std::string& ifname, bool fd_frames) {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) return -1;
  const int on = 1;
  if (fd_frames) ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(::if_nametoindex(ifname.c_str()));
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

void echo_checks(const std::string& ifname) {
  sc::SocketCanBus tx(ifname);
  sc::SocketCanBus rx(ifname);
  sc::SocketCanOptions rt_options;
  rt_options.timestamps = sc::SocketCanTimestamps::kRealtime;
  sc::SocketCanBus rx_rt(ifname, rt_options);
  drain(rx);
  drain(rx_rt);
  check(true, "opened three SocketCanBus on " + ifname);

  std::vector<hal::CanFrame> frames;
  for (std::uint8_t dlc = 0; dlc <= 8; ++dlc) frames.push_back(make_frame(0x123, false, dlc, 0xA0));
  frames.push_back(make_frame(0x18FEEA17, true, 8, 0x01));  // J1939 Vehicle Weight from SA 0x17
  frames.push_back(make_frame(0x00000042, true, 0, 0));     // extended id that fits in 11 bits
  frames.push_back(make_frame(0x000, false, 1, 0xFF));
  frames.push_back(make_frame(0x7FF, false, 0, 0, true));
  frames.push_back(make_frame(0x18EAFF00, true, 3, 0, true));
  frames.push_back(make_frame(0x1FFFFFFF, true, 8, 0x5A));

  bool all_equal = true;
  bool all_stamped = true;
  bool all_rt_stamped = true;
  bool monotonic_order = true;
  std::uint64_t last_stamp_us = 0;
  // Reading CLOCK_REALTIME and CLOCK_MONOTONIC is not one atomic step: allow a little slack.
  const std::uint64_t slack_us = 2000;
  for (const hal::CanFrame& sent : frames) {
    const std::uint64_t before_us = sc::monotonic_now_us();
    timespec rt0{};
    ::clock_gettime(CLOCK_REALTIME, &rt0);
    const std::uint64_t rt_before_us = static_cast<std::uint64_t>(rt0.tv_sec) * 1000000u +
                                       static_cast<std::uint64_t>(rt0.tv_nsec) / 1000u;
    const hal::CanStatus s = tx.send(sent);
    if (s != hal::CanStatus::kOk) {
      check(false, "send " + describe(sent) + " returned status " + std::to_string(static_cast<int>(s)));
      continue;
    }
    hal::CanFrame got;
    hal::CanFrame got_rt;
    const hal::CanStatus r = receive_within(rx, got, 3000000);
    const hal::CanStatus r_rt = receive_within(rx_rt, got_rt, 3000000);
    const std::uint64_t after_us = sc::monotonic_now_us();
    timespec rt1{};
    ::clock_gettime(CLOCK_REALTIME, &rt1);
    const std::uint64_t rt_after_us = static_cast<std::uint64_t>(rt1.tv_sec) * 1000000u +
                                      static_cast<std::uint64_t>(rt1.tv_nsec) / 1000u;
    if (r != hal::CanStatus::kOk || r_rt != hal::CanStatus::kOk) {
      check(false, "no echo of " + describe(sent));
      all_equal = false;
      continue;
    }
    if (!same_frame(sent, got) || !same_frame(sent, got_rt)) {
      std::printf("  sent %s, got %s / %s\n", describe(sent).c_str(), describe(got).c_str(),
                  describe(got_rt).c_str());
      all_equal = false;
    }
    if (got.timestamp_us + slack_us < before_us || got.timestamp_us > after_us + slack_us) {
      std::printf("  %s: monotonic stamp %llu not in [%llu, %llu]\n", describe(sent).c_str(),
                  static_cast<unsigned long long>(got.timestamp_us),
                  static_cast<unsigned long long>(before_us), static_cast<unsigned long long>(after_us));
      all_stamped = false;
    }
    if (got_rt.timestamp_us + slack_us < rt_before_us || got_rt.timestamp_us > rt_after_us + slack_us) {
      std::printf("  %s: realtime stamp %llu not in [%llu, %llu]\n", describe(sent).c_str(),
                  static_cast<unsigned long long>(got_rt.timestamp_us),
                  static_cast<unsigned long long>(rt_before_us), static_cast<unsigned long long>(rt_after_us));
      all_rt_stamped = false;
    }
    if (got.timestamp_us < last_stamp_us) monotonic_order = false;
    last_stamp_us = got.timestamp_us;
  }
  check(all_equal, std::to_string(frames.size()) +
                       " frames (standard 0-8 bytes, extended, remote) arrive with the same id, "
                       "flags and data");
  check(all_stamped, "CLOCK_MONOTONIC receive stamps lie between send and receive");
  check(all_rt_stamped, "kRealtime receive stamps lie between send and receive on the wall clock");
  check(monotonic_order, "receive stamps do not go back");

  hal::CanFrame own;
  check(tx.receive(own) == hal::CanStatus::kEmpty, "the sender does not receive its own frames");

  hal::CanFrame bad = make_frame(0x800, false, 1, 0);
  check(tx.send(bad) == hal::CanStatus::kError, "send refuses a standard id above 0x7FF");
  bad = make_frame(0x123, false, 1, 0);
  bad.dlc = 9;
  check(tx.send(bad) == hal::CanStatus::kError, "send refuses dlc 9");
  check(tx.counters().invalid_frames == 2, "invalid frames are counted");

  // An error frame: vcan loops back whatever is written, so a raw socket can play controller.
  const int raw = open_raw(ifname, false);
  if (raw < 0) {
    check(false, "open a raw socket for the error-frame check");
  } else {
    can_frame ef{};
    ef.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL;
    ef.len = CAN_ERR_DLC;
    ef.data[1] = CAN_ERR_CRTL_RX_OVERFLOW;
    if (::write(raw, &ef, sizeof ef) == static_cast<ssize_t>(sizeof ef)) {
      hal::CanFrame got;
      const hal::CanStatus r = receive_within(rx, got, 3000000);
      check(r == hal::CanStatus::kOk && got.error && got.id == CAN_ERR_CRTL && got.dlc == 8 &&
                got.data[1] == CAN_ERR_CRTL_RX_OVERFLOW,
            "an error frame arrives with error=true, id = its class (CAN_ERR_CRTL), data kept: " +
                (r == hal::CanStatus::kOk ? describe(got) : std::string("nothing")));
      check(rx.counters().error_frames == 1, "the error frame is counted");
    } else {
      std::printf("skip - this interface does not take an error frame from a raw socket (%s)\n",
                  std::strerror(errno));
    }
    ::close(raw);
  }
  drain(rx_rt);

  // CAN FD frames from a raw socket (as cansend writes them) reach SocketCanBus whole, with
  // their flags; SocketCanBus's own FD frames reach a raw FD socket as canfd_frames.
  if (tx.fd_capable()) {
    const int raw_fd = open_raw(ifname, true);
    if (raw_fd < 0) {
      check(false, "open a raw CAN FD socket");
    } else {
      canfd_frame fdf{};
      fdf.can_id = 0x18FF1903u | CAN_EFF_FLAG;
      fdf.len = 64;
      fdf.flags = CANFD_BRS;
      for (int i = 0; i < 64; ++i) fdf.data[i] = static_cast<std::uint8_t>(0xC0 ^ i);
      const bool wrote = ::write(raw_fd, &fdf, sizeof fdf) == static_cast<ssize_t>(sizeof fdf);
      hal::CanFrame got;
      const hal::CanStatus r = wrote ? receive_within(rx, got, 3000000) : hal::CanStatus::kError;
      bool same = r == hal::CanStatus::kOk && got.fd && got.brs && got.extended && got.id == 0x18FF1903u &&
                  got.dlc == 64;
      for (int i = 0; same && i < 64; ++i) same = got.data[i] == fdf.data[i];
      check(same, "a 64-byte CAN FD frame (BRS) from a raw socket arrives whole: fd, brs, id, 64 bytes: " +
                      (r == hal::CanStatus::kOk ? describe(got) : std::string("nothing")));
      check(rx.counters().fd_frames_received >= 1, "the FD frame is counted in fd_frames_received");

      hal::CanFrame out;
      out.id = 0x123;
      out.extended = false;
      out.fd = true;
      out.dlc = 20;
      for (int i = 0; i < 20; ++i) out.data[i] = static_cast<std::uint8_t>(i + 1);
      canfd_frame in{};
      ssize_t n = -1;
      if (tx.send(out) == hal::CanStatus::kOk) {
        for (int tries = 0; tries < 300 && n < 0; ++tries) {
          n = ::recv(raw_fd, &in, sizeof in, MSG_DONTWAIT);
          if (n < 0) ::usleep(10000);
        }
      }
      check(n == static_cast<ssize_t>(CANFD_MTU) && in.can_id == 0x123 && in.len == 20 &&
                (in.flags & CANFD_BRS) == 0 && std::memcmp(in.data, out.data, 20) == 0,
            "SocketCanBus sends an FD frame without brs as a 72-byte canfd_frame, flags without BRS");
      ::close(raw_fd);
    }
  } else {
    hal::CanFrame fd_frame;
    fd_frame.id = 0x123;
    fd_frame.extended = false;
    fd_frame.fd = true;
    fd_frame.dlc = 12;
    const std::uint64_t errors_before = tx.counters().errors;
    check(tx.send(fd_frame) == hal::CanStatus::kError && tx.counters().fd_refused == 1 &&
              tx.counters().errors == errors_before + 1,
          "on a classic-only interface (MTU 16) an FD frame is refused with kError and counted");
    const hal::CanFrame marker = make_frame(0x321, false, 2, 0x42);
    tx.send(marker);
    hal::CanFrame got;
    const hal::CanStatus r = receive_within(rx, got, 3000000);
    check(r == hal::CanStatus::kOk && same_frame(got, marker), "and nothing of it reaches the bus");
  }

  check(tx.counters().frames_sent >= frames.size() && tx.counters().errors == tx.counters().fd_refused &&
            tx.counters().tx_full == 0,
        "sender counters: " + std::to_string(tx.counters().frames_sent) + " sent, 0 full, 0 errors");
  check(rx.counters().errors == 0, "receiver counters: " + std::to_string(rx.counters().frames_received) +
                                       " received, " + std::to_string(rx.counters().error_frames) +
                                       " error frames, 0 errors");
}

// The contract's loopback pair: two sockets on the interface, fresh ones for every check (a new
// socket sees only frames sent after it was bound, so nothing leaks from one check into the next).
class SocketCanFixture final : public wheelload::contract::CanBusFixture {
 public:
  explicit SocketCanFixture(std::string ifname) : ifname_(std::move(ifname)) {
    caps_.max_batch = 16;
    // kMonotonic stamps move the kernel's realtime stamp onto CLOCK_MONOTONIC by reading both
    // clocks one after the other (as the echo checks below allow too).
    caps_.stamp_slack_us = 2000;
    caps_.why_never_full =
        "vcan hands every frame to its receivers at once: the TX queue never fills (kFull needs a "
        "real controller with a busy bus)";
    // An interface with MTU 72 carries CAN FD; one with MTU 16 must refuse FD frames.
    if (sc::SocketCanBus(ifname_).fd_capable()) {
      caps_.fd_frames = {true, ""};
    } else {
      caps_.fd_frames = {false, "the interface is classic-only (MTU 16): FD frames are refused with kError"};
    }
  }
  void reset() override {
    rx_.reset();
    tx_.reset();
    tx_ = std::make_unique<sc::SocketCanBus>(ifname_);
    rx_ = std::make_unique<sc::SocketCanBus>(ifname_);
  }
  hal::CanBus& sender() override { return *tx_; }
  hal::CanBus& receiver() override { return *rx_; }
  void deliver() override {}  // the kernel delivers: receive_sent() waits for the frames
  hal::CanStatus receive_sent(hal::CanFrame& out) override { return receive_within(*rx_, out, 3000000); }
  std::uint64_t now_us() override { return sc::monotonic_now_us(); }
  const wheelload::contract::CanBusCapabilities& capabilities() const override { return caps_; }

 private:
  std::string ifname_;
  wheelload::contract::CanBusCapabilities caps_;
  std::unique_ptr<sc::SocketCanBus> tx_;
  std::unique_ptr<sc::SocketCanBus> rx_;
};

void contract_checks(const std::string& ifname) {
  namespace contract = wheelload::contract;
  SocketCanFixture fixture(ifname);
  for (const contract::ContractCheck& c : contract::kCanBusContract) {
    const contract::CheckResult r = contract::run_check(c, fixture);
    const std::string name = std::string("contract ") + c.name;
    if (r.outcome == contract::Outcome::kSkip) {
      std::printf("skip - %s: %s\n", name.c_str(), r.message);
    } else {
      check(r.outcome == contract::Outcome::kPass,
            name + (r.outcome == contract::Outcome::kPass ? std::string(": ") + c.what
                                                          : ": " + contract::describe_result(r)));
    }
  }
}

void down_checks(const std::string& ifname) {
  sc::SocketCanBus tx(ifname);
  sc::SocketCanBus rx(ifname);
  if (!set_link_up(ifname, false)) {
    check(false, "take " + ifname + " down (needs root): " + std::strerror(errno));
    return;
  }
  hal::CanFrame f = make_frame(0x100, false, 1, 1);
  const hal::CanStatus s = tx.send(f);
  check(s == hal::CanStatus::kError, "send on a down interface returns kError (errno " +
                                         std::to_string(tx.counters().last_errno) + ")");
  hal::CanFrame got;
  const hal::CanStatus r = rx.receive(got);
  check(r == hal::CanStatus::kError, "receive after the interface went down returns kError once (errno " +
                                         std::to_string(rx.counters().last_errno) + ")");
  check(rx.receive(got) == hal::CanStatus::kEmpty, "then kEmpty");
  check_open_error(ifname, "CAN interface '" + ifname + "' is down: ");
  check(set_link_up(ifname, true), "bring " + ifname + " up again");
  check(tx.send(f) == hal::CanStatus::kOk, "the same SocketCanBus sends again once it is up");
  check(receive_within(rx, got, 3000000) == hal::CanStatus::kOk && same_frame(got, f),
        "and the other one receives again");
}

void remove_checks(const std::string& ifname) {
  if (ifname.rfind("vcan", 0) != 0) {
    check(false, "--remove-test only deletes vcan interfaces");
    return;
  }
  sc::SocketCanBus tx(ifname);
  sc::SocketCanBus rx(ifname);
  const std::string cmd = "ip link delete dev " + ifname;
  check(std::system(cmd.c_str()) == 0, "run: " + cmd);
  hal::CanFrame got;
  const hal::CanStatus r = rx.receive(got);
  check(r == hal::CanStatus::kClosed, "receive after the interface was deleted returns kClosed (errno " +
                                          std::to_string(rx.counters().last_errno) + ")");
  check(rx.receive(got) == hal::CanStatus::kClosed, "and keeps returning kClosed");
  const hal::CanFrame f = make_frame(0x100, false, 1, 1);
  const hal::CanStatus s = tx.send(f);
  check(s == hal::CanStatus::kClosed, "send after the interface was deleted returns kClosed (errno " +
                                                   std::to_string(tx.counters().last_errno) + ")");
  check_open_error(ifname, "no CAN interface '" + ifname + "'");
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  bool open_only = false;
  bool down_test = false;
  bool remove_test = false;
  std::string ifname;
  for (const std::string& a : args) {
    if (a == "--open") {
      open_only = true;
    } else if (a == "--down-test") {
      down_test = true;
    } else if (a == "--remove-test") {
      remove_test = true;
    } else if (!a.empty() && a[0] != '-' && ifname.empty()) {
      ifname = a;
    } else {
      ifname.clear();
      break;
    }
  }
  if (ifname.empty()) {
    std::fprintf(stderr, "usage: %s [--open | [--down-test] [--remove-test]] IFNAME   (e.g. vcan0)\n", argv[0]);
    return 2;
  }

  try {
    sc::SocketCanBus probe(ifname);
    if (open_only) {
      std::printf("opened %s\n", ifname.c_str());
      return 0;
    }
  } catch (const std::runtime_error& e) {
    const bool no_socketcan = std::strstr(e.what(), "no SocketCAN support") != nullptr;
    std::printf("%s %s: %s\n", open_only ? "cannot open" : no_socketcan ? "skip - cannot open" : "FAIL - cannot open",
                ifname.c_str(), e.what());
    return no_socketcan ? 77 : 1;
  }

  check_open_error("vcan-wl-absent",
                   "no CAN interface 'vcan-wl-absent': load vcan and create it: sudo modprobe vcan; "
                   "sudo ip link add dev vcan-wl-absent type vcan; sudo ip link set up vcan-wl-absent");
  check_open_error("can-wl-absent", "no CAN interface 'can-wl-absent': check the adapter");
  check_open_error("lo", "'lo' is not a CAN interface");
  check_open_error("a-name-longer-than-15", "is not a valid network interface name");
  try {
    contract_checks(ifname);
    echo_checks(ifname);
    if (down_test) down_checks(ifname);
    if (remove_test) remove_checks(ifname);
  } catch (const std::exception& e) {
    check(false, std::string("unexpected exception: ") + e.what());
  }
  std::printf("socketcan-check on %s: %d passed, %d failed\n", ifname.c_str(), g_pass, g_fail);
  return g_fail == 0 ? 0 : 1;
}
