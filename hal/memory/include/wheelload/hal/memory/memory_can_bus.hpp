#pragma once
/// MemoryCanBus: an in-memory CAN bus for host tests and the demo. One hub, several nodes; each
/// node is a hal::CanBus endpoint. A frame sent by one node is delivered to the receive queue of
/// every other node (and to the sender's own queue only when that node has loopback on), stamped
/// with the hub's time. Time is injected with set_time_us(): the hub never reads a clock.
///
/// Capacities are fixed at construction (node count, receive-queue depth, number of delayed
/// frames in flight); nothing is allocated after the constructor, so send() and receive() never
/// allocate. A fault filter (std::function: host only) sees every delivery and may drop,
/// duplicate, delay or alter it; a send hook may refuse a send (TX mailbox full, bus off).
///
/// What send() returns: a real CAN bus has no "full" other than the sender's TX mailboxes, and
/// arbitration always completes at once here, so send() returns kOk and each receiver whose
/// queue is full drops the frame and counts it (dropped_frames), as a controller's RX FIFO
/// overrun would. Only the send hook makes send() return kFull / kError / kClosed.
///
/// Not thread-safe: one thread drives the hub and all its nodes.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "wheelload/hal/can_bus.hpp"

namespace wheelload::hal::memory {

/// What the fault filter decides for one delivery (one frame to one receiving node).
struct FaultDecision {
  /// Copies delivered: 0 drops the frame, 1 is normal, 2 or more duplicates it (the copies
  /// arrive back to back, with the same timestamp).
  std::uint8_t copies = 1;
  /// Delivery delay in microseconds of hub time: 0 delivers at once; otherwise the frame is held
  /// and delivered by the first set_time_us() that reaches send time + delay_us, its
  /// timestamp_us moved on by delay_us (so an unaltered frame is stamped with its due time).
  std::uint64_t delay_us = 0;
};

/// Per-node counters since construction (or reset_counters()).
struct MemoryNodeCounters {
  std::uint64_t frames_sent = 0;       ///< send() calls that returned kOk
  std::uint64_t sends_refused = 0;     ///< send() calls refused: invalid frames and the send hook
  std::uint64_t frames_delivered = 0;  ///< frames put into this node's receive queue
  std::uint64_t frames_received = 0;   ///< frames taken out by receive()
  std::uint64_t dropped_frames = 0;    ///< frames lost because this node's queue was full
};

/// Hub-wide fault-injection counters.
struct MemoryHubCounters {
  std::uint64_t filter_dropped = 0;     ///< deliveries the filter dropped (copies = 0)
  std::uint64_t filter_duplicated = 0;  ///< extra copies the filter added
  std::uint64_t filter_delayed = 0;     ///< deliveries held back by the filter
  std::uint64_t delay_overflow = 0;     ///< delayed deliveries lost: the delay store was full
};

class MemoryCanBus {
 public:
  /// A node's endpoint: the CanBus the code under test holds. Owned by the hub.
  class Node final : public CanBus {
   public:
    Node(const Node&) = delete;
    Node& operator=(const Node&) = delete;

    /// Delivers `frame` to the other nodes (see the class comment); frame.timestamp_us is
    /// ignored (each delivery is stamped with hub time). Returns kOk, or what the send hook
    /// returned when it refused the frame. CAN FD frames (fd=true, length one of
    /// is_fd_length(), brs as sent) are delivered like classic ones: the hub is an FD bus. An
    /// invalid frame (a classic dlc > 8, an FD length not is_fd_length(), an FD remote frame,
    /// brs on a classic frame, standard id > 0x7FF, extended id > 0x1FFFFFFF) is refused with
    /// kError, delivers nothing and counts in sends_refused. Error frames are delivered as sent
    /// (a test may inject them this way).
    CanStatus send(const CanFrame& frame) override;
    /// Takes the oldest frame of this node's queue (kOk) or returns kEmpty.
    CanStatus receive(CanFrame& out) override;

    std::size_t index() const noexcept { return index_; }
    /// Frames waiting in this node's queue.
    std::size_t queued() const noexcept { return count_; }
    const MemoryNodeCounters& counters() const noexcept { return counters_; }

   private:
    friend class MemoryCanBus;
    Node(MemoryCanBus& hub, std::size_t index, std::size_t depth);
    bool push(const CanFrame& frame) noexcept;

    MemoryCanBus* hub_;
    std::size_t index_;
    std::vector<CanFrame> ring_;  // sized once in the constructor
    std::size_t head_ = 0;
    std::size_t count_ = 0;
    bool loopback_ = false;
    MemoryNodeCounters counters_;
  };

  /// Sees each delivery before it happens: `from` sends, `to` would receive, `frame` is that
  /// receiver's copy (already stamped with the hub time; the filter may change any field, and
  /// a changed timestamp_us is kept). Must not call back into the hub.
  using FaultFilter =
      std::function<FaultDecision(std::size_t from, std::size_t to, CanFrame& frame)>;
  /// Called at the start of every send(); returning anything but kOk refuses the frame
  /// (nothing delivered) and send() returns that status. Must not call back into the hub.
  using SendHook = std::function<CanStatus(std::size_t from, const CanFrame& frame)>;

  /// `node_count` >= 1 nodes, each with a receive queue of `rx_queue_depth` >= 1 frames;
  /// `delay_capacity` delayed deliveries can be in flight at once (only used by the filter).
  explicit MemoryCanBus(std::size_t node_count, std::size_t rx_queue_depth = 64,
                        std::size_t delay_capacity = 256);
  MemoryCanBus(const MemoryCanBus&) = delete;
  MemoryCanBus& operator=(const MemoryCanBus&) = delete;

  std::size_t node_count() const noexcept { return nodes_.size(); }
  std::size_t rx_queue_depth() const noexcept { return depth_; }
  /// Node `i` < node_count(); the reference stays valid for the hub's lifetime.
  Node& node(std::size_t i) { return *nodes_.at(i); }
  const Node& node(std::size_t i) const { return *nodes_.at(i); }

  /// Sets the hub time in microseconds (any epoch; normally the simulation time) and delivers
  /// every delayed frame now due, in due-time order (ties in send order). Time may only move
  /// forward: an earlier value is ignored.
  void set_time_us(std::uint64_t now_us) noexcept;
  std::uint64_t time_us() const noexcept { return now_us_; }

  /// Loopback on node `i`: its own frames also arrive in its queue (like CAN_RAW_RECV_OWN_MSGS).
  void set_loopback(std::size_t i, bool on) { nodes_.at(i)->loopback_ = on; }

  /// Installs (or, with an empty function, removes) the fault filter / send hook.
  void set_fault_filter(FaultFilter filter) { filter_ = std::move(filter); }
  void set_send_hook(SendHook hook) { send_hook_ = std::move(hook); }

  /// Delayed deliveries not yet due.
  std::size_t delayed_in_flight() const noexcept { return delayed_count_; }
  const MemoryHubCounters& counters() const noexcept { return counters_; }
  /// Zeroes the hub's and every node's counters (queues are kept).
  void reset_counters() noexcept;

 private:
  struct Delayed {
    std::uint64_t due_us = 0;
    std::uint64_t sequence = 0;  // send order, to keep ties stable
    std::size_t to = 0;
    CanFrame frame;
  };

  CanStatus send_from(std::size_t from, const CanFrame& frame);
  void deliver(std::size_t from, std::size_t to, const CanFrame& frame);

  std::size_t depth_;
  std::vector<std::unique_ptr<Node>> nodes_;  // filled in the constructor, never resized
  std::vector<Delayed> delayed_;  // capacity fixed; slots [0, delayed_count_) in use
  std::size_t delayed_count_ = 0;
  std::uint64_t sequence_ = 0;
  std::uint64_t now_us_ = 0;
  FaultFilter filter_;
  SendHook send_hook_;
  MemoryHubCounters counters_;
};

}  // namespace wheelload::hal::memory
