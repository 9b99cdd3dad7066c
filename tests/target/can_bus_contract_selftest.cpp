// Target runner of the hal::CanBus contract (tests/contract/can_bus_contract.hpp) on the MCU
// port's controller boundary, with LoopbackCanController in loopback mode standing in for the
// controller:
//   controller_bus  CanControllerBus: the three TX mailboxes alone (kFull from the fourth frame)
//   tx_queue_bus    TxQueueCanBus<4>: what the application gets, a software queue in front
// Prints one line per check ("contract <fixture>.<check>: PASS | SKIP (why) | FAIL ...") and ends
// with "selftest: PASS" (exit 0) or "selftest: FAIL" (exit 1).

#include <cstdint>
#include <new>

#include "can_bus_contract.hpp"
#include "wheelload/hal/mcu/can_loopback.hpp"
#include "wheelload/hal/mcu/semihost.hpp"
#include "wheelload/hal/mcu/text.hpp"
#include "wheelload/hal/mcu/tx_queue_can_bus.hpp"

namespace {

namespace mcu = wheelload::hal::mcu;
namespace hal = wheelload::hal;
namespace contract = wheelload::contract;

constexpr std::size_t kQueueDepth = 4;

// One controller in loopback mode is both ends: what it sends comes back into its own RX FIFO.
contract::CanBusCapabilities loopback_capabilities(std::size_t tx_capacity) {
  contract::CanBusCapabilities caps;
  caps.max_batch = tx_capacity;
  caps.tx_capacity = tx_capacity;
  caps.separate_endpoints = {false, "one controller in loopback mode is sender and receiver"};
  caps.order_across_ids = {false,
                           "pending TX mailboxes go on the bus lowest id first, as arbitration sends them"};
  caps.fd_frames = {true, ""};  // the loopback stands in for an M_CAN-style FD controller
  return caps;
}

// Storage for objects rebuilt by reset(): the controller and the buses hold references and
// cannot be assigned, so each check gets new ones, constructed in place (no heap).
template <class T>
class Slot {
 public:
  template <class... Args>
  T& emplace(Args&&... args) {
    if (live_) get().~T();
    live_ = true;
    return *new (storage_) T(static_cast<Args&&>(args)...);
  }
  T& get() { return *reinterpret_cast<T*>(storage_); }

 private:
  alignas(T) unsigned char storage_[sizeof(T)];
  bool live_ = false;
};

class ControllerBusFixture final : public contract::CanBusFixture {
 public:
  ControllerBusFixture() : caps_(loopback_capabilities(mcu::CanController::kTxMailboxes)) {}
  void reset() override {
    now_us_ = 1000;
    mcu::LoopbackCanController& can = controller_.emplace(true);  // loopback mode
    bus_.emplace(can);
  }
  hal::CanBus& sender() override { return bus_.get(); }
  hal::CanBus& receiver() override { return bus_.get(); }
  void deliver() override {
    now_us_ += 100;
    controller_.get().complete_transmissions(now_us_);
  }
  std::uint64_t now_us() override { return now_us_; }
  const contract::CanBusCapabilities& capabilities() const override { return caps_; }

 private:
  contract::CanBusCapabilities caps_;
  std::uint64_t now_us_ = 0;
  Slot<mcu::LoopbackCanController> controller_;
  Slot<mcu::CanControllerBus> bus_;
};

class TxQueueFixture final : public contract::CanBusFixture {
 public:
  using Bus = mcu::TxQueueCanBus<kQueueDepth>;
  TxQueueFixture() : caps_(loopback_capabilities(mcu::CanController::kTxMailboxes + kQueueDepth)) {}
  void reset() override {
    now_us_ = 1000;
    mcu::LoopbackCanController& can = controller_.emplace(true);  // loopback mode
    bus_.emplace(can);
  }
  hal::CanBus& sender() override { return bus_.get(); }
  hal::CanBus& receiver() override { return bus_.get(); }
  // The main loop of the emulated boards: the bus sends the mailboxes, the queue refills them.
  void deliver() override {
    now_us_ += 100;
    for (;;) {
      const std::size_t sent = controller_.get().complete_transmissions(now_us_);
      const std::size_t moved = bus_.get().service_tx();
      if (sent == 0 && moved == 0) break;
    }
  }
  std::uint64_t now_us() override { return now_us_; }
  const contract::CanBusCapabilities& capabilities() const override { return caps_; }

 private:
  contract::CanBusCapabilities caps_;
  std::uint64_t now_us_ = 0;
  Slot<mcu::LoopbackCanController> controller_;
  Slot<Bus> bus_;
};

void write_frame(const char* label, const hal::CanFrame& f) {
  mcu::TextBuffer text;
  text.append("    ").append(label).append(f.error ? " ERR" : "").append(f.remote ? " RTR" : "");
  text.append(f.extended ? " ext " : " std ").append_hex(f.id).append(" dlc ").append_uint(f.dlc);
  for (unsigned i = 0; i < f.dlc && i < 8; ++i) text.append(' ').append_uint(f.data[i]);
  text.append(" @").append_uint(f.timestamp_us).append("us\n");
  mcu::semihost::write(text.c_str());
}

int g_failures = 0;
int g_skipped = 0;
int g_passed = 0;

void run_all(const char* fixture_name, contract::CanBusFixture& fixture) {
  for (const contract::ContractCheck& check : contract::kCanBusContract) {
    const contract::CheckResult r = contract::run_check(check, fixture);
    mcu::semihost::write("contract ");
    mcu::semihost::write(fixture_name);
    mcu::semihost::write(".");
    mcu::semihost::write(check.name);
    switch (r.outcome) {
      case contract::Outcome::kPass:
        ++g_passed;
        mcu::semihost::write(": PASS\n");
        break;
      case contract::Outcome::kSkip:
        ++g_skipped;
        mcu::semihost::write(": SKIP (");
        mcu::semihost::write(r.message);
        mcu::semihost::write(")\n");
        break;
      case contract::Outcome::kFail:
        ++g_failures;
        mcu::semihost::write(": FAIL ");
        mcu::semihost::write(r.message);
        if (r.status != hal::CanStatus::kOk) {
          mcu::semihost::write(" (status ");
          mcu::semihost::write(contract::status_name(r.status));
          mcu::semihost::write(")");
        }
        mcu::semihost::write("\n");
        if (r.have_frames) {
          write_frame("sent", r.expected);
          write_frame("got ", r.got);
        }
        break;
    }
  }
}

ControllerBusFixture g_controller_bus;
TxQueueFixture g_tx_queue_bus;

}  // namespace

int main() {
  run_all("controller_bus", g_controller_bus);
  run_all("tx_queue_bus", g_tx_queue_bus);
  mcu::TextBuffer text;
  text.append("can_bus_contract_selftest: ").append_int(g_passed).append(" passed, ").append_int(g_skipped)
      .append(" skipped, ").append_int(g_failures).append(" failed\n");
  mcu::semihost::write(text.c_str());
  mcu::semihost::write(g_failures == 0 ? "selftest: PASS\n" : "selftest: FAIL\n");
  return g_failures == 0 ? 0 : 1;
}
