#!/usr/bin/env bash
# Builds the MCU images for both cores and runs their QEMU tests (ctest -L target):
#   build-m4f: toolchain/cortex-m4f.cmake, qemu-system-arm -M mps2-an386 (Cortex-M4F)
#   build-m7:  toolchain/cortex-m7.cmake,  qemu-system-arm -M mps2-an500 (Cortex-M7)
# then prints the image sizes and the instruction counts of hello_selftest.
#
# Environment: WHEELLOAD_JOBS (build parallelism, default 1), CMAKE_BUILD_TYPE (default
# RelWithDebInfo, the project's default). Exits non-zero if any build or test failed.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
jobs=${WHEELLOAD_JOBS:-1}
build_type=${CMAKE_BUILD_TYPE:-RelWithDebInfo}

"$root/toolchain/install-deps.sh"

declare -A toolchain=([m4f]=cortex-m4f [m7]=cortex-m7)
failed=()

for core in m4f m7; do
  build="$root/build-$core"
  echo "=== $core: configure $build"
  if ! cmake -S "$root" -B "$build" -DWHEELLOAD_HOST=OFF \
      -DCMAKE_TOOLCHAIN_FILE="$root/toolchain/${toolchain[$core]}.cmake" \
      -DCMAKE_BUILD_TYPE="$build_type"; then
    failed+=("$core:configure")
    continue
  fi
  echo "=== $core: build"
  if ! cmake --build "$build" -j"$jobs"; then
    failed+=("$core:build")
    continue
  fi
  echo "=== $core: ctest -L target"
  if ! (cd "$build" && ctest -L target --output-on-failure); then
    failed+=("$core:test")
  fi
done

echo
echo "=== image sizes (bytes; bss includes the stack region)"
for core in m4f m7; do
  mapfile -t images < <(find "$root/build-$core" -name '*.elf' -not -path '*/CMakeFiles/*' 2>/dev/null | sort)
  if [ ${#images[@]} -gt 0 ]; then
    echo "--- $core"
    arm-none-eabi-size "${images[@]}"
  fi
done

echo
echo "=== hello_selftest instruction counts (QEMU -icount shift=0)"
for core in m4f m7; do
  log="$root/build-$core/Testing/Temporary/LastTest.log"
  if [ -f "$log" ]; then
    grep -E 'hello_selftest on|instructions_per_step|stack_used_bytes' "$log" | sed "s/^/$core: /" || true
  fi
done

if [ ${#failed[@]} -gt 0 ]; then
  echo "build-targets: FAILED: ${failed[*]}" >&2
  exit 1
fi
echo "build-targets: all target tests passed"
