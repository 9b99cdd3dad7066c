#!/usr/bin/env bash
# Bench replay of faulty logs (docs/robustness.md): the 3 s recording of the replay_record
# fixture, mangled as a real logger or bus mangles it, replayed by wheelload-replay. For each
# fault: exit status 0, every number in the CSV and the summary finite (a "not available" value
# is an empty cell), the counts the fault calls for, the loads flagged where an input is missing,
# and the loads back (equal to the clean replay's where the fault cannot change them).
# Usage: replay_faults.sh REPLAY SOURCE_DIR OUT_DIR
set -uo pipefail
replay="$1"; src="$2"; out="$3"
py=/usr/bin/python3
rec="$out/rec"
work="$out/faults"
fail() { echo "FAIL: $*" >&2; exit 1; }
[ -s "$rec/bus.log" ] && [ -s "$rec/truth.csv" ] || fail "no recording in $rec (the replay_record test makes it)"
rm -rf "$work"; mkdir -p "$work"

# The faulty logs, deterministic (a fixed seed): one per fault.
$py - "$rec/bus.log" "$work" <<'EOF' || fail "could not write the faulty logs"
import random, re, sys
src, work = sys.argv[1], sys.argv[2]
lines = open(src).read().splitlines()
pat = re.compile(r"^\((\d+)\.(\d{6})\) (\S+) ([0-9A-F]{8})#([0-9A-F]*)$")
def parse(l):
    m = pat.match(l)
    return int(m.group(1)) * 1000000 + int(m.group(2)), m.group(3), m.group(4), m.group(5)
recs = [parse(l) for l in lines]
t0 = recs[0][0]
def t_s(r): return (r[0] - t0) * 1e-6
def fmt(t, i, cid, data): return "(%d.%06d) %s %s#%s" % (t // 1000000, t % 1000000, i, cid, data)
def write(name, out_lines): open("%s/%s.log" % (work, name), "w").write("\n".join(out_lines) + "\n")
def pgn(cid): return (int(cid, 16) >> 8) & 0x3FFFF
SUSP_A, SUSP_B = 0xFF10, 0xFF11
# The default estimator's own measurements: the ride heights (10 ms frames).
RIDE_A, RIDE_B = 0xFF15, 0xFF16
rng = random.Random(2024)
# 10 % of the lines lost at random, all through the log
write("loss10", [l for l in lines if rng.random() >= 0.10])
# every line lost from 1.5 to 1.65 s (longer than the timeouts; the loads are valid from 1.12 s)
write("burst", [l for l, r in zip(lines, recs) if not (1.5 <= t_s(r) < 1.65)])
# every line from 1.0 to 1.5 s logged twice
out = []
for l, r in zip(lines, recs):
    out.append(l)
    if 1.0 <= t_s(r) < 1.5: out.append(l)
write("duplicated", out)
# 10 % of the lines swapped with the next one from 1.0 to 2.0 s (later stamp first)
out = list(lines); i = 0
while i + 1 < len(out):
    if 1.0 <= t_s(recs[i]) < 2.0 and rng.random() < 0.10:
        out[i], out[i + 1] = out[i + 1], out[i]; i += 2
    else:
        i += 1
write("reordered", out)
# WL_RIDE_HEIGHT_A stuck at its last payload from 1.5 to 2.0 s (the loads valid from 1.12 s)
out = []; last = None
for l, r in zip(lines, recs):
    if pgn(r[2]) == RIDE_A:
        if 1.5 <= t_s(r) < 2.0 and last is not None: l = fmt(r[0], r[1], r[2], last)
        else: last = r[3]
    out.append(l)
write("stuck", out)
# WL_RIDE_HEIGHT_B with one signal not available / error / reserved from 1.5 to 1.65 s
out = []; k = 0
for l, r in zip(lines, recs):
    if pgn(r[2]) == RIDE_B and 1.5 <= t_s(r) < 1.65:
        d = bytearray.fromhex(r[3]); raw = [0xFF00, 0xFE01, 0xFB00][k % 3]; at = 2 * (k % 4)
        d[at], d[at + 1] = raw & 0xFF, raw >> 8; k += 1
        l = fmt(r[0], r[1], r[2], d.hex().upper())
    out.append(l)
write("notavailable", out)
# 4 frames of other ECUs' traffic per millisecond from 1.0 to 2.0 s (a 500 kbit/s bus at full load)
# (the recording's frames come every 10 ms: the flood fills each millisecond up to the next line)
out = []; last_ms = 999; n = 0
for l, r in zip(lines, recs):
    ms = (r[0] - t0) // 1000
    while last_ms < min(ms, 1999):
        last_ms += 1
        stamp = t0 + last_ms * 1000
        for j in range(4):
            cid = "%08X" % ((6 << 26) | ([0xF004, 0xF003, 0xFECA, 0xFEF2][j] << 8) | [0x00, 0x03, 0x21, 0x17][j])
            out.append(fmt(stamp, r[1], cid, "%016X" % ((n * 2654435761) & 0xFFFFFFFFFFFFFFFF))); n += 1
    out.append(l)
write("flood", out)
print("flood frames %d" % n)
# the logger's clock jittering: every sample's stamps moved by -0.3..+0.3 ms (same for its frames)
out = []; shift = {}
for l, r in zip(lines, recs):
    ms = (r[0] - t0) // 1000
    if ms not in shift: shift[ms] = rng.randint(-300, 300) if ms > 0 else 0
    out.append(fmt(r[0] + shift[ms], r[1], r[2], r[3]))
write("jitter", out)
EOF

# Replays each log; checks the exit status and that every number it wrote is finite.
run_replay() {  # run_replay NAME [extra options]
  local name="$1"; shift
  "$replay" --in "$work/$name.log" --out "$work/$name.out.log" --csv "$work/$name.csv" --stats-json "$work/$name.json" \
      --truth "$rec/truth.csv" --summary "$work/$name.summary.json" --scenario "$rec/scenario.json" --quiet "$@" \
      2> "$work/$name.err" || fail "$name: exit status $? ($(head -3 "$work/$name.err"))"
  $py - "$work/$name.csv" "$work/$name.summary.json" <<'EOF' || fail "$name: a non-finite number in the outputs"
import csv, json, math, sys
for row in csv.DictReader(open(sys.argv[1])):
    for k, v in row.items():
        if v != "" and not math.isfinite(float(v)): sys.exit("%s = %s" % (k, v))
def walk(x):
    if isinstance(x, float) and not math.isfinite(x): sys.exit("summary: %r" % x)
    if isinstance(x, dict): [walk(v) for v in x.values()]
    if isinstance(x, list): [walk(v) for v in x]
walk(json.load(open(sys.argv[2])))
EOF
}
stat() { $py -c 'import json, sys
d = json.load(open(sys.argv[1]))
for k in sys.argv[2:]: d = d[k]
print(d)' "$work/$1.json" "${@:2}"; }
# csv_check NAME 'python expression over rows r (a list of dicts with t = float(t_s))' MESSAGE
csv_check() {
  $py - "$work/$1.csv" "$2" <<'EOF' || fail "$1: $3"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
for r in rows: r["t"] = float(r["t_s"])
ok = eval(sys.argv[2], {"rows": rows, "any": any, "all": all, "len": len, "sum": sum})
sys.exit(0 if ok else 1)
EOF
}
loads_of() { grep -E '0CFF2[01]3A#' "$work/$1.out.log" | cut -d' ' -f3 | sort > "$work/$1.loads"; }

cp "$rec/bus.log" "$work/clean.log"
run_replay clean
loads_of clean

# 10 % random loss: the firmware steps on the samples that complete, every number stays finite,
# and the loads are valid most of the time (an input may time out where several frames in a row
# are lost: CCVS comes every 100 ms and times out after 300 ms)
run_replay loss10
csv_check loss10 'sum(r["loads_valid"] == "1" for r in rows if r["t"] >= 1.2) >= 0.7 * len([r for r in rows if r["t"] >= 0.5])' \
  "loads valid less than 70 % of the time"
[ "$(stat loss10 samples)" -lt "$(stat clean samples)" ] || fail "loss10: no sample lost"

# a 150 ms burst: one gap stepped on the timer, the loads flagged in it, the stale inputs in the
# status columns, an observer restart, and the loads back once the road is known again
run_replay burst
[ "$(stat burst gaps)" -eq 1 ] || fail "burst: $(stat burst gaps) gaps, expected 1"
# (flagged once the inputs time out: the ride heights and the road after 50 ms, the last
# sample at 1.49 s; the road fresh again once it is known under every axle, 0.55 s after the
# burst, and the loads once the integrity window has filled: measured 2.68 s)
csv_check burst 'all(r["loads_valid"] == "0" for r in rows if 1.545 <= r["t"] < 1.65)' "loads not flagged in the burst"
csv_check burst 'any(r["deflection_fresh"] == "0" for r in rows if 1.5 <= r["t"] < 1.8)' "no stale deflection in the status"
csv_check burst 'any(r["loads_valid"] == "1" for r in rows if 2.2 <= r["t"] < 2.8)' "loads not back"
[ "$(stat burst ecu observer_restarts)" -eq 2 ] || fail "burst: $(stat burst ecu observer_restarts) observer starts"

# (the loads are valid from 1.12 s: the road under every axle, the payload learning interval)
# duplicated lines: nothing rejected, the loads stay valid and finite (in the sensor-synchronous
# replay a duplicated WL_SUSPENSION_B pairs the next samples' frames one frame later: see
# docs/robustness.md)
run_replay duplicated
[ "$(stat duplicated ecu rejected_total)" -eq 0 ] || fail "duplicated: frames rejected"
# every repeated road line (50 in the 0.5 s, at 100 Hz) is told by its sample counter and ignored
[ "$(stat duplicated ecu stale_frames)" -eq 50 ] || fail "duplicated: $(stat duplicated ecu stale_frames) stale road frames, expected 50"
[ "$(stat clean ecu stale_frames)" -eq 0 ] || fail "clean: $(stat clean ecu stale_frames) stale road frames"
csv_check duplicated 'all(r["loads_valid"] == "1" for r in rows if r["t"] >= 1.2)' "loads flagged"

# reordered lines: the stamps that go back are counted, nothing is rejected, the loads stay valid
run_replay reordered
# (a swap inside one 10 ms group of equal stamps goes unseen: some 70 swaps, 9 stamps back)
[ "$(stat reordered out_of_order)" -gt 3 ] || fail "reordered: $(stat reordered out_of_order) out-of-order stamps"
csv_check reordered 'all(r["loads_valid"] == "1" for r in rows if r["t"] >= 1.2)' "loads flagged"

# a stuck ride-height sensor (1.5 to 2.0 s): valid data, accepted, but frozen while the truck
# moves: found once after the stuck timeout (100 ms), the loads flagged and DeflectionPlausible
# = 0 until the sensor moves again; the estimator restarts then, and its loads are valid again
# once the integrity window (0.2 s) has filled
run_replay stuck
[ "$(stat stuck ecu rejected_total)" -eq 0 ] || fail "stuck: frames rejected"
[ "$(stat stuck ecu stuck_detections)" -eq 1 ] || fail "stuck: $(stat stuck ecu stuck_detections) detections, expected 1"
csv_check stuck 'all(r["loads_valid"] == "1" for r in rows if 1.4 <= r["t"] < 1.6)' "loads flagged before the stuck timeout"
csv_check stuck 'all(r["loads_valid"] == "0" and r["deflection_plausible"] == "0" for r in rows if 1.62 <= r["t"] < 2.0)' \
  "loads not flagged while the sensor is frozen"
csv_check stuck 'all(r["deflection_plausible"] == "1" for r in rows if r["t"] >= 2.02)' "still implausible after the sensor moves again"
# (measured: back at 2.64 s, 0.64 s after the restart, where the 1 kHz feed took 0.25 s)
csv_check stuck 'all(r["loads_valid"] == "1" for r in rows if r["t"] >= 2.7)' \
  "loads not back after the sensor moves again"

# not available / error / reserved values: every such frame rejected and counted, the loads
# flagged once no usable WL_RIDE_HEIGHT_B has arrived for its timeout (50 ms), and back afterwards
run_replay notavailable
[ "$(stat notavailable ecu rejected_value)" -eq 15 ] || fail "notavailable: $(stat notavailable ecu rejected_value) rejected values, expected 15"
csv_check notavailable 'any(r["loads_valid"] == "0" for r in rows if 1.5 <= r["t"] < 1.7)' "loads not flagged"
csv_check notavailable 'any(r["rejected_frames"] not in ("", "0") for r in rows if r["t"] >= 1.6)' "status does not count the rejected frames"
# (measured at 100 Hz: back at 2.12 s, 0.42 s after the restart)
csv_check notavailable 'all(r["loads_valid"] == "1" for r in rows if r["t"] >= 2.45)' "loads not back"

# a full-bus-load flood of other traffic: every frame ignored, the load frames exactly the clean log's
run_replay flood
# (the recording's own slope-sensor frames and the seed's suspension frames are ignored too:
# known inputs the default estimator does not use)
flood_ignored=$(( 4000 + $(stat clean ecu frames_ignored) ))
[ "$(stat flood ecu frames_ignored)" -eq $flood_ignored ] || fail "flood: $(stat flood ecu frames_ignored) frames ignored, expected $flood_ignored"
loads_of flood
cmp -s "$work/clean.loads" "$work/flood.loads" || fail "flood: the load frames differ from the clean log's"

# a jittering logger clock: no sample lost, outputs finite, the loads valid
run_replay jitter
[ "$(stat jitter samples)" -eq "$(stat clean samples)" ] || fail "jitter: $(stat jitter samples) samples"
csv_check jitter 'all(r["loads_valid"] == "1" for r in rows if r["t"] >= 1.2)' "loads flagged"

for n in clean loss10 burst duplicated reordered stuck notavailable flood jitter; do
  printf '%-13s samples %5s  rejected %4s  ignored %5s  out-of-order %3s  gaps %s  restarts %s  ltr RMS error %s\n' "$n" \
    "$(stat $n samples)" "$(stat $n ecu rejected_total)" "$(stat $n ecu frames_ignored)" "$(stat $n out_of_order)" \
    "$(stat $n gaps)" "$(stat $n ecu observer_restarts)" \
    "$($py -c 'import json,sys; e = json.load(open(sys.argv[1]))["ltr_rms_error"]; print("n/a (nothing scored)" if e is None else round(e, 4))' "$work/$n.summary.json")"
done
echo "faulty logs: every output finite, counts and flags as expected"
