// Fails on purpose: ctest expects QEMU to exit with 3 (main's return value, passed through
// exit(), _exit and SYS_EXIT_EXTENDED), proving that a failing image fails its test.
#include "wheelload/hal/mcu/semihost.hpp"

int main() {
  wheelload::hal::mcu::semihost::write("selftest: FAIL (on purpose, exit code 3)\n");
  return 3;
}
