#include "wheelload/hal/mcu/can_loopback.hpp"

namespace wheelload::hal::mcu {
namespace {

constexpr std::uint16_t kErrorPassiveAbove = 127;
constexpr std::uint16_t kBusOffAbove = 255;
constexpr std::uint16_t kTxErrorStep = 8;

// Arbitration order: the bus compares the 11 base bits first, then (standard frames win a tie,
// their SRR/IDE position is dominant) the 18 extension bits. Smaller key wins.
std::uint64_t arbitration_key(const CanFrame& frame) noexcept {
  const std::uint32_t base = frame.extended ? (frame.id >> 18) : frame.id;
  const std::uint32_t extension = frame.extended ? (frame.id & 0x3FFFFu) : 0u;
  const std::uint32_t remote = frame.remote ? 1u : 0u;
  return (std::uint64_t{base} << 20) | (std::uint64_t{frame.extended ? 1u : 0u} << 19) |
         (std::uint64_t{extension} << 1) | remote;
}

}  // namespace

template <std::size_t TxLogDepth>
CanResult BasicLoopbackCanController<TxLogDepth>::transmit(const CanFrame& frame) noexcept {
  if (!is_valid(frame)) {
    return CanResult::invalid_frame;
  }
  if (state_ == CanBusState::bus_off) {
    return CanResult::bus_off;
  }
  for (Mailbox& mailbox : mailboxes_) {
    if (!mailbox.pending) {
      mailbox.frame = frame;
      mailbox.pending = true;
      return CanResult::ok;
    }
  }
  return CanResult::tx_busy;
}

template <std::size_t TxLogDepth>
CanResult BasicLoopbackCanController<TxLogDepth>::receive(CanFrame& out) noexcept {
  return rx_fifo_.pop(out) ? CanResult::ok : CanResult::empty;
}

template <std::size_t TxLogDepth>
std::size_t BasicLoopbackCanController<TxLogDepth>::free_tx_mailboxes() const noexcept {
  std::size_t free = 0;
  for (const Mailbox& mailbox : mailboxes_) {
    free += mailbox.pending ? 0u : 1u;
  }
  return free;
}

template <std::size_t TxLogDepth>
CanErrorStatus BasicLoopbackCanController<TxLogDepth>::error_status() const noexcept {
  CanErrorStatus status;
  status.tx_error_count = tec_;
  status.rx_error_count = rec_;
  status.state = state_;
  status.rx_overruns = rx_fifo_.overruns();
  status.bus_off_events = bus_off_events_;
  return status;
}

template <std::size_t TxLogDepth>
CanResult BasicLoopbackCanController<TxLogDepth>::recover() noexcept {
  if (state_ == CanBusState::bus_off) {
    tec_ = 0;
    rec_ = 0;
    state_ = CanBusState::error_active;
  }
  return CanResult::ok;
}

template <std::size_t TxLogDepth>
std::size_t BasicLoopbackCanController<TxLogDepth>::complete_transmissions(std::uint64_t now_us) noexcept {
  std::size_t sent = 0;
  while (state_ != CanBusState::bus_off) {
    Mailbox* winner = nullptr;
    for (Mailbox& mailbox : mailboxes_) {
      if (mailbox.pending &&
          (winner == nullptr || arbitration_key(mailbox.frame) < arbitration_key(winner->frame))) {
        winner = &mailbox;
      }
    }
    if (winner == nullptr) {
      break;
    }
    winner->pending = false;
    tx_log_[sent_count_ % kTxLogDepth] = winner->frame;
    ++sent_count_;
    ++sent;
    if (tec_ > 0) {
      --tec_;  // ISO 11898-1: a successful transmission decrements TEC
    }
    update_state();
    if (loopback_) {
      CanFrame echo = winner->frame;
      echo.timestamp_us = now_us;
      deliver_from_isr(echo);
    }
  }
  return sent;
}

template <std::size_t TxLogDepth>
void BasicLoopbackCanController<TxLogDepth>::set_script(const ScriptedCanFrame* frames, std::size_t count) noexcept {
  script_ = frames;
  script_count_ = frames != nullptr ? count : 0;
  script_next_ = 0;
}

template <std::size_t TxLogDepth>
std::size_t BasicLoopbackCanController<TxLogDepth>::advance_to(std::uint64_t now_us) noexcept {
  std::size_t delivered = 0;
  while (script_next_ < script_count_ && script_[script_next_].at_us <= now_us) {
    CanFrame frame = script_[script_next_].frame;
    frame.timestamp_us = script_[script_next_].at_us;
    deliver_from_isr(frame);
    ++script_next_;
    ++delivered;
  }
  return delivered;
}

template <std::size_t TxLogDepth>
bool BasicLoopbackCanController<TxLogDepth>::deliver_from_isr(const CanFrame& frame) noexcept {
  if (state_ == CanBusState::bus_off) {
    return false;
  }
  if (!rx_fifo_.push_from_isr(frame)) {
    return false;
  }
  // ISO 11898-1: a successful reception decrements REC by 1, or brings it from above 127
  // back to a value between 119 and 127 (119 here).
  if (rec_ > kErrorPassiveAbove) {
    rec_ = 119;
  } else if (rec_ > 0) {
    --rec_;
  }
  update_state();
  return true;
}

template <std::size_t TxLogDepth>
void BasicLoopbackCanController<TxLogDepth>::inject_tx_error() noexcept {
  if (state_ == CanBusState::bus_off) {
    return;
  }
  tec_ = static_cast<std::uint16_t>(tec_ + kTxErrorStep);
  if (tec_ > kBusOffAbove) {
    tec_ = kBusOffAbove + 1;
  }
  update_state();
}

template <std::size_t TxLogDepth>
void BasicLoopbackCanController<TxLogDepth>::inject_rx_error() noexcept {
  if (state_ == CanBusState::bus_off) {
    return;
  }
  if (rec_ < 255) {
    ++rec_;
  }
  update_state();
}

template <std::size_t TxLogDepth>
const CanFrame& BasicLoopbackCanController<TxLogDepth>::sent(std::size_t i) const noexcept {
  return tx_log_[(sent_count_ - 1u - i) % kTxLogDepth];
}

template <std::size_t TxLogDepth>
void BasicLoopbackCanController<TxLogDepth>::update_state() noexcept {
  if (tec_ > kBusOffAbove) {
    if (state_ != CanBusState::bus_off) {
      ++bus_off_events_;
      for (Mailbox& mailbox : mailboxes_) {
        mailbox.pending = false;
      }
    }
    state_ = CanBusState::bus_off;
  } else if (tec_ > kErrorPassiveAbove || rec_ > kErrorPassiveAbove) {
    state_ = CanBusState::error_passive;
  } else {
    state_ = CanBusState::error_active;
  }
}

// The self-tests' controller (32 sent frames readable) and the firmware image's (ecu_firmware reads
// nothing back: one slot).
template class BasicLoopbackCanController<32>;
template class BasicLoopbackCanController<1>;

}  // namespace wheelload::hal::mcu
