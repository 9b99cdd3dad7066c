// Target test of the CAN controller boundary with its loopback stand-in: mailboxes, arbitration
// order, the RX FIFO and its overrun count, scripted frames, the ISO 11898-1 error states, and
// the hal::CanBus adapter the application sees.
// Ends with "selftest: PASS" (exit 0) or "selftest: FAIL" (exit 1).

#include "wheelload/hal/mcu/can_loopback.hpp"
#include "wheelload/hal/mcu/semihost.hpp"
#include "wheelload/hal/mcu/text.hpp"

#include <cstdint>

namespace {

namespace mcu = wheelload::hal::mcu;
using mcu::CanBusState;
using mcu::CanFrame;
using mcu::CanResult;

int g_failures = 0;

void check(bool condition, const char* what, int line) {
  if (!condition) {
    ++g_failures;
    mcu::TextBuffer text;
    text.append("check failed: ").append(what).append(" (line ").append_int(line).append(")\n");
    mcu::semihost::write(text.c_str());
  }
}
#define CHECK(condition) check((condition), #condition, __LINE__)

CanFrame frame(std::uint32_t id, bool extended, std::uint8_t first_byte) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  f.dlc = 8;
  f.data[0] = first_byte;
  return f;
}

// J1939 frames from the board's scripted bus: VW (PGN 0xFEEA) and CCVS (PGN 0xFEF1).
const mcu::ScriptedCanFrame kScript[] = {
    {1000, frame(0x18FEEA17u, true, 0x11)},
    {2000, frame(0x18FEF100u, true, 0x22)},
    {2000, frame(0x18FEEA17u, true, 0x33)},
    {5000, frame(0x18FEF100u, true, 0x44)},
};

void mailboxes_and_arbitration() {
  // GIVEN a controller in loopback mode
  mcu::LoopbackCanController can(true);
  CHECK(can.free_tx_mailboxes() == mcu::CanController::kTxMailboxes);
  // WHEN three frames fill the three mailboxes
  CHECK(can.transmit(frame(0x300, false, 3)) == CanResult::ok);
  CHECK(can.transmit(frame(0x100, false, 1)) == CanResult::ok);
  CHECK(can.transmit(frame(0x18FEEA00u, true, 2)) == CanResult::ok);
  // THEN a fourth finds none free, and invalid frames are refused
  CHECK(can.transmit(frame(0x200, false, 4)) == CanResult::tx_busy);
  CHECK(can.free_tx_mailboxes() == 0);
  CanFrame too_long = frame(0x123, false, 0);
  too_long.dlc = 9;
  CHECK(can.transmit(too_long) == CanResult::invalid_frame);
  CHECK(can.transmit(frame(0x800, false, 0)) == CanResult::invalid_frame);
  CanFrame error_frame = frame(0x123, false, 0);
  error_frame.error = true;
  CHECK(can.transmit(error_frame) == CanResult::invalid_frame);
  // WHEN the bus sends them
  CHECK(can.complete_transmissions(7000) == 3);
  // THEN they went out lowest identifier first (0x18FEEA00 has base id 0x63F) and came back
  CHECK(can.sent_count() == 3);
  CHECK(can.sent(2).id == 0x100 && can.sent(1).id == 0x300 && can.sent(0).id == 0x18FEEA00u);
  CanFrame got;
  CHECK(can.receive(got) == CanResult::ok && got.id == 0x100 && got.data[0] == 1);
  CHECK(got.timestamp_us == 7000);
  CHECK(can.receive(got) == CanResult::ok && got.id == 0x300);
  CHECK(can.receive(got) == CanResult::ok && got.id == 0x18FEEA00u && got.extended);
  CHECK(can.receive(got) == CanResult::empty);
  CHECK(can.free_tx_mailboxes() == mcu::CanController::kTxMailboxes);
}

void fifo_overrun() {
  // GIVEN an empty controller
  mcu::LoopbackCanController can(true);
  // WHEN more frames arrive than the FIFO holds
  const std::uint32_t capacity = mcu::LoopbackCanController::kRxFifoDepth - 1;
  std::uint32_t stored = 0;
  for (std::uint32_t i = 0; i < capacity + 5; ++i) {
    stored += can.deliver_from_isr(frame(i, false, static_cast<std::uint8_t>(i))) ? 1u : 0u;
  }
  // THEN the newest ones are lost and counted, the oldest come out in order
  CHECK(stored == capacity);
  CHECK(can.error_status().rx_overruns == 5);
  CanFrame got;
  CHECK(can.receive(got) == CanResult::ok && got.id == 0);
  std::uint32_t remaining = 0;
  while (can.receive(got) == CanResult::ok) {
    ++remaining;
  }
  CHECK(remaining == capacity - 1);
  CHECK(got.id == capacity - 1);
}

void scripted_bus() {
  // GIVEN a script of four frames
  mcu::LoopbackCanController can(false);
  can.set_script(kScript, sizeof(kScript) / sizeof(kScript[0]));
  CanFrame got;
  // WHEN the board clock advances THEN frames arrive when due, in order
  CHECK(can.advance_to(999) == 0 && can.receive(got) == CanResult::empty);
  CHECK(can.advance_to(2000) == 3);
  CHECK(can.receive(got) == CanResult::ok && got.data[0] == 0x11 && got.timestamp_us == 1000);
  CHECK(can.receive(got) == CanResult::ok && got.data[0] == 0x22);
  CHECK(can.receive(got) == CanResult::ok && got.data[0] == 0x33);
  CHECK(can.script_remaining() == 1);
  CHECK(can.advance_to(10000) == 1 && can.receive(got) == CanResult::ok && got.data[0] == 0x44);
  // AND without loopback a sent frame is logged but not received
  CHECK(can.transmit(frame(0x7FF, false, 9)) == CanResult::ok && can.complete_transmissions(6000) == 1);
  CHECK(can.receive(got) == CanResult::empty && can.sent(0).id == 0x7FF);
}

void fault_confinement() {
  // GIVEN an error-active controller
  mcu::LoopbackCanController can(true);
  // WHEN 16 transmissions fail (TEC 128)
  for (int i = 0; i < 16; ++i) {
    can.inject_tx_error();
  }
  // THEN it is error-passive and still sends
  CHECK(can.error_status().tx_error_count == 128);
  CHECK(can.error_status().state == CanBusState::error_passive);
  CHECK(can.transmit(frame(0x10, false, 0)) == CanResult::ok && can.complete_transmissions(0) == 1);
  CHECK(can.error_status().tx_error_count == 127);
  CHECK(can.error_status().state == CanBusState::error_active);
  // WHEN more failures push TEC past 255 with a frame pending
  CHECK(can.transmit(frame(0x20, false, 0)) == CanResult::ok);
  for (int i = 0; i < 17; ++i) {
    can.inject_tx_error();
  }
  // THEN it is bus-off: the pending frame is dropped, nothing is sent or received
  mcu::CanErrorStatus status = can.error_status();
  CHECK(status.state == CanBusState::bus_off && status.bus_off_events == 1);
  CHECK(status.tx_error_count == 256);
  CHECK(can.free_tx_mailboxes() == mcu::CanController::kTxMailboxes);
  CHECK(can.transmit(frame(0x30, false, 0)) == CanResult::bus_off);
  CHECK(!can.deliver_from_isr(frame(0x40, false, 0)));
  // WHEN recovery is requested THEN it is error-active with cleared counters
  CHECK(can.recover() == CanResult::ok);
  status = can.error_status();
  CHECK(status.state == CanBusState::error_active && status.tx_error_count == 0);
  CHECK(can.transmit(frame(0x30, false, 0)) == CanResult::ok);
  // AND receive errors make it error-passive until good frames come in
  for (int i = 0; i < 128; ++i) {
    can.inject_rx_error();
  }
  CHECK(can.error_status().state == CanBusState::error_passive);
  CHECK(can.deliver_from_isr(frame(0x50, false, 0)));
  CHECK(can.error_status().rx_error_count == 119);
  CHECK(can.error_status().state == CanBusState::error_active);
}

void hal_can_bus_adapter() {
  // GIVEN the application's view of a loopback controller
  mcu::LoopbackCanController can(true);
  mcu::CanControllerBus bus(can);
  wheelload::hal::CanBus& app_bus = bus;
  using wheelload::hal::CanStatus;
  CanFrame got;
  CHECK(app_bus.receive(got) == CanStatus::kEmpty);
  // WHEN the application sends more than the mailboxes hold THEN the excess is kFull
  CHECK(app_bus.send(frame(0x18FEEA00u, true, 1)) == CanStatus::kOk);
  CHECK(app_bus.send(frame(0x18FEEA01u, true, 2)) == CanStatus::kOk);
  CHECK(app_bus.send(frame(0x18FEEA02u, true, 3)) == CanStatus::kOk);
  CHECK(app_bus.send(frame(0x18FEEA03u, true, 4)) == CanStatus::kFull);
  // AND what the bus sent comes back through receive()
  CHECK(can.complete_transmissions(100) == 3);
  CHECK(app_bus.receive(got) == CanStatus::kOk && got.id == 0x18FEEA00u && got.timestamp_us == 100);
  // WHEN the controller goes bus-off THEN sending fails, and receiving once the FIFO is drained
  for (int i = 0; i < 32; ++i) {
    can.inject_tx_error();
  }
  CHECK(app_bus.send(frame(0x18FEEA00u, true, 1)) == CanStatus::kError);
  CHECK(app_bus.receive(got) == CanStatus::kOk);
  CHECK(app_bus.receive(got) == CanStatus::kOk);
  CHECK(app_bus.receive(got) == CanStatus::kError);
}

}  // namespace

int main() {
  mailboxes_and_arbitration();
  fifo_overrun();
  scripted_bus();
  fault_confinement();
  hal_can_bus_adapter();
  mcu::TextBuffer text;
  text.append("can_loopback_selftest: ").append_int(g_failures).append(" failed checks\n");
  mcu::semihost::write(text.c_str());
  mcu::semihost::write(g_failures == 0 ? "selftest: PASS\n" : "selftest: FAIL\n");
  return g_failures == 0 ? 0 : 1;
}
