// MemoryCanBus: delivery to the other nodes only, hub-time stamps, fixed queues that count their
// overflows, the fault filter and send hook, and no heap use on the send/receive path.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "wheelload/hal/memory/memory_can_bus.hpp"

namespace hal = wheelload::hal;
using wheelload::hal::memory::FaultDecision;
using wheelload::hal::memory::MemoryCanBus;

// Counts every heap allocation in this test program, to check that the hot path makes none.
// (GCC cannot see that these replace the global operators, hence the pragma.)
static std::atomic<std::size_t> g_allocations{0};
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace {

hal::CanFrame frame(std::uint32_t id, std::uint8_t dlc = 2, std::uint8_t first = 0x10) {
  hal::CanFrame f;
  f.id = id;
  f.dlc = dlc;
  for (std::uint8_t i = 0; i < dlc; ++i) f.data[i] = static_cast<std::uint8_t>(first + i);
  return f;
}

std::vector<std::uint32_t> drain_ids(hal::CanBus& bus) {
  std::vector<std::uint32_t> ids;
  hal::CanFrame f;
  while (bus.receive(f) == hal::CanStatus::kOk) ids.push_back(f.id);
  return ids;
}

}  // namespace

TEST(MemoryCanBus, DeliversToEveryOtherNodeButNotBackToTheSender) {
  // GIVEN a hub with three nodes
  MemoryCanBus hub(3);
  // WHEN node 0 sends a frame
  const hal::CanFrame sent = frame(0x18FEEA17, 8, 0xA0);
  ASSERT_EQ(hub.node(0).send(sent), hal::CanStatus::kOk);
  // THEN nodes 1 and 2 each receive it unchanged, node 0 does not
  for (std::size_t n : {1u, 2u}) {
    hal::CanFrame got;
    ASSERT_EQ(hub.node(n).receive(got), hal::CanStatus::kOk) << "node " << n;
    EXPECT_EQ(got.id, sent.id);
    EXPECT_TRUE(got.extended);
    EXPECT_EQ(got.dlc, 8);
    for (int i = 0; i < 8; ++i) EXPECT_EQ(got.data[i], sent.data[i]);
    EXPECT_EQ(hub.node(n).receive(got), hal::CanStatus::kEmpty);
  }
  hal::CanFrame none;
  EXPECT_EQ(hub.node(0).receive(none), hal::CanStatus::kEmpty);
  EXPECT_EQ(hub.node(0).counters().frames_sent, 1u);
  EXPECT_EQ(hub.node(1).counters().frames_delivered, 1u);
  EXPECT_EQ(hub.node(1).counters().frames_received, 1u);
}

TEST(MemoryCanBus, LoopbackAlsoDeliversToTheSender) {
  // GIVEN node 0 with loopback on
  MemoryCanBus hub(2);
  hub.set_loopback(0, true);
  // WHEN it sends THEN both it and node 1 receive the frame
  hub.node(0).send(frame(0x100));
  EXPECT_EQ(drain_ids(hub.node(0)), std::vector<std::uint32_t>{0x100});
  EXPECT_EQ(drain_ids(hub.node(1)), std::vector<std::uint32_t>{0x100});
}

TEST(MemoryCanBus, StampsEachDeliveryWithTheHubTimeAndKeepsOrder) {
  // GIVEN a hub at t = 1000 us
  MemoryCanBus hub(2);
  hub.set_time_us(1000);
  // WHEN frames are sent at 1000 and 2500 us, the first one carrying a stale timestamp
  hal::CanFrame first = frame(1);
  first.timestamp_us = 42;
  hub.node(0).send(first);
  hub.set_time_us(2500);
  hub.node(0).send(frame(2));
  // THEN they arrive in send order, stamped with the hub time at sending
  hal::CanFrame got;
  ASSERT_EQ(hub.node(1).receive(got), hal::CanStatus::kOk);
  EXPECT_EQ(got.id, 1u);
  EXPECT_EQ(got.timestamp_us, 1000u);
  ASSERT_EQ(hub.node(1).receive(got), hal::CanStatus::kOk);
  EXPECT_EQ(got.id, 2u);
  EXPECT_EQ(got.timestamp_us, 2500u);
}

TEST(MemoryCanBus, TimeDoesNotGoBack) {
  MemoryCanBus hub(2);
  hub.set_time_us(5000);
  hub.set_time_us(4000);
  EXPECT_EQ(hub.time_us(), 5000u);
}

TEST(MemoryCanBus, AFullQueueDropsTheNewFrameAndCountsIt) {
  // GIVEN receive queues of 4 frames
  MemoryCanBus hub(3, 4);
  // WHEN node 0 sends 6 frames while node 1 reads none and node 2 reads after each
  std::vector<std::uint32_t> at_node2;
  for (std::uint32_t id = 1; id <= 6; ++id) {
    EXPECT_EQ(hub.node(0).send(frame(id)), hal::CanStatus::kOk);  // a bus never refuses
    hal::CanFrame f;
    if (hub.node(2).receive(f) == hal::CanStatus::kOk) at_node2.push_back(f.id);
  }
  // THEN node 1 keeps the oldest 4 and counts 2 dropped; node 2 lost nothing
  EXPECT_EQ(hub.node(1).queued(), 4u);
  EXPECT_EQ(hub.node(1).counters().dropped_frames, 2u);
  EXPECT_EQ(drain_ids(hub.node(1)), (std::vector<std::uint32_t>{1, 2, 3, 4}));
  EXPECT_EQ(at_node2, (std::vector<std::uint32_t>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(hub.node(2).counters().dropped_frames, 0u);
  // AND the ring wraps around correctly once drained
  for (std::uint32_t id = 7; id <= 10; ++id) hub.node(0).send(frame(id));
  EXPECT_EQ(drain_ids(hub.node(1)), (std::vector<std::uint32_t>{7, 8, 9, 10}));
}

TEST(MemoryCanBus, FaultFilterDropsDuplicatesAndAltersPerReceiver) {
  // GIVEN a filter that drops everything to node 1, doubles frames to node 2 and flips a data
  // bit on the way to node 3
  MemoryCanBus hub(4);
  std::vector<std::size_t> seen_from;
  hub.set_fault_filter([&](std::size_t from, std::size_t to, hal::CanFrame& f) {
    seen_from.push_back(from);
    FaultDecision d;
    if (to == 1) d.copies = 0;
    if (to == 2) d.copies = 2;
    if (to == 3) f.data[0] ^= 0x80;
    return d;
  });
  // WHEN node 0 sends one frame
  hub.node(0).send(frame(0x55, 1, 0x01));
  // THEN the filter saw one delivery per receiver, and each receiver got what it decided
  EXPECT_EQ(seen_from, (std::vector<std::size_t>{0, 0, 0}));
  EXPECT_TRUE(drain_ids(hub.node(1)).empty());
  EXPECT_EQ(drain_ids(hub.node(2)), (std::vector<std::uint32_t>{0x55, 0x55}));
  hal::CanFrame got;
  ASSERT_EQ(hub.node(3).receive(got), hal::CanStatus::kOk);
  EXPECT_EQ(got.data[0], 0x81);
  EXPECT_EQ(hub.counters().filter_dropped, 1u);
  EXPECT_EQ(hub.counters().filter_duplicated, 1u);
  // AND removing the filter restores plain delivery
  hub.set_fault_filter(nullptr);
  hub.node(0).send(frame(0x56));
  EXPECT_EQ(drain_ids(hub.node(1)), std::vector<std::uint32_t>{0x56});
}

TEST(MemoryCanBus, DelayedFramesArriveWhenTheHubTimeReachesThemInDueOrder) {
  // GIVEN a filter that delays id 1 by 300 us and id 2 by 100 us
  MemoryCanBus hub(2);
  hub.set_fault_filter([](std::size_t, std::size_t, hal::CanFrame& f) {
    FaultDecision d;
    d.delay_us = f.id == 1 ? 300 : f.id == 2 ? 100 : 0;
    return d;
  });
  hub.set_time_us(1000);
  // WHEN ids 1, 2, 3 are sent at t = 1000
  hub.node(0).send(frame(1));
  hub.node(0).send(frame(2));
  hub.node(0).send(frame(3));
  // THEN only the undelayed one is there at once
  EXPECT_EQ(drain_ids(hub.node(1)), std::vector<std::uint32_t>{3});
  EXPECT_EQ(hub.delayed_in_flight(), 2u);
  // AND nothing more arrives before 1100; at 1100 id 2, stamped with its due time
  hub.set_time_us(1099);
  EXPECT_TRUE(drain_ids(hub.node(1)).empty());
  hub.set_time_us(1100);
  hal::CanFrame got;
  ASSERT_EQ(hub.node(1).receive(got), hal::CanStatus::kOk);
  EXPECT_EQ(got.id, 2u);
  EXPECT_EQ(got.timestamp_us, 1100u);
  // AND a jump past both due times delivers the rest in due order
  hub.node(0).send(frame(4));  // delayed 0: arrives at once, before the still-pending id 1
  hub.set_time_us(5000);
  ASSERT_EQ(hub.node(1).receive(got), hal::CanStatus::kOk);
  EXPECT_EQ(got.id, 4u);
  ASSERT_EQ(hub.node(1).receive(got), hal::CanStatus::kOk);
  EXPECT_EQ(got.id, 1u);
  EXPECT_EQ(got.timestamp_us, 1300u);
  EXPECT_EQ(hub.delayed_in_flight(), 0u);
  EXPECT_EQ(hub.counters().filter_delayed, 2u);
}

TEST(MemoryCanBus, DelayStoreOverflowIsCounted) {
  // GIVEN room for 2 delayed frames
  MemoryCanBus hub(2, 16, 2);
  hub.set_fault_filter([](std::size_t, std::size_t, hal::CanFrame&) { return FaultDecision{1, 50}; });
  // WHEN 3 delayed frames are in flight THEN the third is lost and counted
  for (std::uint32_t id = 1; id <= 3; ++id) hub.node(0).send(frame(id));
  EXPECT_EQ(hub.counters().delay_overflow, 1u);
  hub.set_time_us(50);
  EXPECT_EQ(drain_ids(hub.node(1)), (std::vector<std::uint32_t>{1, 2}));
}

TEST(MemoryCanBus, SendHookCanRefuseAFrame) {
  // GIVEN a hook that reports node 0's TX mailboxes full
  MemoryCanBus hub(2);
  hub.set_send_hook([](std::size_t from, const hal::CanFrame&) {
    return from == 0 ? hal::CanStatus::kFull : hal::CanStatus::kOk;
  });
  // WHEN node 0 sends THEN send returns kFull and nothing is delivered
  EXPECT_EQ(hub.node(0).send(frame(7)), hal::CanStatus::kFull);
  EXPECT_TRUE(drain_ids(hub.node(1)).empty());
  EXPECT_EQ(hub.node(0).counters().sends_refused, 1u);
  EXPECT_EQ(hub.node(0).counters().frames_sent, 0u);
  // AND node 1 still sends
  EXPECT_EQ(hub.node(1).send(frame(8)), hal::CanStatus::kOk);
  EXPECT_EQ(drain_ids(hub.node(0)), std::vector<std::uint32_t>{8});
}

// That an invalid frame (dlc > 8, id out of range) is refused with kError and delivers nothing is
// part of the CanBus contract (tests/contract); here: that it is counted as a refused send.
TEST(MemoryCanBus, CountsInvalidFramesAsRefusedSends) {
  MemoryCanBus hub(2);
  hal::CanFrame f = frame(1);
  f.dlc = 9;
  EXPECT_EQ(hub.node(0).send(f), hal::CanStatus::kError);
  hal::CanFrame standard = frame(0x800);
  standard.extended = false;
  EXPECT_EQ(hub.node(0).send(standard), hal::CanStatus::kError);
  EXPECT_EQ(hub.node(0).send(frame(0x20000000u)), hal::CanStatus::kError);
  EXPECT_EQ(hub.node(0).counters().sends_refused, 3u);
  EXPECT_EQ(hub.node(0).counters().frames_sent, 0u);
  EXPECT_EQ(hub.node(1).counters().frames_delivered, 0u);
}

TEST(MemoryCanBus, CarriesCanFdFramesWholeAndRefusesLengthsNoDlcCodeHas) {
  MemoryCanBus hub(2);
  hal::CanFrame fd = frame(0x18FF1903u);
  fd.fd = true;
  fd.brs = true;
  fd.dlc = 32;
  for (int i = 0; i < 32; ++i) fd.data[i] = static_cast<std::uint8_t>(3 * i + 1);
  ASSERT_EQ(hub.node(0).send(fd), hal::CanStatus::kOk);
  hal::CanFrame got;
  ASSERT_EQ(hub.node(1).receive(got), hal::CanStatus::kOk);
  EXPECT_TRUE(got.fd);
  EXPECT_TRUE(got.brs);
  EXPECT_EQ(got.dlc, 32);
  EXPECT_EQ(got.data[31], 94);
  // 20 is a CAN FD length; 9 and 33 are not; an FD frame cannot be remote
  fd.dlc = 20;
  EXPECT_EQ(hub.node(0).send(fd), hal::CanStatus::kOk);
  fd.dlc = 9;
  EXPECT_EQ(hub.node(0).send(fd), hal::CanStatus::kError);
  fd.dlc = 33;
  EXPECT_EQ(hub.node(0).send(fd), hal::CanStatus::kError);
  fd.dlc = 0;
  fd.remote = true;
  EXPECT_EQ(hub.node(0).send(fd), hal::CanStatus::kError);
  EXPECT_EQ(hub.node(0).counters().sends_refused, 3u);
  EXPECT_EQ(hub.node(1).queued(), 1u);
}

TEST(MemoryCanBus, ResetCountersKeepsTheQueues) {
  MemoryCanBus hub(2);
  hub.node(0).send(frame(1));
  hub.reset_counters();
  EXPECT_EQ(hub.node(0).counters().frames_sent, 0u);
  EXPECT_EQ(hub.node(1).queued(), 1u);
}

TEST(MemoryCanBus, SendAndReceiveDoNotAllocate) {
  // GIVEN a hub with every hook installed (constructed, so its storage exists)
  MemoryCanBus hub(3, 8, 8);
  hub.set_fault_filter([](std::size_t, std::size_t to, hal::CanFrame&) {
    return FaultDecision{static_cast<std::uint8_t>(to == 2 ? 2 : 1), to == 1 ? 10u : 0u};
  });
  hub.set_send_hook([](std::size_t, const hal::CanFrame&) { return hal::CanStatus::kOk; });
  hal::CanFrame got;
  const std::size_t before = g_allocations.load();
  // WHEN frames are sent, delayed, duplicated, overflow and are received
  for (std::uint64_t t = 0; t < 200; t += 5) {
    hub.set_time_us(t);
    hub.node(0).send(frame(static_cast<std::uint32_t>(t)));
    while (hub.node(1).receive(got) == hal::CanStatus::kOk) {
    }
    if (t % 25 == 0) {
      while (hub.node(2).receive(got) == hal::CanStatus::kOk) {
      }
    }
  }
  // THEN no heap allocation happened (and the work did happen)
  EXPECT_EQ(g_allocations.load(), before);
  EXPECT_GT(hub.node(1).counters().frames_received, 30u);
  EXPECT_GT(hub.node(2).counters().dropped_frames, 0u);
}
