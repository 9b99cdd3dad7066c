// Must not link: malloc is refused in MCU images (hal/mcu/heap_guard.cpp). ctest checks the
// linker's message (target.heap_probe_malloc).
#include <cstdlib>

int main() {
  void* volatile block = std::malloc(16);
  std::free(block);
  return block != nullptr ? 0 : 1;
}
