#!/usr/bin/env bash
# Runs inside the vcan VM (tests/vcan/run-in-vm.sh): the firmware on a real SocketCAN vcan0.
# Usage: ecu_over_vcan.sh SOURCE_DIR BIN_DIR OUT_DIR CASE
#   accuracy:  wheelload-ecu --can vcan0 + wheelload-sim --can vcan0 --scenario default; the
#              figures from the bus must match the in-process run; candump -L of the traffic
#              must decode against wheelload.dbc.
#   malformed: cansend sends malformed frames to a running wheelload-ecu; it counts each kind
#              and keeps running (its status frames keep coming).
set -uo pipefail
src="$1"; bin="$2"; out="$3"; case_name="$4"
py=/usr/bin/python3
dbc="$src/firmware/protocol/wheelload.dbc"
decode="$src/tests/protocol/dbc_decode.py"
mkdir -p "$out"; rm -f "$out"/*.json "$out"/*.log 2>/dev/null
fail() { echo "FAIL: $*" >&2; exit 1; }
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done; wait 2>/dev/null; }
trap cleanup EXIT

case "$case_name" in
accuracy)
  ip link set vcan0 txqueuelen 1000 2>/dev/null || true   # room for a sample's frames while the ECU runs
  candump -r 33554432 -L vcan0 > "$out/bus.log" & pids+=($!)   # a big buffer: a slow guest must not drop frames
  "$bin/wheelload-ecu" --can vcan0 --tick sensor --diagnostics --start-offset-mm 10 --exit-when-idle 5 \
      --stats-json "$out/ecu-stats.json" 2> "$out/ecu.err" & ecu=$!; pids+=($ecu)
  sleep 1
  start=$(date +%s)
  # 15 s of the default drive (its first lane change from 8 s): the truck plant made the 30 s run
  # take 4.5 minutes in the software-emulated guest
  "$bin/wheelload-sim" --can vcan0 --scenario default --duration 15 --out "$out/over-can" --quiet --can-timeout 5 \
      || fail "wheelload-sim --can failed"
  echo "over-can run took $(( $(date +%s) - start )) s"
  "$bin/wheelload-sim" --scenario default --duration 15 --out "$out/in-process" --quiet || fail "in-process run failed"
  kill -INT $ecu 2>/dev/null; wait $ecu   # it may have stopped on its own (--exit-when-idle)
  sleep 0.5; kill "${pids[0]}" 2>/dev/null
  cat "$out/ecu.err"
  $py - "$out" <<'PY' || exit 1
import json, sys
d = sys.argv[1]
a = json.load(open(d + "/over-can/summary.json"))
b = json.load(open(d + "/in-process/summary.json"))
for name, r in (("over CAN  :", a), ("in process:", b)):
    print(name, ["%.3f" % x for x in r["wheel_load_rms_error_pct"]], "LTR %.4f" % r["ltr_rms_error"],
          "settling %s" % r["settling_time_s"], "first %.3f" % r["first_estimate_s"],
          "availability %.4f" % r["estimate_availability"])
assert a["estimator"] == "ecu-over-can", a["estimator"]
# valid from the first estimate on, but for the start (the road under every real axle, then the
# payload's learning interval: 1.12 s of the 15 s with the road at 100 Hz), as in process
assert a["estimate_availability"] > 0.9, a["estimate_availability"]
assert a["estimate_availability"] >= b["estimate_availability"] - 0.01, (a["estimate_availability"], b["estimate_availability"])
print("scored samples: over CAN %d, in process %d" % (a["scored_samples"], b["scored_samples"]))
# The same firmware on the same samples in lockstep, but stepped once per 100 Hz road sample
# (--tick sensor) where the in-process ECU steps on its 1 ms timer: the figures within 8 % (as
# wheelload-replay's against wheelload-sim's, replay_reproduces-sim: 2.5 % measured there).
for x, y in zip(a["wheel_load_rms_error_pct"], b["wheel_load_rms_error_pct"]):
    assert abs(x - y) <= 0.005 + 0.08 * y, (x, y)
assert abs(a["ltr_rms_error"] - b["ltr_rms_error"]) <= max(0.004, 0.15 * b["ltr_rms_error"])
assert a["scored_samples"] >= 0.99 * b["scored_samples"], (a["scored_samples"], b["scored_samples"])
assert abs(a["first_estimate_s"] - b["first_estimate_s"]) <= 0.021
s = json.load(open(d + "/ecu-stats.json"))
assert s["rejected_total"] == 0, s
assert s["observer_steps"] > 1400, s   # one per 100 Hz road sample
print("ECU stats:", s)
PY
  # The traffic as captured decodes against the DBC, by PGN, every frame.
  frames=$(grep -c '^(' "$out/bus.log")
  # In 15 s at j1939-500k: about 10,700 sensor frames and 7,000 answers (loads, bands, LTR and
  # the diagnostics every 20 ms); candump may still drop some on a starved guest.
  [ "$frames" -gt 14000 ] || fail "only $frames frames captured"
  $py "$decode" --dbc "$dbc" --log "$out/bus.log" --summary --strict > "$out/decode.txt" || fail "bus.log does not decode: $(tail -3 "$out/decode.txt")"
  grep -q "WL_LOADS_A" "$out/decode.txt" || fail "no WL_LOADS_A in the capture"
  grep -q "WL_ROAD_PREVIEW" "$out/decode.txt" || fail "no WL_ROAD_PREVIEW in the capture"
  # the truck plant's own sensor set went over the real bus too (the default estimator's
  # measurements: rejected_total 0 above) and decodes against the DBC, as do the bands
  for m in WL_RIDE_HEIGHT_A WL_RIDE_HEIGHT_C ARI ACCS WL_SEMITRAILER_IMU WL_LOAD_SIGMA WL_RATES_A; do
    grep -q "^$m: " "$out/decode.txt" || fail "no $m in the capture: $(cat "$out/decode.txt")"
  done
  echo "captured $frames frames; all decode against wheelload.dbc"
  ;;
malformed)
  candump -L vcan0,18FF2F3A:1FFFFFFF > "$out/status.log" & pids+=($!)
  "$bin/wheelload-ecu" --can vcan0 --stats-json "$out/ecu-stats.json" 2> "$out/ecu.err" & ecu=$!; pids+=($ecu)
  sleep 1
  # Each kind of bad frame, with the counter it must raise:
  cansend vcan0 0CFF102F#0102                  # suspension A with 2 bytes: dlc
  cansend vcan0 0CFF102F#0102030405          # 5 bytes: dlc
  cansend vcan0 0CFF112F#FFFFFFFFFFFFFFFF    # suspension B, every value not available: value
  cansend vcan0 0CFF102F#00FE00FE00FE00FE    # error codes: value
  cansend vcan0 0CFF1077#0000000000000000    # suspension A from an unexpected source: source
  cansend vcan0 0CFF203A#0000000000000000    # WL_LOADS_A claimed by source 0x3A from outside... ours: ignored
  cansend vcan0 0CFF2055#0000000000000000    # WL_LOADS_A from another node: source
  cansend vcan0 0CFF102F#R                   # remote frame: format
  cansend vcan0 123#DEADBEEF                 # 11-bit frame: other traffic, ignored
  cansend vcan0 18FECA00#0000000000000000    # another node's DM1 (every node sends one): ignored
  sleep 1
  kill -0 $ecu 2>/dev/null || fail "wheelload-ecu died"
  before=$(grep -c '^(' "$out/status.log")
  sleep 1
  after=$(grep -c '^(' "$out/status.log")
  [ "$after" -gt "$before" ] || fail "status frames stopped ($before -> $after)"
  kill -INT $ecu; wait $ecu; rc=$?
  [ $rc -eq 0 ] || fail "wheelload-ecu exit status $rc after Ctrl-C"
  cat "$out/ecu.err"
  $py - "$out/ecu-stats.json" <<'PY' || exit 1
import json, sys
s = json.load(open(sys.argv[1]))
print("ECU stats:", s)
assert s["rejected_dlc"] == 2, s
assert s["rejected_value"] == 2, s
assert s["rejected_source"] == 2, s
assert s["rejected_format"] == 1, s
assert s["rejected_total"] == 7, s
assert s["frames_ignored"] >= 3, s
PY
  # The last status frame reports the 7 rejected frames (bytes 2-3, little-endian).
  last=$(grep '^(' "$out/status.log" | tail -1 | sed 's/.*#//')
  [ "${last:4:4}" = "0700" ] || fail "status frame does not report 7 rejected frames: $last"
  echo "7 malformed frames counted, 3 foreign frames ignored, ECU kept running; status: $last"
  ;;
*) fail "unknown case $case_name" ;;
esac
echo "PASS: $case_name"
