#!/usr/bin/env bash
# Quick start 1: install what is missing, build, run the default scenario, print its summary.
# Usage: ./scripts/demo.sh [OUT_DIR]   (default: out/default)
set -euo pipefail
WHEELLOAD_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export WHEELLOAD_ROOT
# shellcheck source=lib/deps.sh
source "$WHEELLOAD_ROOT/scripts/lib/deps.sh"
out="${1:-$WHEELLOAD_ROOT/out/default}"

wheelload_ensure_packages "${wheelload_core_packages[@]}"
wheelload_build_host build
"$WHEELLOAD_ROOT/build/bin/wheelload-sim" --scenario default --out "$out"
if [ -x "$WHEELLOAD_ROOT/scripts/plot-figures.py" ]; then
  /usr/bin/python3 "$WHEELLOAD_ROOT/scripts/plot-figures.py" "$out" || echo "demo: figures were not drawn (see above)" >&2
fi
echo "demo: results in $out"
