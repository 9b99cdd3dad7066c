#pragma once
/// Stack high-water measurement. mps2.ld gives the main stack a fixed region at the bottom of
/// RAM (__stack_bottom__ .. __stack_top__, size WHEELLOAD_STACK_SIZE); Reset_Handler fills it with
/// a pattern, and whatever no longer holds the pattern has been used at some point.
///
/// Under QEMU the addresses below RAM are an "unimplemented device" that ignores writes, so an
/// overflow does not fault there as it would on most parts: check stack_overflowed() at the end
/// of a test run.

#include <cstddef>
#include <cstdint>

namespace wheelload::hal::mcu {

/// The fill pattern. A stack word can hold it by chance; the high-water mark is then low by
/// that word, which is why the measurement is a mark, not a proof.
inline constexpr std::uint32_t kStackPaint = 0xC5AC5AC5u;

/// Fills the unused part of the stack region (from its bottom up to the caller's stack
/// pointer) with kStackPaint. Called once by Reset_Handler; calling it later re-arms the
/// measurement.
void paint_stack() noexcept;

/// Size of the stack region in bytes.
std::size_t stack_size_bytes() noexcept;

/// Deepest stack use since the last paint_stack(), in bytes (0 ... stack_size_bytes()).
std::size_t stack_used_bytes() noexcept;

/// True when the lowest word of the region has been overwritten: the stack reached its end and
/// most likely went past it.
bool stack_overflowed() noexcept;

}  // namespace wheelload::hal::mcu
