#include "wheelload/hal/memory/memory_can_bus.hpp"

#include <stdexcept>

namespace wheelload::hal::memory {

MemoryCanBus::Node::Node(MemoryCanBus& hub, std::size_t index, std::size_t depth)
    : hub_(&hub), index_(index), ring_(depth) {}

CanStatus MemoryCanBus::Node::send(const CanFrame& frame) { return hub_->send_from(index_, frame); }

CanStatus MemoryCanBus::Node::receive(CanFrame& out) {
  if (count_ == 0) return CanStatus::kEmpty;
  out = ring_[head_];
  head_ = (head_ + 1) % ring_.size();
  --count_;
  ++counters_.frames_received;
  return CanStatus::kOk;
}

bool MemoryCanBus::Node::push(const CanFrame& frame) noexcept {
  if (count_ == ring_.size()) {
    // An RX FIFO overrun: the new frame is the one lost, as in most CAN controllers.
    ++counters_.dropped_frames;
    return false;
  }
  ring_[(head_ + count_) % ring_.size()] = frame;
  ++count_;
  ++counters_.frames_delivered;
  return true;
}

MemoryCanBus::MemoryCanBus(std::size_t node_count, std::size_t rx_queue_depth,
                           std::size_t delay_capacity)
    : depth_(rx_queue_depth), delayed_(delay_capacity) {
  if (node_count == 0) throw std::invalid_argument("MemoryCanBus: node_count must be >= 1");
  if (rx_queue_depth == 0) throw std::invalid_argument("MemoryCanBus: rx_queue_depth must be >= 1");
  nodes_.reserve(node_count);
  // Node's constructor is private to the hub, hence new rather than make_unique.
  for (std::size_t i = 0; i < node_count; ++i) {
    nodes_.push_back(std::unique_ptr<Node>(new Node(*this, i, rx_queue_depth)));
  }
}

CanStatus MemoryCanBus::send_from(std::size_t from, const CanFrame& frame) {
  Node& sender = *nodes_[from];
  // A frame no controller could put on the wire (SocketCAN, the MCU controllers and the candump
  // writer refuse the same ones): delivering it would let a test pass that fails on a real bus.
  const std::uint32_t id_limit = frame.extended ? 0x1FFFFFFFu : 0x7FFu;
  const bool length_ok = frame.fd ? is_fd_length(frame.dlc) : frame.dlc <= 8;
  if (!length_ok || frame.id > id_limit || (frame.fd && frame.remote) || (!frame.fd && frame.brs)) {
    ++sender.counters_.sends_refused;
    return CanStatus::kError;
  }
  if (send_hook_) {
    const CanStatus verdict = send_hook_(from, frame);
    if (verdict != CanStatus::kOk) {
      ++sender.counters_.sends_refused;
      return verdict;
    }
  }
  ++sender.counters_.frames_sent;
  for (std::size_t to = 0; to < nodes_.size(); ++to) {
    if (to != from || sender.loopback_) deliver(from, to, frame);
  }
  return CanStatus::kOk;
}

void MemoryCanBus::deliver(std::size_t from, std::size_t to, const CanFrame& frame) {
  CanFrame copy = frame;
  copy.timestamp_us = now_us_;
  FaultDecision decision;
  if (filter_) decision = filter_(from, to, copy);
  if (decision.copies == 0) {
    ++counters_.filter_dropped;
    return;
  }
  counters_.filter_duplicated += decision.copies - 1u;
  if (decision.delay_us == 0) {
    for (unsigned k = 0; k < decision.copies; ++k) nodes_[to]->push(copy);
    return;
  }
  ++counters_.filter_delayed;
  copy.timestamp_us += decision.delay_us;
  for (unsigned k = 0; k < decision.copies; ++k) {
    if (delayed_count_ == delayed_.size()) {
      ++counters_.delay_overflow;
      continue;
    }
    delayed_[delayed_count_++] = Delayed{now_us_ + decision.delay_us, sequence_++, to, copy};
  }
}

void MemoryCanBus::set_time_us(std::uint64_t now_us) noexcept {
  if (now_us < now_us_) return;
  now_us_ = now_us;
  // A linear scan per released frame: the store is small and this keeps it allocation-free.
  while (delayed_count_ > 0) {
    std::size_t best = delayed_count_;
    for (std::size_t i = 0; i < delayed_count_; ++i) {
      const Delayed& d = delayed_[i];
      if (d.due_us > now_us_) continue;
      if (best == delayed_count_ || d.due_us < delayed_[best].due_us ||
          (d.due_us == delayed_[best].due_us && d.sequence < delayed_[best].sequence)) {
        best = i;
      }
    }
    if (best == delayed_count_) break;
    const Delayed due = delayed_[best];
    delayed_[best] = delayed_[--delayed_count_];
    nodes_[due.to]->push(due.frame);
  }
}

void MemoryCanBus::reset_counters() noexcept {
  counters_ = MemoryHubCounters{};
  for (auto& n : nodes_) n->counters_ = MemoryNodeCounters{};
}

}  // namespace wheelload::hal::memory
