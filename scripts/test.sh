#!/usr/bin/env bash
# Quick start 2: install what is missing, build, run the whole test suite (unit, command-line,
# and, where their scripts are present, the vcan VM and the Cortex-M target tests), then the
# robustness checks: the tests again under ASan + UBSan, and the libFuzzer targets.
set -euo pipefail
WHEELLOAD_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export WHEELLOAD_ROOT
# shellcheck source=lib/deps.sh
source "$WHEELLOAD_ROOT/scripts/lib/deps.sh"
# Each stage's start and the time so far, so a slow run's log says where the time went.
stage() { printf '== test.sh: %s (at %d s)\n' "$1" "$SECONDS" >&2; }

stage "packages"
wheelload_ensure_packages "${wheelload_core_packages[@]}"
[ -x "$WHEELLOAD_ROOT/tests/vcan/install-deps.sh" ] && "$WHEELLOAD_ROOT/tests/vcan/install-deps.sh"
[ -x "$WHEELLOAD_ROOT/toolchain/install-deps.sh" ] && "$WHEELLOAD_ROOT/toolchain/install-deps.sh"

# The `ci` preset (CMakePresets.json): the host build in build/, then every host test (fast, slow
# and the vcan VM tiers; README "Running tests" says how to run one tier or one test).
stage "host build and tests"
(cd "$WHEELLOAD_ROOT" && cmake --preset ci >/dev/null && cmake --build --preset ci && ctest --preset ci)

# On-board ECU targets (docs/targets.md): the Cortex-M4F / M7 images and their QEMU self-tests,
# their footprint, then the aarch64 Linux cross build with the tests under qemu-aarch64.
stage "Cortex-M targets"
WHEELLOAD_JOBS="${WHEELLOAD_JOBS:-2}" "$WHEELLOAD_ROOT/scripts/build-targets.sh"
"$WHEELLOAD_ROOT/scripts/footprint.sh" "$WHEELLOAD_ROOT/build-m4f" "$WHEELLOAD_ROOT/build-m7"
stage "aarch64"
WHEELLOAD_JOBS="${WHEELLOAD_JOBS:-2}" "$WHEELLOAD_ROOT/scripts/build-aarch64.sh"

# Robustness (docs/robustness.md): the unit, command-line, protocol and replay tests again under
# AddressSanitizer + UndefinedBehaviorSanitizer (build-asan), then each libFuzzer target for
# WHEELLOAD_FUZZ_SECONDS (build-fuzz, clang).
stage "sanitizers and fuzzing"
WHEELLOAD_JOBS="${WHEELLOAD_JOBS:-2}" WHEELLOAD_FUZZ_SECONDS="${WHEELLOAD_FUZZ_SECONDS:-20}" \
  "$WHEELLOAD_ROOT/scripts/run-fuzz-and-sanitizers.sh"
stage "done"
