#pragma once
/// The hardware abstraction layer's CAN interface: non-blocking send and receive of classic
/// CAN frames with a receive timestamp. Backends (one folder each under hal/): SocketCAN on
/// Linux, an in-memory bus for tests and the demo, candump-log files for bench replay, and the
/// MCU port's controller boundary. Plain C++17, no heap, no OS headers.
#include <cstdint>

namespace wheelload::hal {

/// A classic CAN frame (CAN FD frames never reach the firmware; backends skip and count them).
struct CanFrame {
  std::uint32_t id = 0;        ///< 29-bit identifier if extended, else 11-bit
  bool extended = true;
  bool remote = false;         ///< remote transmission request (no data)
  bool error = false;          ///< an error frame reported by the controller
  std::uint8_t dlc = 0;        ///< 0..8
  std::uint8_t data[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  std::uint64_t timestamp_us = 0;  ///< receive time on the bus clock (0 on send: the backend stamps it)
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
