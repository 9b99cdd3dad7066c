#pragma once
/// TxQueueCanBus: the hal::CanBus the MCU application gets, with a software transmit queue in
/// front of the controller's TX mailboxes.
///
/// Why: EcuApp sends its output frames in bursts (7 frames every 10 ms, 11 every 100 ms), but a
/// controller has 3 mailboxes (CanController::kTxMailboxes). CanControllerBus alone would answer
/// kFull from the fourth frame on and the application would drop it. Here a frame that finds no
/// free mailbox waits in a fixed-depth FIFO, and service_tx() moves waiting frames into
/// mailboxes as they free up: on a real part from the "TX mailbox empty" interrupt, on the
/// emulated boards from the main loop after the scripted bus has sent the pending mailboxes.
///
/// Order: frames enter mailboxes in the order sent; among pending mailboxes the bus sends the
/// lowest identifier first (as arbitration does), which J1939 receivers accept.
///
/// Concurrency: send() runs in thread mode. When service_tx() runs from the TX interrupt, send()
/// must mask that interrupt around its queue update (single producer, single consumer on the
/// count_ field); the emulated boards call both from thread mode.
///
/// Static storage only: Depth frames of hal::CanFrame (kCanFrameBytes each: 88 bytes with the CAN
/// FD payload). CAN FD frames queue like classic ones.
#include <array>
#include <cstddef>
#include <cstdint>

#include "wheelload/hal/can_bus.hpp"
#include "wheelload/hal/mcu/can_controller.hpp"

namespace wheelload::hal::mcu {

template <std::size_t Depth>
class TxQueueCanBus final : public wheelload::hal::CanBus {
  static_assert(Depth >= 1, "the queue needs at least one slot");

 public:
  static constexpr std::size_t kDepth = Depth;

  explicit TxQueueCanBus(CanController& controller) noexcept : controller_(controller) {}

  /// kOk: in a mailbox or queued. kFull: the queue is full (counted in overflows()).
  /// kError: the controller is bus-off, or the frame is not valid (see is_valid()).
  wheelload::hal::CanStatus send(const CanFrame& frame) override {
    if (!is_valid(frame) || controller_.error_status().state == CanBusState::bus_off) {
      return wheelload::hal::CanStatus::kError;
    }
    // Straight into a mailbox only when nothing waits, so frames never overtake the queue.
    if (count_ == 0) {
      switch (controller_.transmit(frame)) {
        case CanResult::ok:
          return wheelload::hal::CanStatus::kOk;
        case CanResult::tx_busy:
          break;
        default:
          return wheelload::hal::CanStatus::kError;
      }
    }
    if (count_ == Depth) {
      ++overflows_;
      return wheelload::hal::CanStatus::kFull;
    }
    queue_[(head_ + count_) % Depth] = frame;
    ++count_;
    if (count_ > high_water_) high_water_ = count_;
    return wheelload::hal::CanStatus::kOk;
  }

  /// As CanControllerBus::receive: kOk with the oldest frame, kEmpty, or kError when nothing
  /// waits and the controller is bus-off.
  wheelload::hal::CanStatus receive(CanFrame& out) override {
    if (controller_.receive(out) == CanResult::ok) {
      return wheelload::hal::CanStatus::kOk;
    }
    return controller_.error_status().state == CanBusState::bus_off ? wheelload::hal::CanStatus::kError
                                                                    : wheelload::hal::CanStatus::kEmpty;
  }

  /// Moves waiting frames into free mailboxes; returns how many moved. While the controller is
  /// bus-off the queue is dropped (its data would be stale by recovery, as the mailboxes' are).
  std::size_t service_tx() noexcept {
    if (controller_.error_status().state == CanBusState::bus_off) {
      dropped_ += static_cast<std::uint32_t>(count_);
      head_ = 0;
      count_ = 0;
      return 0;
    }
    std::size_t moved = 0;
    while (count_ > 0 && controller_.transmit(queue_[head_]) == CanResult::ok) {
      head_ = (head_ + 1) % Depth;
      --count_;
      ++moved;
    }
    return moved;
  }

  /// Frames waiting for a mailbox.
  std::size_t queued() const noexcept { return count_; }
  /// Most frames ever waiting at once (size the queue from this).
  std::size_t high_water() const noexcept { return high_water_; }
  /// send() calls refused because the queue was full.
  std::uint32_t overflows() const noexcept { return overflows_; }
  /// Queued frames dropped on bus-off.
  std::uint32_t dropped() const noexcept { return dropped_; }

 private:
  CanController& controller_;
  std::array<CanFrame, Depth> queue_{};
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  std::size_t high_water_ = 0;
  std::uint32_t overflows_ = 0;
  std::uint32_t dropped_ = 0;
};

}  // namespace wheelload::hal::mcu
