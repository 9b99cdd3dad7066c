#pragma once
/// SocketCanBus: hal::CanBus over a Linux raw CAN socket (CAN_RAW), for the Linux port and bench
/// tests on can0 / vcan0. Non-blocking; classic CAN and, on an interface whose MTU is CANFD_MTU
/// (72: a CAN FD controller, or vcan's default), CAN FD frames too (CAN_RAW_FD_FRAMES is then
/// on); error frames are enabled and passed up.
/// Linux headers stay in socketcan_bus.cpp: this header only needs the standard library.
#include <cstdint>
#include <string>

#include "wheelload/hal/can_bus.hpp"

namespace wheelload::hal::socketcan {

/// Which clock receive timestamps are on.
enum class SocketCanTimestamps : std::uint8_t {
  /// The kernel's receive time (SO_TIMESTAMP, which the kernel takes on CLOCK_REALTIME) moved
  /// onto CLOCK_MONOTONIC, the clock of MonotonicClock, so that the main loop can compare
  /// frame.timestamp_us with clock.now_us(). The offset between the two clocks is read at each
  /// receive (the wall clock between two monotonic reads), so a wall-clock step between the
  /// frame's arrival and its read shifts that one stamp by the step. Stamps never go back: one
  /// that would (the offset read's error) is held at the previous one.
  kMonotonic,
  /// The kernel's receive time as given: microseconds since the Unix epoch, as candump logs it.
  kRealtime,
};

struct SocketCanOptions {
  SocketCanTimestamps timestamps = SocketCanTimestamps::kMonotonic;
  /// Also receive the frames this socket sends (CAN_RAW_RECV_OWN_MSGS). Off by default: the
  /// firmware never wants its own frames back.
  bool receive_own_frames = false;
  /// Subscribe to error frames (CAN_RAW_ERR_FILTER = CAN_ERR_MASK); they arrive with error=true.
  bool error_frames = true;
};

/// Counters since construction.
struct SocketCanCounters {
  std::uint64_t frames_sent = 0;      ///< send() == kOk
  std::uint64_t frames_received = 0;  ///< receive() == kOk, error frames included
  std::uint64_t error_frames = 0;     ///< received frames with error=true
  std::uint64_t tx_full = 0;          ///< send() == kFull (EAGAIN / ENOBUFS: the TX queue is full)
  std::uint64_t errors = 0;           ///< kError or kClosed results of send() and receive()
  std::uint64_t invalid_frames = 0;   ///< send() refused: bad length, id out of range, error flag,
                                      ///< an FD remote frame or brs on a classic frame
  std::uint64_t fd_frames_sent = 0;      ///< of frames_sent, CAN FD frames
  std::uint64_t fd_frames_received = 0;  ///< of frames_received, CAN FD frames
  std::uint64_t fd_refused = 0;       ///< send() == kError: an FD frame on a classic-only interface
                                      ///< (also counted in errors)
  int last_errno = 0;                 ///< errno of the last failed system call (0: none yet)
};

class SocketCanBus final : public CanBus {
 public:
  /// Opens a raw CAN socket bound to `ifname` (e.g. "can0", "vcan0"). Throws std::runtime_error
  /// with a message that says what to do when the kernel has no SocketCAN, the interface does
  /// not exist, is not a CAN interface or is down.
  explicit SocketCanBus(const std::string& ifname, const SocketCanOptions& options = {});
  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  /// Writes one frame without blocking (frame.timestamp_us is ignored). kOk: handed to the
  /// kernel. kFull: the interface's TX queue or the socket's send buffer is full, the frame was
  /// not sent; retry later. kError: the interface is down or reported an error, or the frame is
  /// invalid (a classic dlc > 8, an FD length not is_fd_length(), standard id > 0x7FF, extended
  /// id > 0x1FFFFFFF, error=true: an error frame cannot be sent, an FD remote frame, brs on a
  /// classic frame), or it is an FD frame and the interface is classic-only (MTU 16; counted
  /// in fd_refused, nothing is sent: never a truncated frame). An FD frame is written as a
  /// canfd_frame (CANFD_BRS from brs), a classic one as a can_frame. kClosed: the interface
  /// has gone.
  CanStatus send(const CanFrame& frame) override;
  /// Reads one frame if one is waiting (kOk), else kEmpty. The frame carries the kernel's
  /// receive time in microseconds on the clock chosen in SocketCanOptions. An error frame comes
  /// with error=true, extended=false, id = its error class bits (CAN_ERR_* of
  /// <linux/can/error.h>, without CAN_ERR_FLAG) and the details in data[]. kError: the kernel
  /// reported an error on the socket (e.g. the interface went down); kClosed: the interface has
  /// gone (removed); every later call returns kClosed too.
  /// CAN FD frames arrive with fd=true, brs from CANFD_BRS and dlc = their length (up to 64).
  CanStatus receive(CanFrame& out) override;

  const std::string& ifname() const noexcept { return ifname_; }
  /// True if the interface's MTU was CANFD_MTU at open: FD frames can be sent and received.
  bool fd_capable() const noexcept { return fd_capable_; }
  const SocketCanCounters& counters() const noexcept { return counters_; }
  /// The socket's file descriptor, for poll()/select() in a main loop that wants to sleep until
  /// a frame arrives. Still owned by this object.
  int native_handle() const noexcept { return fd_; }

 private:
  CanStatus fail(int err);

  std::string ifname_;
  SocketCanOptions options_;
  int fd_ = -1;
  bool closed_ = false;
  bool fd_capable_ = false;
  SocketCanCounters counters_;
  std::uint64_t last_stamp_us_ = 0;  ///< the last kMonotonic receive stamp given out
};

}  // namespace wheelload::hal::socketcan
