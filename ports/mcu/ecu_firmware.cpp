// The firmware image as it would ship, minus the board's CAN driver: EcuApp<float> on a 1 kHz
// SysTick period, over the software TX queue and the CAN controller boundary. It has no recorded
// data and no measurement code, so its size is the firmware's footprint (scripts/footprint.sh,
// docs/targets.md). The self-test (ecu_selftest.cpp) runs the same pieces with a scripted bus.
//
// Porting to a part: replace LoopbackCanController with the part's CanController driver (its RX
// interrupt calls CanRxFifo::push_from_isr, its TX-mailbox-empty interrupt calls
// g_bus.service_tx()), set kCoreClockHz, and call the driver's bit-timing and filter set-up
// before the loop. Under QEMU the image idles with no traffic (no test runs it: it never exits).

#include "boot_calibration.hpp"
#include "wheelload/app/ecu_app.hpp"
#include "wheelload/hal/mcu/can_loopback.hpp"
#include "wheelload/observer/vehicle_params.hpp"

#include "wheelload/hal/mcu/tx_queue_can_bus.hpp"

#include <cstdint>
#include <new>

namespace {

namespace mcu = wheelload::hal::mcu;

/// The MPS2 boards' core clock under QEMU; a real part sets its own.
constexpr std::uint32_t kCoreClockHz = 25000000;
constexpr std::uint32_t kTickUs = 1000;

volatile std::uint32_t& reg(std::uintptr_t address) { return *reinterpret_cast<volatile std::uint32_t*>(address); }
constexpr std::uintptr_t kSysTickCsr = 0xE000E010;
constexpr std::uintptr_t kSysTickRvr = 0xE000E014;
constexpr std::uintptr_t kSysTickCvr = 0xE000E018;
constexpr std::uint32_t kCsrEnableInterruptProcessorClock = 7;  // ENABLE | TICKINT | CLKSOURCE

// The stand-in keeps one sent frame, not the self-tests' 32: nothing here reads the transmit log,
// which a real driver does not have (2,728 B of RAM).
mcu::BasicLoopbackCanController<1> g_can(false);
mcu::TxQueueCanBus<16> g_bus(g_can);

wheelload::app::EcuConfig config() {
  wheelload::app::EcuConfig c = wheelload::app::default_ecu_config();
  c.tick_us = kTickUs;
  return c;
}

// The vehicle comes from the calibration record, read at boot before the application is built
// (in static storage: no heap). g_calibration_status is what the status frame will carry; a
// debugger or the self-test reads it.
using App = wheelload::app::EcuApp<float>;
alignas(App) unsigned char g_app_storage[sizeof(App)];
volatile std::uint8_t g_calibration_status = static_cast<std::uint8_t>(wheelload::app::CalibrationStatus::kMissing);

App& start_app() {
  const wheelload::ports::mcu::BootCalibration cal = wheelload::ports::mcu::read_boot_calibration();
  g_calibration_status = static_cast<std::uint8_t>(cal.status);
  // Anything but a good record: the reference vehicle as a stand-in, the loads never valid and
  // WL_STATUS_B's CalibrationStatus saying why (EcuApp).
  App* app = new (g_app_storage) App(config(), cal.desc, g_bus, cal.status);
  return *app;
}

// Periods elapsed, counted by the SysTick interrupt; the main loop runs one tick per period and
// EcuApp counts the periods it missed from the time it is given.
volatile std::uint32_t g_periods = 0;

}  // namespace

extern "C" void SysTick_Handler() noexcept { g_periods = g_periods + 1; }

int main() {
  App& app = start_app();
  reg(kSysTickCsr) = 0;
  reg(kSysTickRvr) = kCoreClockHz / 1000000u * kTickUs - 1u;
  reg(kSysTickCvr) = 0;
  reg(kSysTickCsr) = kCsrEnableInterruptProcessorClock;

  std::uint32_t done = 0;
  std::uint64_t now_us = 0;
  for (;;) {
    while (g_periods == done) {
      __asm volatile("wfi");
    }
    const std::uint32_t periods = g_periods;
    now_us += std::uint64_t{periods - done} * kTickUs;
    done = periods;
    app.tick(now_us);
    g_bus.service_tx();
  }
}
