// Must not link: operator new is refused in MCU images (hal/mcu/heap_guard.cpp). ctest checks
// the linker's message (target.heap_probe_new).
int main() {
  int* volatile value = new int(42);
  const int result = *value == 42 ? 0 : 1;
  delete value;
  return result;
}
