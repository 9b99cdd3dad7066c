#!/usr/bin/env bash
# Measures wheelload-replay's speed as a multiple of real time on the default scenario's 30 s
# log (recorded with wheelload-sim --record), and checks that repeated replays are byte-identical.
# Not a timed test: run it by hand on an idle machine (docs/replay.md, "Speed").
#
# Usage: scripts/measure-replay-speed.sh [BUILD_DIR] [RUNS]     (defaults: build, 5)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-build}"; runs="${2:-5}"
case "$build" in /*) ;; *) build="$root/$build" ;; esac
bin="$build/bin"
[ -x "$bin/wheelload-replay" ] && [ -x "$bin/wheelload-sim" ] || { echo "build wheelload-sim and wheelload-replay in $build first" >&2; exit 2; }
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
"$bin/wheelload-sim" --scenario default --out "$tmp/sim" --record "$tmp/rec" --quiet
echo "log: $(wc -l < "$tmp/rec/bus.log") frames, 30 s ($(du -k "$tmp/rec/bus.log" | cut -f1) KiB); build type $(grep -s '^CMAKE_BUILD_TYPE:' "$build/CMakeCache.txt" | cut -d= -f2)"
speeds=()
for k in $(seq 1 "$runs"); do
  "$bin/wheelload-replay" --in "$tmp/rec/bus.log" --out "$tmp/out$k.log" --stats-json "$tmp/stats$k.json" --quiet
  s=$(/usr/bin/python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print("%.0f %.3f" % (d["speed_x_realtime"], d["wall_time_s"]))' "$tmp/stats$k.json")
  echo "run $k: ${s% *}x real time (${s#* } s wall)"
  speeds+=("${s% *}")
  [ "$k" -eq 1 ] || cmp -s "$tmp/out1.log" "$tmp/out$k.log" || { echo "run $k output differs from run 1" >&2; exit 1; }
done
sorted=$(printf '%s\n' "${speeds[@]}" | sort -n)
echo "median $(echo "$sorted" | sed -n "$(( (runs + 1) / 2 ))p")x, min $(echo "$sorted" | head -1)x, max $(echo "$sorted" | tail -1)x real time (one core)"
echo "all $runs output logs byte-identical: $(md5sum < "$tmp/out1.log" | cut -d' ' -f1) ($(wc -l < "$tmp/out1.log") frames)"
# Also with --csv, as a bench run would use it.
"$bin/wheelload-replay" --in "$tmp/rec/bus.log" --out "$tmp/csv.log" --csv "$tmp/out.csv" --stats-json "$tmp/csv.json" --quiet
/usr/bin/python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print("with --csv: %.0fx real time" % d["speed_x_realtime"])' "$tmp/csv.json"
