#!/usr/bin/env bash
# Cross-builds the host tree for 64-bit Arm Linux (an ECU running Linux: wheelload-ecu, the tools
# and the tests) with toolchain/aarch64-linux-gnu.cmake, and runs the tests under qemu-aarch64
# (CMAKE_CROSSCOMPILING_EMULATOR; Debian's qemu-user):
#   build-aarch64/   configure, build, ctest (unit and protocol tests; see the exclusions below)
#
# Dependencies without an arm64 package on this machine:
#   - GoogleTest: compiled from /usr/src/googletest (tests/CMakeLists.txt does so when cross
#     compiling).
#   - nlohmann-json, CLI11: header-only and architecture-independent; their host package configs
#     are used directly (<Pkg>_DIR), as the toolchain file does for Eigen.
#   - fmt: libfmt-dev:arm64 needs dpkg --add-architecture arm64 and pulls libc6:arm64, which
#     forces the host's libc6 to the same version (an upgrade of the build machine's C library);
#     instead fmt runs header-only (FMT_HEADER_ONLY) from the host's arch-independent headers,
#     through a small package config written into the build folder.
#   - Google Benchmark (bench/): x86-64 only; wheelload-bench is left out of the aarch64 build.
# Run here: the fast GoogleTest cases (label unit-fast: cmake/test_tiers.cmake) and the protocol
# tests, whose executables ctest starts itself (through the emulator). Not the unit-slow cases
# (test_faults, test_pitch_estimator, test_payload: whole plant runs, about 90 s each under qemu,
# 20 of the stage's 25 minutes; the firmware they exercise is also checked on foreign instruction
# sets by the Cortex-M self-test vectors, docs/targets.md), nor the architecture-independent
# python checks labelled plain `unit` (the SymPy derivation). Not run: the tests whose shell scripts start an aarch64 tool directly (labels
# cli, replay, accuracy...: that needs binfmt_misc, which containers do not mount) and the vcan
# tests (they need a VM).
#
# Unit tests: only those of what runs on the ECU (ecu_unit_tests below: the generated model, the
# observer, the protocol codec, the HAL backends, the ECU application and its parts). The
# simulator's own tests (plants, road, scenarios, harness frames, sensors, scorer, command line)
# test host code that never runs on the target; building them, and the truck plant's two mutants,
# was half of this stage's compile time.
# Built: only the programs those tests run, and wheelload-ecu. RelWithDebInfo at -g1 (line
# tables, as the host's ci preset: full debug information is a third of the compile time).
# Environment: WHEELLOAD_JOBS (build and test parallelism, default 1), CMAKE_BUILD_TYPE (default
# RelWithDebInfo). Exits non-zero if the build or a test failed.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
jobs=${WHEELLOAD_JOBS:-1}
build_type=${CMAKE_BUILD_TYPE:-RelWithDebInfo}
build="$root/build-aarch64"
test_labels='^(unit-fast|protocol)$'
# The fast unit tests of the ECU's code (tests/unit/test_<name>.cpp); the slow ones (faults,
# pitch_estimator, payload) are not run here, so not built.
ecu_unit_tests='model;observer;protocol;hal_memory;hal_candump;app;diagnostics;ecu_parts;output_profiles;rollover;pitch_multirate'
# shellcheck source=lib/test_targets.sh
source "$root/scripts/lib/test_targets.sh"

"$root/toolchain/install-deps.sh"

shims="$build/cmake-shims"
mkdir -p "$shims/fmt" "$shims/benchmark"
cat > "$shims/fmt/fmt-config.cmake" <<'CMAKE'
# Written by scripts/build-aarch64.sh: fmt header-only from the host's headers (/usr/include/fmt,
# architecture-independent), so the aarch64 build links no x86-64 libfmt.
if(NOT TARGET fmt::fmt)
  add_library(fmt::fmt INTERFACE IMPORTED)
  set_target_properties(fmt::fmt PROPERTIES INTERFACE_COMPILE_DEFINITIONS FMT_HEADER_ONLY=1)
endif()
set(fmt_VERSION 9.1.0)
CMAKE
# Google Benchmark (bench/, wheelload-bench) is a compiled x86-64 library on this machine: the
# benchmark is not built for aarch64. An empty package satisfies find_package(benchmark), and the
# project include below takes wheelload-bench out of `all`.
cat > "$shims/benchmark/benchmark-config.cmake" <<'CMAKE'
# Written by scripts/build-aarch64.sh: no Google Benchmark for aarch64 (see cross-overrides.cmake).
if(NOT TARGET benchmark::benchmark)
  add_library(benchmark::benchmark INTERFACE IMPORTED)
endif()
CMAKE
cat > "$shims/cross-overrides.cmake" <<'CMAKE'
# Written by scripts/build-aarch64.sh, included after project(wheelload): at the end of the top
# level, keep the host-only benchmark out of the aarch64 build.
function(wheelload_cross_overrides)
  if(TARGET wheelload-bench)
    set_target_properties(wheelload-bench PROPERTIES EXCLUDE_FROM_ALL TRUE)
    message(STATUS "build-aarch64: wheelload-bench not built (no Google Benchmark for aarch64)")
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL wheelload_cross_overrides)
CMAKE

start=$(date +%s)
echo "=== aarch64: configure $build"
cmake -S "$root" -B "$build" \
  -DCMAKE_TOOLCHAIN_FILE="$root/toolchain/aarch64-linux-gnu.cmake" \
  -DCMAKE_BUILD_TYPE="$build_type" \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG" \
  -Dfmt_DIR="$shims/fmt" \
  -Dbenchmark_DIR="$shims/benchmark" \
  -DCMAKE_PROJECT_wheelload_INCLUDE="$shims/cross-overrides.cmake" \
  -DWHEELLOAD_UNIT_TESTS_ONLY="$ecu_unit_tests" -DWHEELLOAD_SELECTED_TARGETS= \
  -Dnlohmann_json_DIR=/usr/share/cmake/nlohmann_json \
  -DCLI11_DIR=/usr/share/cmake/CLI11 >/dev/null
# Only what the tests below run (scripts/lib/test_targets.sh) and the ECU program itself: the
# host tools the command-line tests call are not run here.
mapfile -t targets < <(wheelload_test_targets "$build" "wheelload-ecu" -L "$test_labels")
echo "=== aarch64: build ${#targets[@]} targets (-j$jobs)"
wheelload_build_selected "$build" "$jobs" "${targets[@]}"
built=$(date +%s)
echo "=== aarch64: ctest under qemu-aarch64"
status=0
# One qemu-aarch64 process per test: as many at once as build jobs (the tests share no files).
(cd "$build" && ctest --output-on-failure -j"$jobs" -L "$test_labels" --timeout 600) || status=$?
file "$build/bin/wheelload-ecu" 2>/dev/null || true
echo "build-aarch64: build $((built - start)) s, tests $(($(date +%s) - built)) s"
if [ "$status" -ne 0 ]; then
  echo "build-aarch64: FAILED" >&2
  exit 1
fi
echo "build-aarch64: all aarch64 tests passed"
