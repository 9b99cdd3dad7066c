#pragma once
/// LoopbackCanController: stands in for a CAN controller on boards without one, such as QEMU's
/// MPS2 boards, so that the application and its CAN code run unchanged on the emulated target.
///
/// It models what the application can observe through CanController: mailboxes that fill and
/// drain, an RX FIFO filled "from the interrupt", lost frames, and ISO 11898-1 error counters.
/// It does not model bit timing or arbitration against other nodes. It is an FD controller
/// (M_CAN-style, FD operation enabled): CAN FD frames of up to 64 bytes pass like classic ones.
///
/// RAM: every slot holds a whole hal::CanFrame (kCanFrameBytes, 88 bytes with the 64-byte FD
/// payload): RX FIFO 32 x 88 = 2,816 bytes, transmit log TxLogDepth x 88 (LoopbackCanController,
/// the self-tests': 32 x 88 = 2,816; a real driver has no such log, and the firmware image, which
/// reads nothing back, keeps one frame: BasicLoopbackCanController<1>), mailboxes 3 x 96.
/// The RX FIFO's 31 frames are about 25 ms of the CAN FD profile's input (WL_SENSOR_FD at 1 kHz
/// plus about 0.2 classic frames a millisecond), so a main loop that drains it every 1 ms tick
/// has a wide margin; a real driver keeps the message RAM's
/// hardware FIFO (M_CAN: up to 64 elements of 72 bytes) and a software queue of the same
/// order.

#include "wheelload/hal/mcu/can_controller.hpp"

#include <cstddef>
#include <cstdint>

namespace wheelload::hal::mcu {

/// A frame that the scripted "bus" delivers once the board clock reaches `at_us`.
struct ScriptedCanFrame {
  std::uint64_t at_us = 0;
  CanFrame frame;
};

/// TxLogDepth: the sent frames kept for sent() (explicitly instantiated for 32 and 1, can_loopback.cpp).
template <std::size_t TxLogDepth>
class BasicLoopbackCanController final : public CanController {
 public:
  /// RX FIFO depth (holds kRxFifoDepth - 1 frames, like a hardware FIFO plus a software queue).
  static constexpr std::size_t kRxFifoDepth = 32;
  /// Frames kept in the transmit log (oldest dropped first).
  static constexpr std::size_t kTxLogDepth = TxLogDepth;
  static_assert(TxLogDepth > 0, "sent(0) needs one slot");

  /// `loopback`: every frame sent also arrives in the RX FIFO, as in a controller's loopback
  /// test mode. Off, sent frames only go to the transmit log.
  explicit BasicLoopbackCanController(bool loopback = true) noexcept : loopback_(loopback) {}
  ~BasicLoopbackCanController() = default;

  // CanController
  CanResult transmit(const CanFrame& frame) noexcept override;
  CanResult receive(CanFrame& out) noexcept override;
  std::size_t free_tx_mailboxes() const noexcept override;
  CanErrorStatus error_status() const noexcept override;
  /// Rejoins at once (no 128 x 11 recessive bits to wait for): error-active, both counters 0.
  CanResult recover() noexcept override;

  // The "bus" side, called by the board glue or a test.

  /// Sends every pending mailbox, lowest identifier first (extended and standard compared by
  /// their arbitration fields), as the bus would. Each sent frame goes to the transmit log, and
  /// to the RX FIFO stamped with `now_us` when loopback is on; each counts as a successful
  /// transmission (TEC - 1). Returns the number of frames sent. Nothing is sent while bus-off.
  std::size_t complete_transmissions(std::uint64_t now_us) noexcept;

  /// Gives the frames the scripted bus will deliver, sorted by at_us. The array must outlive
  /// the controller's use of it; frames are not copied. Replaces an earlier script.
  void set_script(const ScriptedCanFrame* frames, std::size_t count) noexcept;

  /// Delivers every scripted frame with at_us <= now_us through deliver_from_isr(), stamped
  /// with its at_us. Returns how many were delivered (dropped ones included). Call with
  /// non-decreasing now_us.
  std::size_t advance_to(std::uint64_t now_us) noexcept;

  /// What the RX interrupt of a real controller does with a received frame (timestamp_us
  /// already set): into the FIFO, or counted as an overrun when full; a successful reception
  /// lowers REC. Ignored while bus-off. Returns false when the frame was not stored.
  bool deliver_from_isr(const CanFrame& frame) noexcept;

  /// A transmission that failed with an error frame: TEC + 8; at TEC > 255 the controller goes
  /// bus-off and the pending mailboxes are aborted (their data would be stale by recovery).
  void inject_tx_error() noexcept;
  /// A reception that failed with an error frame: REC + 1 (saturating at 255).
  void inject_rx_error() noexcept;

  /// Frames sent since construction (also those no longer in the log).
  std::uint32_t sent_count() const noexcept { return sent_count_; }
  /// The i-th most recent sent frame, i = 0 newest; i < sent_count() and i < kTxLogDepth.
  const CanFrame& sent(std::size_t i) const noexcept;
  /// Scripted frames not yet delivered.
  std::size_t script_remaining() const noexcept { return script_count_ - script_next_; }

 private:
  struct Mailbox {
    CanFrame frame;
    bool pending = false;
  };

  void update_state() noexcept;

  bool loopback_;
  std::array<Mailbox, kTxMailboxes> mailboxes_{};
  CanRxFifo<kRxFifoDepth> rx_fifo_;
  std::array<CanFrame, kTxLogDepth> tx_log_{};
  std::uint32_t sent_count_ = 0;
  const ScriptedCanFrame* script_ = nullptr;
  std::size_t script_count_ = 0;
  std::size_t script_next_ = 0;
  std::uint16_t tec_ = 0;
  std::uint16_t rec_ = 0;
  CanBusState state_ = CanBusState::error_active;
  std::uint32_t bus_off_events_ = 0;
};

extern template class BasicLoopbackCanController<32>;
extern template class BasicLoopbackCanController<1>;

/// The self-tests' controller: the last 32 frames sent readable through sent().
using LoopbackCanController = BasicLoopbackCanController<32>;

}  // namespace wheelload::hal::mcu
