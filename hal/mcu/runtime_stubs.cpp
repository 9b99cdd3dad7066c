// Replacements for the C and C++ runtime's last-resort paths. newlib's and libstdc++'s versions
// print through stdio and raise signals, and both allocate (stdio buffers, the signal table,
// the demangler of the verbose terminate handler), which heap_guard.cpp refuses. These print one
// line through semihosting and end the run with semihost::kStatusAbort instead.
//
// Linked as an object with every image, so these definitions come before the libraries'.

#include "wheelload/hal/mcu/semihost.hpp"
#include "wheelload/hal/mcu/text.hpp"

#include <cstddef>
#include <cstdint>
#include <new>

namespace {

namespace semihost = wheelload::hal::mcu::semihost;

[[noreturn]] void stop(const char* what) noexcept {
  semihost::write("abort: ");
  semihost::write(what);
  semihost::write("\n");
  semihost::exit(semihost::kStatusAbort);
}

}  // namespace

extern "C" {

// newlib's crt0 calls initialise_monitor_handles() to open semihosting stdin/stdout/stderr for
// newlib's stdio. librdimon's version calls __sinit, which sits in the same (not per-function)
// section of Debian's libc.a as the stream allocator __sfmoreglue, so linking it drags a malloc
// reference into every image. The port does not use newlib's stdio (semihost::write does the
// output), so this one does nothing. Defining it, __heap_limit and _exit here keeps librdimon out
// of the link altogether; an image that calls newlib's write()/open() pulls librdimon back in
// and fails with "multiple definition of initialise_monitor_handles".
void initialise_monitor_handles() {}

// crt0 stores the heap limit that the debugger reports (SYS_HEAPINFO) here; nothing reads it.
std::uintptr_t __heap_limit = 0;

// exit() ends here after the atexit handlers: the status becomes QEMU's exit code.
[[noreturn]] void _exit(int status) { semihost::exit(status); }

[[noreturn]] void abort() { stop("abort() called"); }

// assert() with NDEBUG unset lands here (newlib's <assert.h>).
[[noreturn]] void __assert_func(const char* file, int line, const char* function,
                                const char* expression) {
  wheelload::hal::mcu::TextBuffer text;
  text.append("assertion failed: ").append(expression != nullptr ? expression : "?");
  text.append(" in ").append(function != nullptr ? function : "?");
  text.append(" at ").append(file != nullptr ? file : "?").append(':').append_int(line);
  stop(text.c_str());
}

[[noreturn]] void __cxa_pure_virtual() { stop("pure virtual function called"); }
[[noreturn]] void __cxa_deleted_virtual() { stop("deleted virtual function called"); }

}  // extern "C"

// See heap_guard.cpp: reachable from deleting destructors in vtables, never with a real heap
// pointer, because operator new does not link.
void operator delete(void*) noexcept { stop("operator delete called"); }
void operator delete[](void*) noexcept { stop("operator delete[] called"); }
void operator delete(void*, std::size_t) noexcept { stop("operator delete called"); }
void operator delete[](void*, std::size_t) noexcept { stop("operator delete[] called"); }
void operator delete(void*, std::align_val_t) noexcept { stop("operator delete called"); }
void operator delete[](void*, std::align_val_t) noexcept { stop("operator delete[] called"); }
void operator delete(void*, std::size_t, std::align_val_t) noexcept {
  stop("operator delete called");
}
void operator delete[](void*, std::size_t, std::align_val_t) noexcept {
  stop("operator delete[] called");
}
