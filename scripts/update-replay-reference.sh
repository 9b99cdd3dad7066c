#!/usr/bin/env bash
# Regenerates the committed reference output of the bench replay (tests/replay/data), after a
# reviewed, intended change in the firmware estimator's behaviour (the replay_reference test
# shows the difference). docs/replay.md, "Change indication".
#
# Usage: scripts/update-replay-reference.sh [BUILD_DIR] [--input]
#   BUILD_DIR  a configured build (default: build); wheelload-replay is built there first
#   --input    also re-record the fixed input log (a 2 s default-scenario recording). Only when
#              the input itself must change (e.g. a new sensor frame layout): the point of a
#              fixed input is that it does not move with the simulator.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="build"; input=0
for a in "$@"; do
  case "$a" in
    --input) input=1 ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) build="$a" ;;
  esac
done
case "$build" in /*) ;; *) build="$root/$build" ;; esac
data="$root/tests/replay/data"
cmake --build "$build" -j1 --target wheelload-replay wheelload-sim
if [ $input -eq 1 ]; then
  tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
  "$build/bin/wheelload-sim" --scenario default --duration 2 --out "$tmp/sim" --record "$tmp/rec" --quiet
  cp "$tmp/rec/bus.log" "$data/reference_input.log"
  echo "re-recorded $data/reference_input.log ($(wc -l < "$data/reference_input.log") frames)"
fi
# The firmware's own defaults (no --scenario): what the ECU as built answers to this log.
"$build/bin/wheelload-replay" --in "$data/reference_input.log" --out "$data/reference_output.log" \
    --csv "$data/reference_output.csv" --quiet
echo "regenerated $data/reference_output.log ($(wc -l < "$data/reference_output.log") frames) and reference_output.csv"
(cd "$root" && git diff --stat -- tests/replay/data 2>/dev/null) || true
echo "review the change (git diff tests/replay/data/reference_output.csv) and commit it with the change that caused it"
