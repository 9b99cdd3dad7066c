#!/usr/bin/env bash
# Quick start 2: install what is missing, build, run the whole test suite (unit, command-line,
# and, where their scripts are present, the vcan VM and the Cortex-M target tests).
set -euo pipefail
WHEELLOAD_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export WHEELLOAD_ROOT
# shellcheck source=lib/deps.sh
source "$WHEELLOAD_ROOT/scripts/lib/deps.sh"

wheelload_ensure_packages "${wheelload_core_packages[@]}"
[ -x "$WHEELLOAD_ROOT/tests/vcan/install-deps.sh" ] && "$WHEELLOAD_ROOT/tests/vcan/install-deps.sh"
[ -x "$WHEELLOAD_ROOT/toolchain/install-deps.sh" ] && "$WHEELLOAD_ROOT/toolchain/install-deps.sh"

wheelload_build_host build
ctest --test-dir "$WHEELLOAD_ROOT/build" --output-on-failure -j2 --timeout 1200
