#pragma once
/// The driver boundary of an on-chip CAN controller (bxCAN, FDCAN/M_CAN, FlexCAN class parts), as
/// the MCU port sees it. Classic CAN 2.0 frames always; CAN FD frames (ISO 11898-1:2015, up to 64
/// bytes, bit-rate switch) on an FD controller such as the M_CAN / FDCAN of Cortex-M7 and M4F
/// parts (STM32H7/G4, SAM E70, i.MX RT) configured for FD operation:
///
/// - Reception: the controller's RX interrupt copies each accepted frame into a software FIFO
///   (CanRxFifo, single producer = the interrupt, single consumer = the main loop); receive()
///   takes frames out of it without blocking.
/// - Transmission: a few hardware TX mailboxes; transmit() fills a free one and returns at once.
///   Pending mailboxes go on the bus in identifier order (lowest identifier first), as the bus
///   arbitration would send them.
/// - Fault confinement (ISO 11898-1): transmit and receive error counters, error-active /
///   error-passive / bus-off state, and an explicit bus-off recovery request.
///
/// Plain C++17: no heap, no exceptions, no OS. The interface is small on purpose: bit timing,
/// acceptance filters and pin set-up belong to the board-specific driver's own set-up call.
/// The application does not see this interface: it gets a hal::CanBus (CanControllerBus below).

#include "wheelload/hal/can_bus.hpp"

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

namespace wheelload::hal::mcu {

/// The frame type is the HAL's own (hal/include/wheelload/hal/can_bus.hpp), so frames pass
/// between the controller, CanControllerBus and the application without conversion. The RX
/// interrupt stamps timestamp_us with the board clock; transmit() ignores it.
using CanFrame = wheelload::hal::CanFrame;

inline constexpr std::uint32_t kMaxStandardCanId = 0x7FFu;
inline constexpr std::uint32_t kMaxExtendedCanId = 0x1FFFFFFFu;
inline constexpr std::uint8_t kMaxCanDlc = 8;

/// What one received or queued frame costs in RAM: the HAL frame with its 64-byte payload. Every
/// frame queue on the port (RX FIFO, TX queue, transmit log) holds whole CanFrames, so its RAM is
/// depth x this; the assert keeps a change of CanFrame from silently growing every queue.
inline constexpr std::size_t kCanFrameBytes = sizeof(CanFrame);
static_assert(kCanFrameBytes <= 88, "hal::CanFrame grew: every MCU frame queue grows with it");

/// True when the frame can be transmitted: identifier within its format, not an error frame
/// (those are reported by controllers, never sent by software), and a classic frame with
/// dlc <= 8 and no brs, or a CAN FD frame (fd) with a length of is_fd_length() that is not a
/// remote frame (CAN FD has none).
constexpr bool is_valid(const CanFrame& frame) noexcept {
  const bool length_ok = frame.fd ? (is_fd_length(frame.dlc) && !frame.remote)
                                  : (frame.dlc <= kMaxCanDlc && !frame.brs);
  return !frame.error && length_ok &&
         frame.id <= (frame.extended ? kMaxExtendedCanId : kMaxStandardCanId);
}

/// Result of a controller call. Each function lists the values it can return.
enum class CanResult : std::uint8_t {
  ok,             ///< done as asked
  empty,          ///< receive(): no frame waiting; `out` untouched
  tx_busy,        ///< transmit(): every TX mailbox is pending; nothing queued, try again later
  bus_off,        ///< transmit(): the controller is bus-off and sends nothing; see recover()
  invalid_frame,  ///< transmit(): not is_valid() (id out of range, bad length, error flag, ...)
};

/// Fault confinement state (ISO 11898-1, 12.1.4).
enum class CanBusState : std::uint8_t {
  error_active,   ///< TEC <= 127 and REC <= 127: takes part normally, signals errors actively
  error_passive,  ///< TEC > 127 or REC > 127: still sends and receives, signals errors passively
  bus_off,        ///< TEC > 255: off the bus, neither sends nor receives until recovered
};

/// Counters and state, as the controller's error status register shows them.
struct CanErrorStatus {
  /// Transmit error counter TEC. Reaching 256 is bus-off; it reads 256 while bus-off.
  std::uint16_t tx_error_count = 0;
  /// Receive error counter REC, 0..255 (the standard stops counting meaningfully above 127).
  std::uint16_t rx_error_count = 0;
  CanBusState state = CanBusState::error_active;
  /// Frames lost because the RX FIFO was full when the interrupt ran (since construction).
  std::uint32_t rx_overruns = 0;
  /// Times the controller entered bus-off (since construction).
  std::uint32_t bus_off_events = 0;
};

/// What the application and the board glue call. One instance per physical controller.
class CanController {
 public:
  /// Hardware TX mailboxes (bxCAN has 3; drivers for parts with more use 3 of them too, so
  /// that timing found on one part holds on another).
  static constexpr std::size_t kTxMailboxes = 3;

  CanController(const CanController&) = delete;
  CanController& operator=(const CanController&) = delete;

  /// Puts `frame` into a free TX mailbox and returns without waiting for the bus.
  /// Returns ok (queued), tx_busy (all kTxMailboxes pending), bus_off (not queued), or
  /// invalid_frame (not queued). Thread mode only.
  virtual CanResult transmit(const CanFrame& frame) noexcept = 0;

  /// Takes the oldest frame the RX interrupt stored. Returns ok (`out` written) or empty.
  /// Thread mode only: the single consumer of the RX FIFO.
  virtual CanResult receive(CanFrame& out) noexcept = 0;

  /// TX mailboxes free right now, 0..kTxMailboxes.
  virtual std::size_t free_tx_mailboxes() const noexcept = 0;

  /// Error counters, state and loss counters.
  virtual CanErrorStatus error_status() const noexcept = 0;

  /// Asks a bus-off controller to rejoin the bus. Silicon rejoins after monitoring 128
  /// occurrences of 11 recessive bits (at 250 kbit/s at least 5.6 ms), so the state may still
  /// read bus_off right after this call. Returns ok, also when the controller was not bus-off.
  virtual CanResult recover() noexcept = 0;

 protected:
  CanController() = default;
  // Not virtual and not public: controllers are never destroyed through this interface, and a
  // virtual destructor would make every vtable refer to operator delete.
  ~CanController() = default;
};

/// The receive FIFO between the RX interrupt (producer) and receive() (consumer). Lock-free for
/// one producer and one consumer; needs 32-bit atomic loads and stores only (any Cortex-M).
/// Depth must be a power of two; one slot stays empty, so it holds Depth - 1 frames.
template <std::size_t Depth>
class CanRxFifo {
  static_assert(Depth >= 2 && (Depth & (Depth - 1)) == 0, "Depth must be a power of two >= 2");

 public:
  static constexpr std::size_t kCapacity = Depth - 1;

  /// Producer side (the RX interrupt). Returns false and counts an overrun when full: the
  /// newest frame is the one lost, as in the hardware FIFOs of bxCAN and FDCAN.
  bool push_from_isr(const CanFrame& frame) noexcept {
    const std::uint32_t head = head_.load(std::memory_order_relaxed);
    const std::uint32_t next = (head + 1u) & kMask;
    if (next == tail_.load(std::memory_order_acquire)) {
      overruns_.store(overruns_.load(std::memory_order_relaxed) + 1u, std::memory_order_relaxed);
      return false;
    }
    slots_[head] = frame;
    head_.store(next, std::memory_order_release);
    return true;
  }

  /// Consumer side (thread mode). Returns false when empty (`out` untouched).
  bool pop(CanFrame& out) noexcept {
    const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) {
      return false;
    }
    out = slots_[tail];
    tail_.store((tail + 1u) & kMask, std::memory_order_release);
    return true;
  }

  /// Frames waiting (a snapshot; the interrupt may add more at any time).
  std::size_t size() const noexcept {
    return (head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire)) & kMask;
  }

  /// Frames dropped because the FIFO was full.
  std::uint32_t overruns() const noexcept { return overruns_.load(std::memory_order_relaxed); }

  /// Empties the FIFO. Only while the producer cannot run (RX interrupt masked or not started).
  void clear() noexcept { tail_.store(head_.load(std::memory_order_acquire), std::memory_order_release); }

 private:
  static constexpr std::uint32_t kMask = static_cast<std::uint32_t>(Depth - 1);
  std::array<CanFrame, Depth> slots_{};
  std::atomic<std::uint32_t> head_{0};      // written by the producer only
  std::atomic<std::uint32_t> tail_{0};      // written by the consumer only
  std::atomic<std::uint32_t> overruns_{0};  // written by the producer only
};

/// The HAL's CanBus on top of a controller: what the board glue hands to the application,
/// which only sees hal/include. Holds a reference; the controller must outlive it.
class CanControllerBus final : public wheelload::hal::CanBus {
 public:
  explicit CanControllerBus(CanController& controller) noexcept : controller_(controller) {}

  /// kOk: queued in a mailbox. kFull: every mailbox pending (try again next tick).
  /// kError: the controller is bus-off, or the frame is not valid (see is_valid()).
  wheelload::hal::CanStatus send(const CanFrame& frame) override {
    switch (controller_.transmit(frame)) {
      case CanResult::ok:
        return wheelload::hal::CanStatus::kOk;
      case CanResult::tx_busy:
        return wheelload::hal::CanStatus::kFull;
      default:
        return wheelload::hal::CanStatus::kError;
    }
  }

  /// kOk: `out` holds the oldest received frame. kEmpty: nothing waiting. kError: nothing
  /// waiting and the controller is bus-off (frames received before bus-off are still returned).
  wheelload::hal::CanStatus receive(CanFrame& out) override {
    if (controller_.receive(out) == CanResult::ok) {
      return wheelload::hal::CanStatus::kOk;
    }
    return controller_.error_status().state == CanBusState::bus_off
               ? wheelload::hal::CanStatus::kError
               : wheelload::hal::CanStatus::kEmpty;
  }

 private:
  CanController& controller_;
};

}  // namespace wheelload::hal::mcu
