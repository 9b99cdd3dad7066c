#!/usr/bin/env bash
# Benchmark (not a timed test): the default scenario through the firmware in process at each bus
# profile (issue 16), printing per-wheel RMS load error % of static, LTR RMS and valid share.
# Usage: tests/accuracy/profile_matrix.sh [BUILD_DIR] [extra wheelload-sim options]
set -euo pipefail
build=${1:-build}
shift || true
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for p in j1939-500k j1939-250k j1939-fd; do
  "$build/bin/wheelload-sim" --scenario default --estimator ecu --bus-profile "$p" --out "$out/$p" --quiet "$@" || true
  /usr/bin/python3 - "$p" "$out/$p/summary.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[2]))
e = d.get("wheel_load_rms_error_pct") or []
print(sys.argv[1], " ".join(f"{x:.2f}" for x in e) or "no valid loads", "LTR", d.get("ltr_rms_error"),
      "valid", d.get("estimate_availability"))
PY
done
