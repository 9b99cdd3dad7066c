#pragma once
/// The hal::CanBus contract as one set of checks that every backend runs (issue 12; in the
/// spirit of Zephyr's tests/drivers/can/api): the memory bus and the candump writer + replay
/// pair in gtest (tests/contract/test_can_bus_contract.cpp), SocketCAN on vcan0 in the VM
/// (hal/socketcan/tools/can_echo_check.cpp), the MCU controller boundary on the Cortex-M target
/// (tests/target/can_bus_contract_selftest.cpp).
///
/// Freestanding on purpose, so that the same text compiles for the target: no heap, no
/// exceptions, no iostream, no gtest; only <cstddef>, <cstdint> and hal/can_bus.hpp. Each check
/// returns a CheckResult with a static message; a runner prints it its own way.
///
/// A backend takes part through a CanBusFixture: a "loopback pair", one endpoint that sends and
/// one that receives what was sent (two nodes of a hub, two sockets, a log writer and a replay of
/// its log, or one controller in loopback mode). What a backend cannot do, or documents doing
/// differently, it declares in CanBusCapabilities, and the checks that need it are reported as
/// skipped with the fixture's reason.
#include <cstddef>
#include <cstdint>

#include "wheelload/hal/can_bus.hpp"

namespace wheelload::contract {

/// One capability a backend may lack: `supported`, or the reason it is not (a static string).
struct Capability {
  bool supported = true;
  const char* why_not = "";
};

/// What a backend can do and how it says "nothing more". Defaults: a plain two-node bus.
struct CanBusCapabilities {
  /// Frames that can be sent between two deliver() calls and all be accepted (kOk) and then
  /// received (the smallest of the TX queue and the RX queue). Checks send in chunks of this.
  std::size_t max_batch = 8;
  /// What receive() returns when nothing is pending (kEmpty; a replay at the end of its log
  /// returns kClosed, as ReplayCanBus documents).
  hal::CanStatus idle_status = hal::CanStatus::kEmpty;
  /// How far a receive stamp may lie outside [now_us() before the send, now_us() after the
  /// receive] (two clocks read one after the other, e.g. SocketCAN's realtime-to-monotonic step).
  std::uint64_t stamp_slack_us = 0;
  /// The sender and the receiver are different endpoints, so the contract can check that the
  /// sender does not get its own frames back (a single bus in loopback mode cannot).
  Capability separate_endpoints;
  /// Frames with different ids arrive in send order (a controller with several TX mailboxes
  /// sends the pending ones lowest id first, as arbitration does). Unsupported, the other
  /// checks accept any arrival order that keeps the order of each id.
  Capability order_across_ids;
  /// The receive stamp is the backend's, whatever timestamp_us the sent frame carried.
  Capability restamps_sent_frames;
  /// send() of an error frame (error=true) delivers it; unsupported: refused with kError (a
  /// controller reports error frames, software cannot send them).
  Capability sends_error_frames{false, "error frames cannot be sent: refused with kError"};
  /// send() returns kFull once this many frames wait for deliver(), and nothing is lost: the
  /// refused frame is not delivered, the accepted ones are. 0: send() never says kFull.
  std::size_t tx_capacity = 0;
  const char* why_never_full = "send() never returns kFull on this backend";
  /// CAN FD frames (fd=true, every is_fd_length() up to 64 bytes, brs kept) are delivered
  /// unchanged, mixed with classic ones; unsupported (a classic-only backend or interface),
  /// send() refuses an FD frame with kError and sends nothing (never a truncated frame).
  Capability fd_frames{false, "a classic-only backend: FD frames are refused with kError"};
};

/// One backend's loopback pair. Runners create one, and every check starts with reset().
class CanBusFixture {
 public:
  /// A fresh pair: nothing pending, nothing in flight, empty queues.
  virtual void reset() = 0;
  /// The endpoint frames are sent on.
  virtual hal::CanBus& sender() = 0;
  /// The endpoint that receives what sender() sent (may be the same object; may be a new
  /// object after deliver(), e.g. a replay of the log written since the last deliver()).
  virtual hal::CanBus& receiver() = 0;
  /// Makes what was sent since the last call receivable: completes the transmissions, moves
  /// the bus clock on, reads the log. Sending again after it must work.
  virtual void deliver() = 0;
  /// Takes the next frame that is on its way (a backend with a real kernel in between waits a
  /// while for it); returns what receiver().receive() returned last.
  virtual hal::CanStatus receive_sent(hal::CanFrame& out) { return receiver().receive(out); }
  /// The bus clock receive stamps are on, in microseconds.
  virtual std::uint64_t now_us() = 0;
  virtual const CanBusCapabilities& capabilities() const = 0;

 protected:
  CanBusFixture() = default;
  ~CanBusFixture() = default;
};

enum class Outcome : std::uint8_t { kPass, kFail, kSkip };

/// What a check found. On kFail, `message` says what went wrong and, when a frame is to blame,
/// `have_frames` is set with the frame sent (`expected`) and the one received (`got`; all zero
/// when nothing came). On kSkip, `message` is the fixture's reason.
struct CheckResult {
  Outcome outcome = Outcome::kPass;
  const char* message = "";
  bool have_frames = false;
  hal::CanFrame expected;
  hal::CanFrame got;
  hal::CanStatus status = hal::CanStatus::kOk;  ///< the status that failed the check, if one did
};

/// One entry of the contract.
struct ContractCheck {
  const char* name;  ///< an identifier: [a-z_]+
  const char* what;  ///< one line: the promise it checks
  CheckResult (*run)(CanBusFixture& fixture);
};

namespace detail {

inline CheckResult pass() { return CheckResult{}; }

inline CheckResult fail(const char* message, hal::CanStatus status = hal::CanStatus::kOk) {
  CheckResult r;
  r.outcome = Outcome::kFail;
  r.message = message;
  r.status = status;
  return r;
}

inline CheckResult fail_frames(const char* message, const hal::CanFrame& expected,
                               const hal::CanFrame& got, hal::CanStatus status = hal::CanStatus::kOk) {
  CheckResult r = fail(message, status);
  r.have_frames = true;
  r.expected = expected;
  r.got = got;
  return r;
}

inline CheckResult skip(const char* why) {
  CheckResult r;
  r.outcome = Outcome::kSkip;
  r.message = why;
  return r;
}

inline hal::CanFrame make(std::uint32_t id, bool extended, std::uint8_t dlc, std::uint8_t seed) {
  hal::CanFrame f;
  f.id = id;
  f.extended = extended;
  f.dlc = dlc;
  for (std::uint8_t i = 0; i < dlc && i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(seed + 0x11u * i);
  return f;
}

/// A CAN FD frame of `len` bytes (one of is_fd_length()), every byte different from its
/// neighbours so a shifted or cut payload shows.
inline hal::CanFrame make_fd(std::uint32_t id, bool extended, std::uint8_t len, std::uint8_t seed, bool brs) {
  hal::CanFrame f;
  f.id = id;
  f.extended = extended;
  f.fd = true;
  f.brs = brs;
  f.dlc = len;
  for (std::uint8_t i = 0; i < len && i < hal::kCanFdMaxLength; ++i) {
    f.data[i] = static_cast<std::uint8_t>(seed + 0x07u * i + (i >> 3));
  }
  return f;
}

inline hal::CanFrame make_remote(std::uint32_t id, bool extended, std::uint8_t dlc) {
  hal::CanFrame f;
  f.id = id;
  f.extended = extended;
  f.remote = true;
  f.dlc = dlc;
  return f;
}

/// The same frame on the bus: id, format, remote/error/fd/brs flags, dlc and the dlc data bytes
/// (up to 64 for an FD frame; a remote frame carries no data; an error frame's format bit means
/// nothing: backends report error frames with extended=false).
inline bool same_frame(const hal::CanFrame& a, const hal::CanFrame& b) {
  if (a.id != b.id || a.remote != b.remote || a.error != b.error || a.dlc != b.dlc) return false;
  if (a.fd != b.fd || a.brs != b.brs) return false;
  if (!a.error && a.extended != b.extended) return false;
  if (a.remote) return true;
  for (std::uint8_t i = 0; i < a.dlc && i < hal::kCanFdMaxLength; ++i) {
    if (a.data[i] != b.data[i]) return false;
  }
  return true;
}

/// The frames of one id and format keep their order on every bus; frames of different ids only
/// where the fixture says so (order_across_ids).
inline bool same_stream(const hal::CanFrame& a, const hal::CanFrame& b) {
  return a.id == b.id && a.error == b.error && (a.error || a.extended == b.extended);
}

/// Sends `frames` in chunks of max_batch; after each chunk deliver() and receive the chunk back,
/// unchanged, then nothing more: in send order, or, where order_across_ids is not supported, in
/// any order that keeps the order of each id. Receive stamps must lie within the bus clock's
/// window and not go back. `changed_message` says what a changed frame means.
inline CheckResult exchange(CanBusFixture& fx, const hal::CanFrame* frames, std::size_t count,
                            const char* changed_message) {
  const CanBusCapabilities& caps = fx.capabilities();
  const bool ordered = caps.order_across_ids.supported;
  constexpr std::size_t kMaxUnorderedChunk = 32;  // the matching below keeps a flag per frame
  std::size_t batch = caps.max_batch == 0 ? 1 : caps.max_batch;
  if (!ordered && batch > kMaxUnorderedChunk) batch = kMaxUnorderedChunk;
  std::uint64_t last_stamp_us = 0;
  bool have_stamp = false;
  for (std::size_t first = 0; first < count; first += batch) {
    const std::size_t n = count - first < batch ? count - first : batch;
    const hal::CanFrame* chunk = frames + first;
    const std::uint64_t before_us = fx.now_us();
    for (std::size_t i = 0; i < n; ++i) {
      const hal::CanStatus s = fx.sender().send(chunk[i]);
      if (s != hal::CanStatus::kOk) return fail_frames("send() refused a valid frame", chunk[i], hal::CanFrame{}, s);
    }
    fx.deliver();
    bool matched[kMaxUnorderedChunk] = {};
    for (std::size_t i = 0; i < n; ++i) {
      hal::CanFrame got;
      const hal::CanStatus r = fx.receive_sent(got);
      // The frame expected next: in order, the i-th; otherwise the first not yet received.
      std::size_t next = i;
      if (!ordered) {
        next = 0;
        while (next < n && matched[next]) ++next;
      }
      if (r != hal::CanStatus::kOk) {
        return fail_frames("a frame that was sent did not arrive", chunk[next], hal::CanFrame{}, r);
      }
      if (ordered) {
        if (!same_frame(chunk[i], got)) return fail_frames(changed_message, chunk[i], got);
      } else {
        // The first unmatched frame of its id must be this one.
        std::size_t k = 0;
        while (k < n && (matched[k] || !same_stream(chunk[k], got))) ++k;
        if (k == n || !same_frame(chunk[k], got)) return fail_frames(changed_message, chunk[k == n ? next : k], got);
        matched[k] = true;
      }
      const std::uint64_t after_us = fx.now_us();
      if (got.timestamp_us + caps.stamp_slack_us < before_us ||
          got.timestamp_us > after_us + caps.stamp_slack_us) {
        return fail_frames("the receive stamp is not on the bus clock between send and receive", chunk[next], got);
      }
      if (have_stamp && got.timestamp_us < last_stamp_us) {
        return fail_frames("receive stamps went back", chunk[next], got);
      }
      last_stamp_us = got.timestamp_us;
      have_stamp = true;
    }
    hal::CanFrame extra;
    const hal::CanStatus idle = fx.receiver().receive(extra);
    if (idle != caps.idle_status) {
      return idle == hal::CanStatus::kOk
                 ? fail_frames("a frame arrived that was not sent (or arrived twice)", hal::CanFrame{}, extra)
                 : fail("receive() with nothing pending did not return the idle status", idle);
    }
  }
  return pass();
}

/// Sends `bad` (which must be refused with kError), then a valid marker frame: the marker must
/// arrive, alone, so the refused frame went nowhere and did not block the bus.
inline CheckResult refused_then_marker(CanBusFixture& fx, const hal::CanFrame& bad,
                                       const char* accepted_message) {
  const hal::CanStatus s = fx.sender().send(bad);
  if (s != hal::CanStatus::kError) return fail_frames(accepted_message, bad, hal::CanFrame{}, s);
  const hal::CanFrame marker = make(0x321, false, 2, 0x42);
  return exchange(fx, &marker, 1, "the frame sent after a refused one came back changed");
}

// ---- the checks ------------------------------------------------------------------------------

inline CheckResult idle_when_nothing_sent(CanBusFixture& fx) {
  hal::CanFrame got;
  const hal::CanStatus s = fx.receiver().receive(got);
  if (s == fx.capabilities().idle_status) return pass();
  return s == hal::CanStatus::kOk ? fail_frames("a fresh receiver returned a frame", hal::CanFrame{}, got)
                                  : fail("a fresh receiver did not return the idle status", s);
}

inline CheckResult standard_ids(CanBusFixture& fx) {
  const hal::CanFrame frames[] = {make(0x000, false, 8, 0x01), make(0x001, false, 8, 0x02),
                                  make(0x123, false, 8, 0x03), make(0x555, false, 8, 0x04),
                                  make(0x7FF, false, 8, 0x05)};
  return exchange(fx, frames, sizeof frames / sizeof frames[0],
                  "a standard (11-bit) frame came back changed");
}

inline CheckResult extended_ids(CanBusFixture& fx) {
  // 0x42 and 0x7FF fit in 11 bits: they must stay extended frames.
  const hal::CanFrame frames[] = {make(0x00000000u, true, 8, 0x10), make(0x00000042u, true, 8, 0x20),
                                  make(0x000007FFu, true, 8, 0x30), make(0x00000800u, true, 8, 0x40),
                                  make(0x18FEEA17u, true, 8, 0x50), make(0x1FFFFFFFu, true, 8, 0x60)};
  return exchange(fx, frames, sizeof frames / sizeof frames[0],
                  "an extended (29-bit) frame came back changed");
}

inline CheckResult dlc_0_to_8(CanBusFixture& fx) {
  hal::CanFrame frames[18];
  for (std::uint8_t dlc = 0; dlc <= 8; ++dlc) {
    frames[2 * dlc] = make(0x123, false, dlc, static_cast<std::uint8_t>(0xA0 + dlc));
    frames[2 * dlc + 1] = make(0x18FEEA17u, true, dlc, static_cast<std::uint8_t>(0x0F + dlc));
  }
  return exchange(fx, frames, 18, "a frame with dlc 0..8 came back with another dlc or data");
}

inline CheckResult data_bytes_kept(CanBusFixture& fx) {
  // Every byte value once, in 32 frames of 8 bytes; the odd frames in reverse so that no byte
  // sits at the same position every time.
  hal::CanFrame frames[32];
  for (std::size_t k = 0; k < 32; ++k) {
    frames[k] = make(static_cast<std::uint32_t>(0x100 + k), (k % 2) != 0, 8, 0);
    for (std::size_t i = 0; i < 8; ++i) {
      const std::size_t v = 8 * k + ((k % 2) != 0 ? 7 - i : i);
      frames[k].data[i] = static_cast<std::uint8_t>(v);
    }
  }
  return exchange(fx, frames, 32, "a data byte came back changed");
}

inline CheckResult remote_frames(CanBusFixture& fx) {
  const hal::CanFrame frames[] = {make_remote(0x7FF, false, 0), make_remote(0x123, false, 3),
                                  make_remote(0x18EAFF00u, true, 3), make_remote(0x1FFFFFFFu, true, 8)};
  return exchange(fx, frames, sizeof frames / sizeof frames[0],
                  "a remote frame came back changed (remote flag, id, format or dlc)");
}

inline CheckResult same_id_in_order(CanBusFixture& fx) {
  hal::CanFrame frames[24];
  for (std::size_t k = 0; k < 24; ++k) {
    frames[k] = make(0x18FEF100u, true, 2, 0);
    frames[k].data[0] = static_cast<std::uint8_t>(k);
    frames[k].data[1] = static_cast<std::uint8_t>(0xFF - k);
  }
  return exchange(fx, frames, 24, "frames of one id did not arrive in send order");
}

inline CheckResult order_across_ids(CanBusFixture& fx) {
  const Capability& c = fx.capabilities().order_across_ids;
  if (!c.supported) return skip(c.why_not);
  // Falling ids, standard and extended mixed: arbitration would reverse them.
  hal::CanFrame frames[12];
  for (std::size_t k = 0; k < 12; ++k) {
    frames[k] = (k % 2) == 0 ? make(static_cast<std::uint32_t>(0x700 - 0x40 * k), false, 1, static_cast<std::uint8_t>(k))
                             : make(static_cast<std::uint32_t>(0x1C000000u - 0x01000000u * k), true, 1,
                                    static_cast<std::uint8_t>(k));
  }
  return exchange(fx, frames, 12, "frames of different ids did not arrive in send order");
}

inline CheckResult sender_does_not_receive_own(CanBusFixture& fx) {
  const Capability& c = fx.capabilities().separate_endpoints;
  if (!c.supported) return skip(c.why_not);
  const hal::CanFrame f = make(0x18FEEA17u, true, 8, 0x77);
  const CheckResult r = exchange(fx, &f, 1, "the frame came back changed");
  if (r.outcome != Outcome::kPass) return r;
  hal::CanFrame got;
  const hal::CanStatus s = fx.sender().receive(got);
  if (s == hal::CanStatus::kOk) return fail_frames("the sender received its own frame", f, got);
  if (s != hal::CanStatus::kEmpty) return fail("the sender's receive() did not return kEmpty", s);
  return pass();
}

inline CheckResult sender_timestamp_ignored(CanBusFixture& fx) {
  const Capability& c = fx.capabilities().restamps_sent_frames;
  if (!c.supported) return skip(c.why_not);
  // timestamp_us is "0 on send": a stale or absurd value must not reach the receiver.
  hal::CanFrame frames[2] = {make(0x100, false, 1, 1), make(0x101, false, 1, 2)};
  frames[0].timestamp_us = 1;
  frames[1].timestamp_us = ~std::uint64_t{0};
  return exchange(fx, frames, 2, "the frame came back changed");
}

inline CheckResult invalid_dlc_refused(CanBusFixture& fx) {
  hal::CanFrame bad = make(0x123, false, 8, 0);
  bad.dlc = 9;
  CheckResult r = refused_then_marker(fx, bad, "send() did not refuse dlc 9 with kError");
  if (r.outcome != Outcome::kPass) return r;
  bad.dlc = 15;
  return refused_then_marker(fx, bad, "send() did not refuse dlc 15 with kError");
}

inline CheckResult invalid_standard_id_refused(CanBusFixture& fx) {
  CheckResult r = refused_then_marker(fx, make(0x800, false, 1, 0),
                                      "send() did not refuse standard id 0x800 with kError");
  if (r.outcome != Outcome::kPass) return r;
  return refused_then_marker(fx, make(0x18FEEA17u, false, 1, 0),
                             "send() did not refuse a 29-bit id marked standard with kError");
}

inline CheckResult invalid_extended_id_refused(CanBusFixture& fx) {
  CheckResult r = refused_then_marker(fx, make(0x20000000u, true, 1, 0),
                                      "send() did not refuse extended id 0x20000000 with kError");
  if (r.outcome != Outcome::kPass) return r;
  return refused_then_marker(fx, make(0xFFFFFFFFu, true, 1, 0),
                             "send() did not refuse extended id 0xFFFFFFFF with kError");
}

inline CheckResult error_frames(CanBusFixture& fx) {
  hal::CanFrame err = make(0x004, false, 8, 0x01);  // CAN_ERR_CRTL with its details
  err.error = true;
  if (fx.capabilities().sends_error_frames.supported) {
    return exchange(fx, &err, 1, "an error frame came back changed (error flag, class id, dlc or data)");
  }
  return refused_then_marker(fx, err, "send() of an error frame did not return kError");
}

inline CheckResult full_when_tx_busy(CanBusFixture& fx) {
  const CanBusCapabilities& caps = fx.capabilities();
  if (caps.tx_capacity == 0) return skip(caps.why_never_full);
  constexpr std::size_t kMax = 32;
  if (caps.tx_capacity + 1 > kMax) return fail("tx_capacity is larger than this check handles (31)");
  hal::CanFrame frames[kMax];
  for (std::size_t k = 0; k <= caps.tx_capacity; ++k) {
    frames[k] = make(0x18FEEA00u, true, 1, 0);
    frames[k].data[0] = static_cast<std::uint8_t>(k);
  }
  for (std::size_t k = 0; k < caps.tx_capacity; ++k) {
    const hal::CanStatus s = fx.sender().send(frames[k]);
    if (s != hal::CanStatus::kOk) return fail_frames("send() refused a frame below tx_capacity", frames[k], hal::CanFrame{}, s);
  }
  const hal::CanStatus full = fx.sender().send(frames[caps.tx_capacity]);
  if (full != hal::CanStatus::kFull) {
    return fail_frames("send() beyond tx_capacity did not return kFull", frames[caps.tx_capacity], hal::CanFrame{}, full);
  }
  fx.deliver();
  for (std::size_t k = 0; k < caps.tx_capacity; ++k) {
    hal::CanFrame got;
    const hal::CanStatus r = fx.receive_sent(got);
    if (r != hal::CanStatus::kOk) return fail_frames("a frame accepted before kFull was lost", frames[k], hal::CanFrame{}, r);
    if (!same_frame(frames[k], got)) return fail_frames("the frames accepted before kFull came back changed or reordered", frames[k], got);
  }
  hal::CanFrame extra;
  const hal::CanStatus idle = fx.receiver().receive(extra);
  if (idle == hal::CanStatus::kOk) return fail_frames("the frame refused with kFull was sent after all", frames[caps.tx_capacity], extra);
  // And the queue drained: sending works again.
  return exchange(fx, &frames[caps.tx_capacity], 1, "the frame sent after kFull cleared came back changed");
}

inline CheckResult fd_frames(CanBusFixture& fx) {
  if (!fx.capabilities().fd_frames.supported) {
    // A classic-only backend must refuse the FD frame whole: kError, nothing on the bus.
    return refused_then_marker(fx, make_fd(0x123, false, 12, 0x30, true),
                               "a classic-only backend did not refuse a CAN FD frame with kError");
  }
  // Every CAN FD length, standard and extended ids, with and without bit-rate switch.
  constexpr std::uint8_t kLengths[] = {0, 1, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  constexpr std::size_t kCount = sizeof kLengths / sizeof kLengths[0];
  hal::CanFrame frames[2 * kCount];
  for (std::size_t k = 0; k < kCount; ++k) {
    frames[2 * k] = make_fd(0x120, false, kLengths[k], static_cast<std::uint8_t>(0x11 * k), (k % 2) == 0);
    frames[2 * k + 1] = make_fd(0x18FF1903u, true, kLengths[k], static_cast<std::uint8_t>(0x80 + k), (k % 2) != 0);
  }
  return exchange(fx, frames, 2 * kCount,
                  "a CAN FD frame came back changed (fd, brs, length or one of its up to 64 bytes)");
}

inline CheckResult fd_and_classic_mixed(CanBusFixture& fx) {
  const Capability& c = fx.capabilities().fd_frames;
  if (!c.supported) return skip(c.why_not);
  // One id, classic and FD frames alternating (a J1939-22 bus carries both): neither kind
  // turns into the other, the order of the id is kept.
  hal::CanFrame frames[12];
  for (std::size_t k = 0; k < 12; ++k) {
    frames[k] = (k % 2) == 0 ? make(0x18FF1903u, true, 8, static_cast<std::uint8_t>(k))
                             : make_fd(0x18FF1903u, true, 32, static_cast<std::uint8_t>(k), true);
  }
  return exchange(fx, frames, 12, "classic and CAN FD frames of one id came back changed or reordered");
}

inline CheckResult fd_invalid_refused(CanBusFixture& fx) {
  const Capability& c = fx.capabilities().fd_frames;
  if (!c.supported) return skip(c.why_not);
  // 9 and 63 bytes are no CAN FD length (the DLC codes give 12 and 64); 65 is over the top; an
  // FD remote frame does not exist; brs means nothing on a classic frame.
  CheckResult r = refused_then_marker(fx, make_fd(0x123, false, 9, 0, false),
                                      "send() did not refuse a CAN FD frame of 9 bytes with kError");
  if (r.outcome != Outcome::kPass) return r;
  r = refused_then_marker(fx, make_fd(0x123, false, 63, 0, false),
                          "send() did not refuse a CAN FD frame of 63 bytes with kError");
  if (r.outcome != Outcome::kPass) return r;
  hal::CanFrame too_long = make_fd(0x123, false, 64, 0, false);
  too_long.dlc = 65;
  r = refused_then_marker(fx, too_long, "send() did not refuse a CAN FD frame of 65 bytes with kError");
  if (r.outcome != Outcome::kPass) return r;
  hal::CanFrame remote = make_fd(0x123, false, 0, 0, false);
  remote.remote = true;
  r = refused_then_marker(fx, remote, "send() did not refuse a CAN FD remote frame with kError");
  if (r.outcome != Outcome::kPass) return r;
  hal::CanFrame classic_brs = make(0x123, false, 8, 0);
  classic_brs.brs = true;
  return refused_then_marker(fx, classic_brs, "send() did not refuse brs on a classic frame with kError");
}

}  // namespace detail

/// The contract, in the order runners run it.
inline constexpr ContractCheck kCanBusContract[] = {
    {"idle_when_nothing_sent", "receive() on a fresh receiver returns the idle status (kEmpty)",
     detail::idle_when_nothing_sent},
    {"standard_ids", "11-bit ids 0x000..0x7FF arrive as standard frames, unchanged", detail::standard_ids},
    {"extended_ids", "29-bit ids, also those that fit in 11 bits, arrive as extended frames, unchanged",
     detail::extended_ids},
    {"dlc_0_to_8", "dlc 0..8 and the dlc data bytes arrive unchanged", detail::dlc_0_to_8},
    {"data_bytes_kept", "every byte value 0x00..0xFF at every position arrives unchanged",
     detail::data_bytes_kept},
    {"remote_frames", "remote frames keep remote=true, id, format and dlc", detail::remote_frames},
    {"same_id_in_order", "frames of one id arrive in send order, nothing lost or repeated",
     detail::same_id_in_order},
    {"order_across_ids", "frames of different ids arrive in send order", detail::order_across_ids},
    {"sender_does_not_receive_own", "the sending endpoint does not receive its own frames",
     detail::sender_does_not_receive_own},
    {"sender_timestamp_ignored", "the receive stamp is the bus clock's, whatever timestamp_us was sent",
     detail::sender_timestamp_ignored},
    {"invalid_dlc_refused", "dlc > 8 is refused with kError and sends nothing", detail::invalid_dlc_refused},
    {"invalid_standard_id_refused", "a standard id > 0x7FF is refused with kError and sends nothing",
     detail::invalid_standard_id_refused},
    {"invalid_extended_id_refused", "an extended id > 0x1FFFFFFF is refused with kError and sends nothing",
     detail::invalid_extended_id_refused},
    {"error_frames", "an error frame is delivered unchanged, or refused with kError where it cannot be sent",
     detail::error_frames},
    {"full_when_tx_busy", "send() says kFull when the TX queue is full; accepted frames still go, the refused one does not",
     detail::full_when_tx_busy},
    {"fd_frames", "CAN FD frames of every length up to 64 bytes arrive unchanged (fd, brs, payload), or a "
     "classic-only backend refuses them with kError", detail::fd_frames},
    {"fd_and_classic_mixed", "classic and CAN FD frames of one id arrive unchanged and in order",
     detail::fd_and_classic_mixed},
    {"fd_invalid_refused", "FD lengths 9, 63, 65, FD remote frames and brs on classic frames are refused with kError",
     detail::fd_invalid_refused},
};

inline constexpr std::size_t kCanBusContractSize = sizeof kCanBusContract / sizeof kCanBusContract[0];

/// Runs one check on a freshly reset fixture.
inline CheckResult run_check(const ContractCheck& check, CanBusFixture& fixture) {
  fixture.reset();
  return check.run(fixture);
}

/// A name for a CanStatus, for messages.
inline const char* status_name(hal::CanStatus s) {
  switch (s) {
    case hal::CanStatus::kOk: return "kOk";
    case hal::CanStatus::kEmpty: return "kEmpty";
    case hal::CanStatus::kFull: return "kFull";
    case hal::CanStatus::kError: return "kError";
    case hal::CanStatus::kClosed: return "kClosed";
  }
  return "?";
}

}  // namespace wheelload::contract
