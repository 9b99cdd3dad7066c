#pragma once
/// Arm semihosting: console output and exit status through the debugger, or through QEMU with
/// `-semihosting-config enable=on,target=native`.
///
/// Each call executes `bkpt 0xAB`. Without a debugger or an emulator that services it, the
/// breakpoint is a HardFault (or a halt), so these calls belong in test images and bring-up
/// code, never in a production image running stand-alone.

#include <cstddef>

namespace wheelload::hal::mcu::semihost {

/// Exit statuses used by the port. 0 is success; QEMU passes any status through as its own.
inline constexpr int kStatusSuccess = 0;
inline constexpr int kStatusFailure = 1;
/// abort(), assert() or a pure-virtual call.
inline constexpr int kStatusAbort = 134;
/// A fault handler ran (HardFault, BusFault, ...), see the "fault:" line printed before.
inline constexpr int kStatusFault = 139;

/// Writes a NUL-terminated string to the host console (SYS_WRITE0). No formatting, no
/// allocation, no newlib stdio; the text appears on QEMU's standard output.
void write(const char* text) noexcept;

/// Writes `length` bytes that need not be NUL-terminated (copied in chunks for SYS_WRITE0;
/// a NUL byte inside the range ends that chunk early).
void write(const char* data, std::size_t length) noexcept;

/// Ends the program with `status` as the exit code of the debug session (QEMU's exit code).
/// Status 0 uses SYS_EXIT with ADP_Stopped_ApplicationExit, which every host understands.
/// Any other status uses SYS_EXIT_EXTENDED (semihosting 2.0) so that the exact value reaches
/// the host; a host without it falls back to SYS_EXIT with ADP_Stopped_RunTimeErrorUnknown,
/// which QEMU reports as exit code 1. Never returns.
[[noreturn]] void exit(int status) noexcept;

}  // namespace wheelload::hal::mcu::semihost
