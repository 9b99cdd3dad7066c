// The MCU images have no heap. Every way into newlib's allocator is defined here in a section
// that mps2.ld discards, the way modm does it; a kept reference to any of these names is then a
// link error that names the symbol, the caller and the section, for example
//
//   probe.cpp:(.text.main+0x8): warning: wheelload: malloc() called, but MCU images have no heap ...
//   `malloc' referenced in section `.text.main' of probe.cpp.obj: defined in discarded section
//   `.wheelload_heap_is_disabled' of heap_guard.cpp.obj
//
// The "warning:" lines come from .gnu.warning.<symbol> sections (a GNU ld feature: the section's
// text is printed at each reference to the symbol); the discarded section makes it fatal.
// References from code that --gc-sections removes do not count, so dead library code that could
// allocate is harmless.
//
// This file must be linked as an object (wheelload_add_mcu_image does), not from an archive: an
// archive member is only pulled in for a symbol still undefined at that point of the command
// line, and newlib's malloc, met later, would win.
//
// operator delete is not refused: every class with a virtual destructor references it from its
// vtable (the deleting destructor) even if nothing is ever deleted. It traps instead
// (runtime_stubs.cpp); with operator new refused, nothing can reach it with a heap pointer.

#include <cstddef>
#include <new>

struct _reent;

#define WHEELLOAD_HEAP_DISABLED __attribute__((section(".wheelload_heap_is_disabled"), noinline))

// The "\n\t#" ends the section name for the assembler and comments out the flags GCC appends,
// so that the section stays a plain non-allocated one (the idiom of glibc's link_warning).
#define WHEELLOAD_LINK_WARNING(symbol, text)                                             \
  __attribute__((used, section(".gnu.warning." #symbol "\n\t#"))) static const char \
      wheelload_link_warning_##symbol[] = "wheelload: " text                        \
      " called, but MCU images have no heap (hal/mcu/heap_guard.cpp): use fixed-size storage"

WHEELLOAD_LINK_WARNING(malloc, "malloc()");
WHEELLOAD_LINK_WARNING(calloc, "calloc()");
WHEELLOAD_LINK_WARNING(realloc, "realloc()");
WHEELLOAD_LINK_WARNING(free, "free()");
WHEELLOAD_LINK_WARNING(memalign, "memalign()");
WHEELLOAD_LINK_WARNING(aligned_alloc, "aligned_alloc()");
WHEELLOAD_LINK_WARNING(posix_memalign, "posix_memalign()");
WHEELLOAD_LINK_WARNING(_malloc_r, "_malloc_r() (newlib stdio, strdup, ...)");
WHEELLOAD_LINK_WARNING(_calloc_r, "_calloc_r()");
WHEELLOAD_LINK_WARNING(_realloc_r, "_realloc_r()");
WHEELLOAD_LINK_WARNING(_free_r, "_free_r()");
WHEELLOAD_LINK_WARNING(_memalign_r, "_memalign_r()");
WHEELLOAD_LINK_WARNING(_sbrk, "_sbrk()");
WHEELLOAD_LINK_WARNING(_sbrk_r, "_sbrk_r()");
WHEELLOAD_LINK_WARNING(_Znwj, "operator new(size_t)");
WHEELLOAD_LINK_WARNING(_Znaj, "operator new[](size_t)");
WHEELLOAD_LINK_WARNING(_ZnwjRKSt9nothrow_t, "operator new(size_t, nothrow_t)");
WHEELLOAD_LINK_WARNING(_ZnajRKSt9nothrow_t, "operator new[](size_t, nothrow_t)");
WHEELLOAD_LINK_WARNING(_ZnwjSt11align_val_t, "operator new(size_t, align_val_t)");
WHEELLOAD_LINK_WARNING(_ZnajSt11align_val_t, "operator new[](size_t, align_val_t)");
WHEELLOAD_LINK_WARNING(_ZnwjSt11align_val_tRKSt9nothrow_t,
                       "operator new(size_t, align_val_t, nothrow_t)");
WHEELLOAD_LINK_WARNING(_ZnajSt11align_val_tRKSt9nothrow_t,
                       "operator new[](size_t, align_val_t, nothrow_t)");

// The bodies never run (their section is not in the image); they only have to compile.
extern "C" {
WHEELLOAD_HEAP_DISABLED void* malloc(std::size_t) { __builtin_trap(); }
WHEELLOAD_HEAP_DISABLED void* calloc(std::size_t, std::size_t) { __builtin_trap(); }
WHEELLOAD_HEAP_DISABLED void* realloc(void*, std::size_t) { __builtin_trap(); }
WHEELLOAD_HEAP_DISABLED void free(void*) { __builtin_trap(); }
WHEELLOAD_HEAP_DISABLED void* memalign(std::size_t, std::size_t) { __builtin_trap(); }
WHEELLOAD_HEAP_DISABLED void* aligned_alloc(std::size_t, std::size_t) { __builtin_trap(); }
WHEELLOAD_HEAP_DISABLED int posix_memalign(void**, std::size_t, std::size_t) { __builtin_trap(); }
WHEELLOAD_HEAP_DISABLED void* _malloc_r(_reent*, std::size_t) { __builtin_trap(); }
WHEELLOAD_HEAP_DISABLED void* _calloc_r(_reent*, std::size_t, std::size_t) { __builtin_trap(); }
WHEELLOAD_HEAP_DISABLED void* _realloc_r(_reent*, void*, std::size_t) { __builtin_trap(); }
WHEELLOAD_HEAP_DISABLED void _free_r(_reent*, void*) { __builtin_trap(); }
WHEELLOAD_HEAP_DISABLED void* _memalign_r(_reent*, std::size_t, std::size_t) { __builtin_trap(); }
// librdimon's _sbrk is weak; this strong one takes its place.
WHEELLOAD_HEAP_DISABLED void* _sbrk(std::ptrdiff_t) { __builtin_trap(); }
WHEELLOAD_HEAP_DISABLED void* _sbrk_r(_reent*, std::ptrdiff_t) { __builtin_trap(); }
}

WHEELLOAD_HEAP_DISABLED void* operator new(std::size_t) { __builtin_trap(); }
WHEELLOAD_HEAP_DISABLED void* operator new[](std::size_t) { __builtin_trap(); }
WHEELLOAD_HEAP_DISABLED void* operator new(std::size_t, const std::nothrow_t&) noexcept {
  __builtin_trap();
}
WHEELLOAD_HEAP_DISABLED void* operator new[](std::size_t, const std::nothrow_t&) noexcept {
  __builtin_trap();
}
WHEELLOAD_HEAP_DISABLED void* operator new(std::size_t, std::align_val_t) { __builtin_trap(); }
WHEELLOAD_HEAP_DISABLED void* operator new[](std::size_t, std::align_val_t) { __builtin_trap(); }
WHEELLOAD_HEAP_DISABLED void* operator new(std::size_t, std::align_val_t,
                                           const std::nothrow_t&) noexcept {
  __builtin_trap();
}
WHEELLOAD_HEAP_DISABLED void* operator new[](std::size_t, std::align_val_t,
                                             const std::nothrow_t&) noexcept {
  __builtin_trap();
}

// mps2.ld asserts that this symbol exists, so an image linked without this file fails to link.
extern "C" __attribute__((used)) const char wheelload_heap_guard_linked = 1;
