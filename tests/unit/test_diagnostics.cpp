// J1939-73 diagnostics (issue 17): the DTC table, the DTC state (debounce, edges, occurrence
// counts, DM11), DM1/DM2 as a J1939-73 reader decodes them, the TP.BAM timing and sequence on a
// bus that records each frame with its time, DM2 on request and DM11's acknowledgment, and the
// application's faults as DTCs. The decoders here are written from the standards' layouts, not
// from the encoder's code.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "wheelload/app/diagnostic_messages.hpp"
#include "wheelload/app/diagnostic_trouble_codes.hpp"
#include "wheelload/app/ecu_app.hpp"
#include "wheelload/hal/memory/memory_can_bus.hpp"
#include "wheelload/harness/sensor_nodes.hpp"

namespace wa = wheelload::app;
namespace wh = wheelload::harness;
namespace wp = wheelload::protocol;
namespace wo = wheelload::observer;
using wheelload::hal::CanFrame;
using wheelload::hal::CanStatus;
using wheelload::hal::memory::MemoryCanBus;

namespace {

// ---------------------------------------------------------------------------------------------
// An independent J1939 reader: J1939-21 identifiers and BAM reassembly, J1939-73 DM1/DM2 bytes.

struct Id {
  int priority, pf, ps, sa;
  unsigned pgn() const { return pf < 240 ? unsigned(pf) << 8 : (unsigned(pf) << 8) | unsigned(ps); }
};
Id parse_id(std::uint32_t id) {
  return {int((id >> 26) & 7), int((id >> 16) & 0xFF), int((id >> 8) & 0xFF), int(id & 0xFF)};
}

struct ReadDtc {
  unsigned spn, fmi, oc, cm;
  bool operator<(const ReadDtc& o) const { return std::make_pair(spn, fmi) < std::make_pair(o.spn, o.fmi); }
};
struct ReadDm {
  int mil, rsl, awl, pl;  // lamp status, J1939-73 byte 1: bits 8-7, 6-5, 4-3, 2-1
  std::vector<ReadDtc> dtcs;
};
// J1939-73: byte 1 lamps, byte 2 flash, then per DTC: byte 3 SPN 8 LSB, byte 4 the next 8, byte
// 5 bits 8-6 the 3 MSB and bits 5-1 the FMI, byte 6 bit 8 CM and bits 7-1 the OC. The "no DTC"
// form has SPN 0, FMI 0.
ReadDm read_dm(const std::vector<std::uint8_t>& b) {
  ReadDm r{};
  r.mil = (b.at(0) >> 6) & 3;
  r.rsl = (b.at(0) >> 4) & 3;
  r.awl = (b.at(0) >> 2) & 3;
  r.pl = b.at(0) & 3;
  for (std::size_t at = 2; at + 4 <= b.size(); at += 4) {
    ReadDtc d{};
    d.spn = unsigned(b[at]) | unsigned(b[at + 1]) << 8 | unsigned(b[at + 2] >> 5) << 16;
    d.fmi = b[at + 2] & 0x1F;
    d.cm = b[at + 3] >> 7;
    d.oc = b[at + 3] & 0x7F;
    if (d.spn == 0 && d.fmi == 0) continue;  // no DTC
    r.dtcs.push_back(d);
  }
  return r;
}

struct Timed {
  std::uint64_t t_us;
  CanFrame f;
};

// A bus that records every frame sent with the time the test set.
class RecordingBus : public wheelload::hal::CanBus {
 public:
  CanStatus send(const CanFrame& f) override {
    if (full) return CanStatus::kFull;
    frames.push_back({now_us, f});
    return CanStatus::kOk;
  }
  CanStatus receive(CanFrame&) override { return CanStatus::kEmpty; }
  std::uint64_t now_us = 0;
  bool full = false;
  std::vector<Timed> frames;
};

// A DM message as a J1939-21 receiver gets it: a single frame of the PGN, or a BAM reassembled.
struct Received {
  unsigned pgn;
  std::uint64_t t_us;  ///< the last frame's time
  std::vector<std::uint8_t> bytes;
};
// Reassembles every DM1/DM2 in `frames` from source 0x3A, checking J1939-21's BAM rules as it
// goes: TP.CM control 32 to global with size, packet count and PGN, then TP.DT to global with
// sequence numbers from 1 in order, 50-200 ms apart (and after the TP.CM), the last padded with
// 0xFF, no other BAM started before the last packet.
std::vector<Received> reassemble(const std::vector<Timed>& frames) {
  std::vector<Received> out;
  bool in_bam = false;
  unsigned bam_pgn = 0, size = 0, packets = 0, next_seq = 1;
  std::uint64_t last_t = 0;
  std::vector<std::uint8_t> buf;
  for (const Timed& tf : frames) {
    const Id id = parse_id(tf.f.id);
    EXPECT_EQ(id.sa, 0x3A);
    if (id.pf == 0xEC) {
      EXPECT_EQ(id.ps, 0xFF) << "a BAM goes to global";
      EXPECT_FALSE(in_bam) << "a BAM started at " << tf.t_us << " us before the last one ended";
      EXPECT_EQ(tf.f.data[0], 32) << "TP.CM control byte: BAM";
      size = unsigned(tf.f.data[1]) | unsigned(tf.f.data[2]) << 8;
      packets = tf.f.data[3];
      EXPECT_EQ(packets, (size + 6) / 7);
      EXPECT_EQ(tf.f.data[4], 0xFF);
      bam_pgn = unsigned(tf.f.data[5]) | unsigned(tf.f.data[6]) << 8 | unsigned(tf.f.data[7]) << 16;
      EXPECT_GT(size, 8u);
      in_bam = true;
      next_seq = 1;
      buf.clear();
      last_t = tf.t_us;
    } else if (id.pf == 0xEB) {
      EXPECT_EQ(id.ps, 0xFF);
      EXPECT_TRUE(in_bam) << "a TP.DT without a BAM";
      if (!in_bam) continue;
      EXPECT_EQ(tf.f.data[0], next_seq) << "sequence numbers from 1, in order";
      EXPECT_GE(tf.t_us - last_t, 50000u) << "packets at least 50 ms apart (J1939-21)";
      EXPECT_LE(tf.t_us - last_t, 200000u) << "packets at most 200 ms apart (J1939-21)";
      for (int k = 1; k < 8; ++k) {
        if (buf.size() < size) buf.push_back(tf.f.data[k]);
        else EXPECT_EQ(tf.f.data[k], 0xFF) << "the last packet padded with 0xFF";
      }
      last_t = tf.t_us;
      if (next_seq == packets) {
        in_bam = false;
        EXPECT_EQ(buf.size(), size);
        out.push_back({bam_pgn, tf.t_us, buf});
      }
      ++next_seq;
    } else if (id.pgn() == 65226 || id.pgn() == 65227) {
      EXPECT_EQ(tf.f.dlc, 8);
      out.push_back({id.pgn(), tf.t_us, std::vector<std::uint8_t>(tf.f.data, tf.f.data + 8)});
    }
  }
  return out;
}

std::set<std::pair<unsigned, unsigned>> spn_fmi(const ReadDm& dm) {
  std::set<std::pair<unsigned, unsigned>> s;
  for (const ReadDtc& d : dm.dtcs) s.insert({d.spn, d.fmi});
  return s;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The table

TEST(DtcTable, EveryDtcIsDistinctWithAStandardOrProprietarySpn) {
  // GIVEN the table THEN each (SPN, FMI) is unique, every SPN is J1939's own for the quantity
  // (84 speed, 1809 lateral acceleration, 639 network #1) or in the proprietary range, every
  // FMI fits its 5 bits, and every row has a name and a condition text.
  std::set<std::pair<std::uint32_t, int>> seen;
  for (const wa::DtcDef& d : wa::kDtcTable) {
    SCOPED_TRACE(d.name);
    EXPECT_TRUE(seen.insert({d.spn, d.fmi}).second) << "SPN " << d.spn << " FMI " << int(d.fmi) << " twice";
    const bool standard = d.spn == 84 || d.spn == 1809 || d.spn == 639;
    EXPECT_TRUE(standard || (d.spn >= 520192 && d.spn <= 524287)) << d.spn;
    EXPECT_LE(d.fmi, 31);
    EXPECT_GT(std::strlen(d.name), 0u);
    EXPECT_GT(std::strlen(d.condition), 0u);
  }
  // The lamp rules: the faults that stop the estimate light the amber lamp; the integrity
  // monitor's (most likely mechanical) the protect lamp too; a missing VDC2 (the loads stay
  // valid) nothing.
  EXPECT_TRUE(wa::kDtcTable[wa::kDtcRideHeightsMissing].lamps & wa::kLampAmber);
  EXPECT_TRUE(wa::kDtcTable[wa::kDtcIntegrityFailed].lamps & wa::kLampProtect);
  EXPECT_EQ(wa::kDtcTable[wa::kDtcLateralMissing].lamps, wa::kLampNone);
  EXPECT_EQ(wa::kDtcTable[wa::kDtcSpeedMissing].spn, 84u);
  EXPECT_EQ(wa::kDtcTable[wa::kDtcSpeedMissing].fmi, 9);
  EXPECT_EQ(wa::kDtcTable[wa::kDtcBusOff].spn, 639u);
}

// ---------------------------------------------------------------------------------------------
// DtcMonitor

TEST(DtcMonitor, ActiveAfterTheDebounceInactiveAtOnceOccurrenceOnEachEdge) {
  wa::DtcMonitor m;
  const wa::DtcMask cond = wa::dtc_bit(wa::kDtcSpeedMissing);  // debounce 100 ms
  std::uint64_t t = 0;
  const auto run = [&](int ms, wa::DtcMask c) {
    wa::DtcMask changed = 0;
    for (int i = 0; i < ms; ++i, t += 1000) changed |= m.update(t, c, 0);
    return changed;
  };
  // GIVEN the condition for 99 ms THEN not yet active
  run(100, cond);
  EXPECT_FALSE(m.active(wa::kDtcSpeedMissing));
  // WHEN it holds past 100 ms THEN active, occurrence 1, and the update says it changed
  EXPECT_NE(run(2, cond) & cond, 0u);
  EXPECT_TRUE(m.active(wa::kDtcSpeedMissing));
  EXPECT_EQ(m.occurrence(wa::kDtcSpeedMissing), 1);
  EXPECT_FALSE(m.previously_active(wa::kDtcSpeedMissing));
  // WHEN it clears THEN inactive at once and previously active, the count kept
  EXPECT_NE(run(1, 0) & cond, 0u);
  EXPECT_FALSE(m.active(wa::kDtcSpeedMissing));
  EXPECT_TRUE(m.previously_active(wa::kDtcSpeedMissing));
  EXPECT_EQ(m.occurrence(wa::kDtcSpeedMissing), 1);
  // WHEN it comes back briefly (shorter than the debounce) THEN nothing counts
  run(50, cond);
  run(1, 0);
  EXPECT_EQ(m.occurrence(wa::kDtcSpeedMissing), 1);
  // WHEN it comes back for good THEN active again, count 2, no longer previously active
  run(200, cond);
  EXPECT_TRUE(m.active(wa::kDtcSpeedMissing));
  EXPECT_FALSE(m.previously_active(wa::kDtcSpeedMissing));
  EXPECT_EQ(m.occurrence(wa::kDtcSpeedMissing), 2);
  // AND no other DTC moved
  EXPECT_EQ(m.active(), cond);
}

TEST(DtcMonitor, OccurrenceCountSaturatesAt126) {
  wa::DtcMonitor m;
  const wa::DtcMask cond = wa::dtc_bit(wa::kDtcCalibrationInvalid);  // debounce 0
  std::uint64_t t = 0;
  for (int k = 0; k < 300; ++k) {
    m.update(t += 1000, cond, 0);
    m.update(t += 1000, 0, 0);
  }
  EXPECT_EQ(m.occurrence(wa::kDtcCalibrationInvalid), 126);
  // AND the DM1 bytes carry 126, never 127 (not available)
  wp::Dtc list[wa::kDtcCount];
  m.update(t += 1000, cond, 0);
  ASSERT_EQ(m.list(m.active(), list), 1);
  std::uint8_t bytes[8];
  ASSERT_EQ(wp::pack_dm_message(wa::DtcMonitor::lamps(m.active()), list, 1, bytes, 8), 8);
  EXPECT_EQ(read_dm({bytes, bytes + 8}).dtcs.at(0).oc, 126u);
}

TEST(DtcMonitor, EventFaultsNeedEventsThatKeepComing) {
  wa::DtcMonitor m;
  const wa::DtcMask ev = wa::dtc_bit(wa::kDtcSpeedOutOfRange);  // debounce 1 s, window 200 ms
  std::uint64_t t = 0;
  // GIVEN one rejected frame THEN never active
  m.update(t, 0, ev);
  for (int i = 0; i < 2000; ++i) m.update(t += 1000, 0, 0);
  EXPECT_FALSE(m.active(wa::kDtcSpeedOutOfRange));
  // GIVEN a rejected frame every 100 ms THEN active after about 1 s, inactive 200 ms after the last
  int active_at_ms = -1;
  for (int i = 0; i < 1500; ++i) {
    m.update(t += 1000, 0, i % 100 == 0 ? ev : 0);
    if (active_at_ms < 0 && m.active(wa::kDtcSpeedOutOfRange)) active_at_ms = i;
  }
  EXPECT_GE(active_at_ms, 1000);
  EXPECT_LE(active_at_ms, 1010);
  // (the last event at 1400 ms, 99 ms ago)
  for (int i = 0; i < 90; ++i) m.update(t += 1000, 0, 0);
  EXPECT_TRUE(m.active(wa::kDtcSpeedOutOfRange)) << "still within 200 ms of the last event";
  for (int i = 0; i < 20; ++i) m.update(t += 1000, 0, 0);
  EXPECT_FALSE(m.active(wa::kDtcSpeedOutOfRange));
  EXPECT_TRUE(m.previously_active(wa::kDtcSpeedOutOfRange));
}

TEST(DtcMonitor, Dm11ClearsEverythingAndAPersistingConditionComesBack) {
  wa::DtcMonitor m;
  const wa::DtcMask a = wa::dtc_bit(wa::kDtcRideHeightsMissing), b = wa::dtc_bit(wa::kDtcLateralMissing);
  std::uint64_t t = 0;
  for (int i = 0; i < 300; ++i) m.update(t += 1000, a | b, 0);
  for (int i = 0; i < 10; ++i) m.update(t += 1000, a, 0);  // b previously active
  ASSERT_EQ(m.active(), a);
  ASSERT_EQ(m.previously_active(), b);
  // WHEN cleared THEN nothing active or previously active, every count 0
  EXPECT_EQ(m.clear(), a);
  EXPECT_EQ(m.active(), 0u);
  EXPECT_EQ(m.previously_active(), 0u);
  EXPECT_EQ(m.occurrence(wa::kDtcRideHeightsMissing), 0);
  EXPECT_EQ(m.occurrence(wa::kDtcLateralMissing), 0);
  // AND a's condition, still there, comes back after its debounce (100 ms) with count 1
  for (int i = 0; i < 50; ++i) m.update(t += 1000, a, 0);
  EXPECT_FALSE(m.active(wa::kDtcRideHeightsMissing));
  for (int i = 0; i < 60; ++i) m.update(t += 1000, a, 0);
  EXPECT_TRUE(m.active(wa::kDtcRideHeightsMissing));
  EXPECT_EQ(m.occurrence(wa::kDtcRideHeightsMissing), 1);
  EXPECT_FALSE(m.previously_active(wa::kDtcLateralMissing));
}

// ---------------------------------------------------------------------------------------------
// Packing, read back by the independent reader

TEST(Dm1Packing, NoDtcOneDtcAndManyDecodeAsJ1939_73) {
  std::uint8_t b[64];
  // No DTC: 8 bytes, lamps off, SPN/FMI 0, bytes 7-8 0xFF
  ASSERT_EQ(wp::pack_dm_message({}, nullptr, 0, b, 64), 8);
  EXPECT_EQ(b[0], 0x00);
  EXPECT_EQ(b[6], 0xFF);
  EXPECT_EQ(b[7], 0xFF);
  EXPECT_TRUE(read_dm({b, b + 8}).dtcs.empty());
  // One proprietary DTC (its SPN needs all 19 bits) with the amber lamp: a single frame
  const wp::Dtc one{520195, 9, 3};
  wp::DmLamps amber;
  amber.amber_warning = true;
  ASSERT_EQ(wp::pack_dm_message(amber, &one, 1, b, 64), 8);
  ReadDm r = read_dm({b, b + 6});
  EXPECT_EQ(r.awl, 1);
  EXPECT_EQ(r.pl, 0);
  EXPECT_EQ(r.mil, 0);
  EXPECT_EQ(r.rsl, 0);
  ASSERT_EQ(r.dtcs.size(), 1u);
  EXPECT_EQ(r.dtcs[0].spn, 520195u);
  EXPECT_EQ(r.dtcs[0].fmi, 9u);
  EXPECT_EQ(r.dtcs[0].oc, 3u);
  EXPECT_EQ(r.dtcs[0].cm, 0u);
  EXPECT_EQ(b[6], 0xFF);
  EXPECT_EQ(b[7], 0xFF);
  // Three: 2 + 12 bytes
  const wp::Dtc three[] = {{84, 9, 1}, {1809, 19, 126}, {524287, 31, 7}};
  wp::DmLamps both = amber;
  both.protect = true;
  ASSERT_EQ(wp::pack_dm_message(both, three, 3, b, 64), 14);
  r = read_dm({b, b + 14});
  EXPECT_EQ(r.pl, 1);
  EXPECT_EQ(r.awl, 1);
  ASSERT_EQ(r.dtcs.size(), 3u);
  EXPECT_EQ(r.dtcs[1].spn, 1809u);
  EXPECT_EQ(r.dtcs[1].fmi, 19u);
  EXPECT_EQ(r.dtcs[1].oc, 126u);
  EXPECT_EQ(r.dtcs[2].spn, 524287u);
  EXPECT_EQ(r.dtcs[2].fmi, 31u);
  // The table's single-frame layout (the DBC's) reads the first DTC the same way.
  wp::Dm1<double> v;
  wp::decode_view(b, v);
  EXPECT_EQ(v.spn(), 84.0);
  EXPECT_EQ(v.fmi, 9.0);
  EXPECT_EQ(v.amber_warning_lamp, 1.0);
  EXPECT_EQ(v.protect_lamp, 1.0);
  // Too small a buffer: refused, not overrun
  EXPECT_EQ(wp::pack_dm_message(both, three, 3, b, 13), 0);
}

// ---------------------------------------------------------------------------------------------
// DiagnosticMessages on a recording bus

namespace {

struct DmRig {
  wa::DtcMonitor dtcs;
  wa::DiagnosticMessages<float> dm{0x3A};
  RecordingBus bus;
  wa::EcuCounters counters;
  std::uint64_t t_us = 0;
  // One 1 ms step with `conditions` (and `rq`).
  void step(wa::DtcMask conditions, const wa::PendingRequests& rq = {}) {
    bus.now_us = t_us;
    const wa::DtcMask changed = dtcs.update(t_us, conditions, 0);
    dm.step(t_us, dtcs, changed, rq, bus, counters);
    t_us += 1000;
  }
  void run(int ms, wa::DtcMask conditions) {
    for (int i = 0; i < ms; ++i) step(conditions);
  }
};

}  // namespace

TEST(DiagnosticMessages, NoDtcDm1EverySecond) {
  DmRig r;
  r.run(3500, 0);
  const auto got = reassemble(r.bus.frames);
  ASSERT_EQ(got.size(), 4u);  // at 0, 1, 2, 3 s
  for (std::size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(got[k].pgn, 65226u);
    EXPECT_EQ(got[k].t_us, k * 1000000u);
    EXPECT_TRUE(read_dm(got[k].bytes).dtcs.empty());
    EXPECT_EQ(parse_id(r.bus.frames[k].f.id).priority, 6);
  }
}

TEST(DiagnosticMessages, ManyDtcsGoOverBamOneAtATimeAndAChangeIsSentAtOnce) {
  DmRig r;
  const wa::DtcMask three = wa::dtc_bit(wa::kDtcSpeedMissing) | wa::dtc_bit(wa::kDtcLateralMissing) |
                            wa::dtc_bit(wa::kDtcRoadMissing);
  r.run(500, 0);       // the no-DTC DM1 at 0
  r.run(4500, three);  // active at 0.6 s: a DM1 at once, then every second
  const auto got = reassemble(r.bus.frames);
  ASSERT_GE(got.size(), 5u);
  EXPECT_TRUE(read_dm(got[0].bytes).dtcs.empty());
  // The change: a BAM that started at the step the DTCs went active (0.6 s), its two packets
  // 50 ms apart, so the message is whole at 0.7 s
  EXPECT_EQ(got[1].pgn, 65226u);
  EXPECT_EQ(got[1].bytes.size(), 14u);
  EXPECT_EQ(got[1].t_us, 700000u);
  const ReadDm dm = read_dm(got[1].bytes);
  EXPECT_EQ(dm.awl, 1);
  EXPECT_EQ(spn_fmi(dm), (std::set<std::pair<unsigned, unsigned>>{{84, 9}, {1809, 9}, {520193, 9}}));
  for (const ReadDtc& d : dm.dtcs) EXPECT_EQ(d.oc, 1u);
  // Then every second on its phase (BAMs starting at 1, 2, 3, 4 s)
  for (std::size_t k = 2; k < got.size(); ++k) EXPECT_EQ(got[k].t_us, (k - 1) * 1000000u + 100000u);
  // AND the TP frames: priority 7, to global, PGNs 0xEC00 / 0xEB00
  for (const Timed& tf : r.bus.frames) {
    const Id id = parse_id(tf.f.id);
    if (id.pf == 0xEC || id.pf == 0xEB) {
      EXPECT_EQ(id.priority, 7);
    }
  }
}

TEST(DiagnosticMessages, AFlappingDtcSendsAtMostOneExtraDm1PerSecond) {
  DmRig r;
  // GIVEN a fault with no debounce going on and off every 10 ms for 3 s
  for (int i = 0; i < 3000; ++i) r.step((i / 10) % 2 ? wa::dtc_bit(wa::kDtcCalibrationInvalid) : 0);
  const auto got = reassemble(r.bus.frames);
  // THEN one periodic DM1 a second and one extra for the change in each second: at most 6
  EXPECT_LE(got.size(), 6u);
  EXPECT_GE(got.size(), 4u);
}

TEST(DiagnosticMessages, Dm2OnRequestWaitsForTheBamInProgress) {
  DmRig r;
  const wa::DtcMask two = wa::dtc_bit(wa::kDtcSpeedMissing) | wa::dtc_bit(wa::kDtcLateralMissing);
  const wa::DtcMask other = wa::dtc_bit(wa::kDtcRoadMissing) | wa::dtc_bit(wa::kDtcTractorImuMissing);
  r.run(300, two);
  r.run(1700, other);  // two become previously active at 0.3 s, other active at 0.4 s
  // WHEN DM2 is requested at 2.0 s, the step the periodic DM1's BAM starts
  wa::PendingRequests rq;
  rq.request(wp::kMsgDm2);
  r.step(other, rq);
  r.run(1000, other);
  const auto got = reassemble(r.bus.frames);
  // THEN the DM2 (a BAM of its own) follows the DM1's BAM once that has ended
  const Received* dm2 = nullptr;
  for (const Received& m : got) {
    if (m.pgn == 65227) dm2 = &m;
  }
  ASSERT_NE(dm2, nullptr);
  EXPECT_GT(dm2->t_us, 2100000u);
  const ReadDm d = read_dm(dm2->bytes);
  EXPECT_EQ(spn_fmi(d), (std::set<std::pair<unsigned, unsigned>>{{84, 9}, {1809, 9}}));
}

TEST(DiagnosticMessages, Dm11ClearsAndAcknowledges) {
  DmRig r;
  const wa::DtcMask one = wa::dtc_bit(wa::kDtcSpeedMissing);
  r.run(1200, one);
  r.run(100, 0);  // previously active now
  ASSERT_TRUE(r.dtcs.previously_active(wa::kDtcSpeedMissing));
  wa::PendingRequests rq;
  rq.clear_dtcs = true;
  ASSERT_TRUE(rq.add_clear_ack(0xF9, 65235));
  const std::size_t before = r.bus.frames.size();
  r.step(0, rq);
  EXPECT_EQ(r.dtcs.previously_active(), 0u);
  EXPECT_EQ(r.dtcs.occurrence(wa::kDtcSpeedMissing), 0);
  // THEN an ACKM to global: control 0 (ACK), group function 0xFF, address 0xF9, PGN 65235
  bool acked = false;
  for (std::size_t k = before; k < r.bus.frames.size(); ++k) {
    const CanFrame& f = r.bus.frames[k].f;
    const Id id = parse_id(f.id);
    if (id.pf != 0xE8) continue;
    acked = true;
    EXPECT_EQ(id.ps, 0xFF);
    EXPECT_EQ(f.data[0], 0);
    EXPECT_EQ(f.data[1], 0xFF);
    EXPECT_EQ(f.data[4], 0xF9);
    EXPECT_EQ(unsigned(f.data[5]) | unsigned(f.data[6]) << 8 | unsigned(f.data[7]) << 16, 65235u);
  }
  EXPECT_TRUE(acked);
}

// ---------------------------------------------------------------------------------------------
// The application: faults become DTCs, DM2 and DM11 over RQST

namespace {

class EcuDiagnostics : public ::testing::Test {
 protected:
  static wa::EcuConfig config() {
    wa::EcuConfig c = wa::default_ecu_config();
    c.stuck_timeout_us = 0;
    c.estimator = wa::EstimatorKind::kSeed8Dof;
    c.road_period_us = c.tick_us;
    return c;
  }
  EcuDiagnostics() : hub_(2, 4096), app_(config(), wo::reference_vehicle(), hub_.node(1)) {}

  void run_ms(int ms) {
    for (int i = 0; i < ms; ++i) {
      const std::uint64_t t_us = k_ * 1000ull;
      hub_.set_time_us(t_us);
      wh::SensorSample s;
      s.step = k_;
      s.speed_mps = 20.0;
      wh::SensorNodeOptions o;
      o.sample_counter = false;
      o.speed = speed_;
      o.lateral = lateral_;
      for (const CanFrame& f : wh::sensor_frames(s, o)) hub_.node(0).send(f);
      for (const CanFrame& f : inject_) hub_.node(0).send(f);
      inject_.clear();
      app_.tick(t_us);
      CanFrame f;
      while (hub_.node(0).receive(f) == CanStatus::kOk) frames_.push_back({t_us, f});
      ++k_;
    }
  }
  void request(std::uint32_t pgn, std::uint8_t destination) {
    CanFrame f;
    f.id = wp::make_j1939_id(6, 0xEA00, 0xF9, destination);
    f.dlc = 3;
    f.data[0] = pgn & 0xFF;
    f.data[1] = (pgn >> 8) & 0xFF;
    f.data[2] = (pgn >> 16) & 0xFF;
    inject_.push_back(f);
  }
  std::vector<Received> dms() const {
    std::vector<Timed> ours;
    for (const Timed& t : frames_) {
      const Id id = parse_id(t.f.id);
      if (id.pf == 0xEC || id.pf == 0xEB || id.pgn() == 65226 || id.pgn() == 65227) ours.push_back(t);
    }
    return reassemble(ours);
  }

  MemoryCanBus hub_;
  wa::EcuApp<float> app_;
  std::vector<Timed> frames_;
  std::vector<CanFrame> inject_;
  long long k_ = 0;
  bool speed_ = true, lateral_ = true;
};

}  // namespace

TEST_F(EcuDiagnostics, MissingInputsAreActiveDtcsInABamDm1) {
  // GIVEN CCVS and VDC2 missing from the start
  speed_ = false;
  lateral_ = false;
  run_ms(2500);
  // THEN the last DM1 lists SPN 84 FMI 9 and SPN 1809 FMI 9, the amber lamp on (the speed
  // stops the road preview: the loads are invalid), over BAM (two DTCs)
  const auto got = dms();
  ASSERT_FALSE(got.empty());
  const Received& last = got.back();
  EXPECT_EQ(last.pgn, 65226u);
  EXPECT_GT(last.bytes.size(), 8u);
  const ReadDm dm = read_dm(last.bytes);
  const auto s = spn_fmi(dm);
  EXPECT_TRUE(s.count({84, 9}));
  EXPECT_TRUE(s.count({1809, 9}));
  EXPECT_FALSE(s.count({520192, 9})) << "the suspension frames are there";
  EXPECT_EQ(dm.awl, 1);
  EXPECT_TRUE(app_.dtcs().active(wa::kDtcSpeedMissing));
  // WHEN the inputs come back THEN the DTCs are previously active, and a DM2 request lists them
  speed_ = lateral_ = true;
  run_ms(500);
  EXPECT_FALSE(app_.dtcs().active(wa::kDtcSpeedMissing));
  EXPECT_TRUE(app_.dtcs().previously_active(wa::kDtcSpeedMissing));
  frames_.clear();
  request(65227, 0x3A);
  run_ms(1000);
  const std::vector<Received> got2 = dms();
  const Received* dm2 = nullptr;
  for (const Received& m : got2) {
    if (m.pgn == 65227) dm2 = &m;
  }
  ASSERT_NE(dm2, nullptr);
  const auto prev = spn_fmi(read_dm(dm2->bytes));
  EXPECT_TRUE(prev.count({84, 9}));
  EXPECT_TRUE(prev.count({1809, 9}));
}

TEST_F(EcuDiagnostics, Dm11RequestClearsAcknowledgesAndAPersistingFaultComesBack) {
  lateral_ = false;  // VDC2 missing throughout
  speed_ = false;
  run_ms(1500);
  speed_ = true;  // the speed fault becomes previously active
  run_ms(500);
  ASSERT_TRUE(app_.dtcs().previously_active(wa::kDtcSpeedMissing));
  ASSERT_TRUE(app_.dtcs().active(wa::kDtcLateralMissing));
  frames_.clear();
  // WHEN a DM11 request to this ECU arrives
  request(65235, 0x3A);
  run_ms(2);
  // THEN a positive ACKM for PGN 65235 to the requester goes out, not a NACK
  int acks = 0;
  for (const Timed& t : frames_) {
    const Id id = parse_id(t.f.id);
    if (id.pf != 0xE8) continue;
    ++acks;
    EXPECT_EQ(t.f.data[0], 0) << "ACK, not NACK";
    EXPECT_EQ(t.f.data[4], 0xF9);
    EXPECT_EQ(unsigned(t.f.data[5]) | unsigned(t.f.data[6]) << 8 | unsigned(t.f.data[7]) << 16, 65235u);
  }
  EXPECT_EQ(acks, 1);
  EXPECT_FALSE(app_.dtcs().previously_active(wa::kDtcSpeedMissing));
  EXPECT_EQ(app_.dtcs().occurrence(wa::kDtcSpeedMissing), 0);
  EXPECT_FALSE(app_.dtcs().active(wa::kDtcLateralMissing)) << "cleared; its debounce starts again";
  // AND the missing VDC2 comes back after its debounce, counted once
  run_ms(200);
  EXPECT_TRUE(app_.dtcs().active(wa::kDtcLateralMissing));
  EXPECT_EQ(app_.dtcs().occurrence(wa::kDtcLateralMissing), 1);
  // AND a global DM11 request clears too, without an acknowledgment (J1939-21)
  frames_.clear();
  request(65235, 0xFF);
  run_ms(2);
  for (const Timed& t : frames_) EXPECT_NE(parse_id(t.f.id).pf, 0xE8);
  EXPECT_FALSE(app_.dtcs().active(wa::kDtcLateralMissing));
}

TEST_F(EcuDiagnostics, RejectedValuesAndTransmitOverrunsAreEventDtcs) {
  // GIVEN CCVS frames with the error code every 100 ms on top of the good ones... rather: every
  // CCVS replaced by one whose speed is the J1939 error code (rejected for its value)
  speed_ = false;
  for (int i = 0; i < 1500; ++i) {
    if (i % 100 == 0) {
      CanFrame f;
      f.id = wp::make_j1939_id(6, 0xFEF1, 0x00);
      f.dlc = 8;
      std::memset(f.data, 0xFF, 8);
      f.data[1] = 0x00;
      f.data[2] = 0xFE;  // 0xFE00: error
      inject_.push_back(f);
    }
    run_ms(1);
  }
  EXPECT_TRUE(app_.dtcs().active(wa::kDtcSpeedOutOfRange));
  EXPECT_TRUE(app_.dtcs().active(wa::kDtcSpeedMissing));
  EXPECT_FALSE(app_.dtcs().active(wa::kDtcLateralOutOfRange));
}

TEST(EcuDiagnosticsBus, AFullTransmitQueueIsATransmitOverrunDtc) {
  // GIVEN an ECU whose bus refuses every frame (kFull) for 2 s
  RecordingBus bus;
  bus.full = true;
  wa::EcuConfig c = wa::default_ecu_config();
  c.estimator = wa::EstimatorKind::kSeed8Dof;
  wa::EcuApp<float> app(c, wo::reference_vehicle(), bus);
  for (int i = 0; i < 2000; ++i) app.tick(std::uint64_t(i) * 1000u);
  // THEN a transmit overrun (the status frames, at least, failed every 100 ms)
  EXPECT_GT(app.counters().send_failures, 0u);
  EXPECT_TRUE(app.dtcs().active(wa::kDtcTransmitOverrun));
  // AND a bus reporting kError on receive is a bus-off DTC
  struct ErrorBus : RecordingBus {
    CanStatus receive(CanFrame&) override { return CanStatus::kError; }
  } broken;
  wa::EcuApp<float> app2(c, wo::reference_vehicle(), broken);
  for (int i = 0; i < 10; ++i) app2.tick(std::uint64_t(i) * 1000u);
  EXPECT_TRUE(app2.dtcs().active(wa::kDtcBusOff));
  const auto got = reassemble(broken.frames);
  ASSERT_FALSE(got.empty());
  EXPECT_TRUE(spn_fmi(read_dm(got.back().bytes)).count({639, 14}));
}

// ---------------------------------------------------------------------------------------------
// docs/diagnostics.md's table is the code's

TEST(DtcTable, TheDocsTableIsTheCodes) {
  // GIVEN docs/diagnostics.md WHEN its table rows are read THEN there is one row per DTC of
  // kDtcTable, with the code's SPN, FMI, lamps, debounce, kind and condition text.
  const std::string path = std::string(WHEELLOAD_SOURCE_DIR) + "/docs/diagnostics.md";
  std::ifstream in(path);
  ASSERT_TRUE(in) << "cannot read " << path;
  std::map<std::string, std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("| ", 0) != 0) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line.substr(1));
    std::string cell;
    while (std::getline(ss, cell, '|')) {
      const auto a = cell.find_first_not_of(' '), b = cell.find_last_not_of(' ');
      cells.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
    }
    if (cells.size() == 7) rows[cells[0]] = cells;
  }
  for (const wa::DtcDef& d : wa::kDtcTable) {
    SCOPED_TRACE(d.name);
    const auto it = rows.find(d.name);
    ASSERT_NE(it, rows.end()) << "no row for " << d.name << " in " << path;
    const std::vector<std::string>& c = it->second;
    EXPECT_EQ(c[1], std::to_string(d.spn));
    EXPECT_EQ(c[2], std::to_string(d.fmi));
    std::string lamps = d.lamps == wa::kLampNone ? "none" : "";
    if (d.lamps & wa::kLampAmber) lamps += "amber";
    if (d.lamps & wa::kLampProtect) lamps += lamps.empty() ? "protect" : " + protect";
    EXPECT_EQ(c[3], lamps);
    EXPECT_EQ(c[4], std::to_string(d.debounce_ms));
    EXPECT_EQ(c[5], d.kind == wa::DtcKind::kEvent ? "event" : "state");
    EXPECT_EQ(c[6], d.condition);
  }
}

TEST_F(EcuDiagnostics, OtherNodesDiagnosticFramesAreTheirsNotRejected) {
  // GIVEN another node's DM1, TP.CM BAM and TP.DT (every J1939 node sends them) WHEN they
  // arrive THEN they are ignored, not counted as a node claiming this ECU's outputs; a frame of
  // this ECU's own output PGN from another node still is.
  run_ms(10);
  const auto before = app_.counters();
  CanFrame dm1;
  dm1.id = wp::make_j1939_id(6, 0xFECA, 0x00);
  dm1.dlc = 8;
  std::memset(dm1.data, 0xFF, 8);
  CanFrame cm = dm1;
  cm.id = wp::make_j1939_id(7, 0xEC00, 0x0B, 0xFF);
  CanFrame dt = dm1;
  dt.id = wp::make_j1939_id(7, 0xEB00, 0x0B, 0xFF);
  CanFrame loads = dm1;
  loads.id = wp::make_j1939_id(3, 0xFF20, 0x55);
  inject_ = {dm1, cm, dt, loads};
  run_ms(1);
  EXPECT_EQ(app_.counters().rejected_source - before.rejected_source, 1u) << "only WL_LOADS_A from 0x55";
  EXPECT_GE(app_.counters().frames_ignored - before.frames_ignored, 3u);
}
