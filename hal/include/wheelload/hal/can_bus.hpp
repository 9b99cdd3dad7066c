#pragma once
/// The hardware abstraction layer's CAN interface: non-blocking send and receive of classic CAN
/// and CAN FD frames with a receive timestamp. Backends (one folder each under hal/): SocketCAN on
/// Linux, an in-memory bus for tests and the demo, candump-log files for bench replay, and the
/// MCU port's controller boundary. Plain C++17, no heap, no OS headers.
#include <cstdint>

namespace wheelload::hal {

/// The largest payload of a frame: CAN FD's 64 bytes (a classic frame uses up to 8).
inline constexpr std::uint8_t kCanFdMaxLength = 64;

/// The payload lengths a CAN FD frame can have (its DLC codes 0..15): 0..8, 12, 16, 20, 24, 32,
/// 48, 64 bytes.
constexpr bool is_fd_length(std::uint8_t len) {
  return len <= 8 || len == 12 || len == 16 || len == 20 || len == 24 || len == 32 || len == 48 || len == 64;
}

/// A classic CAN or a CAN FD frame. `dlc` is the payload length in BYTES (a classic frame 0..8;
/// an FD frame one of is_fd_length()), not the 4-bit DLC code: the code is the controller's
/// business (Linux's canfd_frame calls this field len).
struct CanFrame {
  std::uint32_t id = 0;        ///< 29-bit identifier if extended, else 11-bit
  bool extended = true;
  bool remote = false;         ///< remote transmission request (no data; classic frames only)
  bool error = false;          ///< an error frame reported by the controller
  std::uint8_t dlc = 0;        ///< payload length in bytes: 0..8 classic, is_fd_length() FD
  std::uint8_t data[kCanFdMaxLength] = {};
  std::uint64_t timestamp_us = 0;  ///< receive time on the bus clock (0 on send: the backend stamps it)
  // Last, so that positional initialisers written for the classic frame keep their meaning.
  bool fd = false;             ///< a CAN FD frame (FDF): up to 64 bytes
  bool brs = false;            ///< FD only: bit-rate switch (the data phase at the data bit rate)
};

enum class CanStatus : std::uint8_t {
  kOk,
  kEmpty,     ///< receive: no frame waiting
  kFull,      ///< send: the transmit queue is full; the frame was not sent
  kError,     ///< the interface reported an error (bus off, I/O error); see the backend's counters
  kClosed,    ///< the interface is gone (replay: end of log)
};

/// A CAN bus endpoint. Both calls return at once; neither blocks or allocates.
class CanBus {
 public:
  virtual ~CanBus() = default;
  /// Queues a frame for transmission.
  virtual CanStatus send(const CanFrame& frame) = 0;
  /// Takes the oldest received frame into `out` (kOk), or returns kEmpty / kError / kClosed.
  virtual CanStatus receive(CanFrame& out) = 0;
};

/// A monotonic clock in microseconds (the firmware never reads a clock itself: its tick takes
/// the time as an argument; the port's main loop reads this).
class Clock {
 public:
  virtual ~Clock() = default;
  virtual std::uint64_t now_us() = 0;
};

}  // namespace wheelload::hal
