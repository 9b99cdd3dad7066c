#!/usr/bin/env bash
# Runs inside the vcan VM (tests/vcan/run-in-vm.sh): the bench workflow with the real tools.
# Usage: interop_vcan.sh SOURCE_DIR BIN_DIR RECORDING_DIR OUT_DIR
#   First, wheelload-sim --can vcan0 --record against a wheelload-ecu records the same scenario
#   over the bus: its bus.log must be byte-identical to the in-process RECORDING_DIR/bus.log.
#   Then:
#   canplayer replays RECORDING_DIR/bus.log (wheelload-sim --record, interface vcan0) onto vcan0
#   into a running wheelload-ecu --tick sensor; candump -L records the bus; the ECU's answers,
#   read and decoded against wheelload.dbc (dbc_decode.py: canmatrix), must agree with the offline
#   wheelload-replay of the same log (tolerance: one raw step, 5 N and 0.0001 LTR; expected and
#   observed: identical), answered sample by answered sample, with none missing.
set -uo pipefail
src="$1"; bin="$2"; rec="$3"; out="$4"
py=/usr/bin/python3
dbc="$src/firmware/protocol/wheelload.dbc"
decode="$src/tests/protocol/dbc_decode.py"
fail() { echo "FAIL: $*" >&2; exit 1; }
[ -s "$rec/bus.log" ] || fail "no recording $rec/bus.log (the replay_record test makes it)"
mkdir -p "$out"; rm -rf "$out"/*.log "$out"/*.json "$out"/*.err "$out"/can-sim "$out"/can-rec 2>/dev/null
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done; wait 2>/dev/null; }
trap cleanup EXIT

# The recording's options: the default scenario starts the observer 10 mm off (--scenario default
# configures the offline replay the same way as --start-offset-mm 10 does the ECU).
offset=10
ip link set vcan0 txqueuelen 1000 2>/dev/null || true
# A socket receive buffer that holds the whole 3 s log: a TCG guest may fall behind canplayer's
# real-time pace for a moment, and a dropped frame would be a missing sample.
sysctl -qw net.core.rmem_default=16777216 net.core.rmem_max=16777216 2>/dev/null || true

# 1. Recording over SocketCAN (the RemoteEcuEstimator path) gives the in-process recording.
"$bin/wheelload-ecu" --can vcan0 --tick sensor --start-offset-mm $offset --exit-when-idle 3 2> "$out/ecu-rec.err" & ecu=$!; pids+=($ecu)
sleep 1
"$bin/wheelload-sim" --can vcan0 --scenario default --duration 3 --can-timeout 5 --out "$out/can-sim" \
    --record "$out/can-rec" --quiet || fail "wheelload-sim --can --record failed"
kill -INT $ecu 2>/dev/null; wait $ecu
cmp "$rec/bus.log" "$out/can-rec/bus.log" || fail "the recording over vcan0 differs from the in-process one"
cmp "$rec/truth.csv" "$out/can-rec/truth.csv" || fail "truth.csv over vcan0 differs from the in-process one"
echo "wheelload-sim --can vcan0 --record: bus.log and truth.csv identical to the in-process recording"

# 2. canplayer into a running ECU, against the offline replay.
"$bin/wheelload-replay" --in "$rec/bus.log" --out "$out/offline.log" --start-offset-mm $offset --quiet \
    || fail "offline wheelload-replay failed"
candump -r 33554432 -L vcan0 > "$out/candump.log" & dump=$!; pids+=($dump)   # a big buffer: a slow guest must not drop frames
"$bin/wheelload-ecu" --can vcan0 --tick sensor --start-offset-mm $offset --exit-when-idle 3 \
    --stats-json "$out/ecu-stats.json" 2> "$out/ecu.err" & ecu=$!; pids+=($ecu)
sleep 1
start=$(date +%s%N)
# <write-if>=<log-if>: frames logged on vcan0 are sent on vcan0.
canplayer -I "$rec/bus.log" vcan0=vcan0 || fail "canplayer failed"
echo "canplayer: $(( ($(date +%s%N) - start) / 1000000 )) ms for $(grep -c '^(' "$rec/bus.log") frames"
wait $ecu || fail "wheelload-ecu exit status $?"
sleep 0.5; kill $dump 2>/dev/null
cat "$out/ecu.err"
# Every frame on the bus, sensors and answers, decodes against the DBC.
$py "$decode" --dbc "$dbc" --log "$out/candump.log" --summary --strict > "$out/decode.txt" \
    || fail "the candump log does not decode: $(tail -3 "$out/decode.txt")"
$py "$decode" --dbc "$dbc" --log "$out/offline.log" --summary --strict > "$out/decode-offline.txt" \
    || fail "the offline output does not decode: $(tail -3 "$out/decode-offline.txt")"
$py - "$src/tests/protocol" "$dbc" "$out" "$rec/bus.log" <<'PY' || exit 1
import json, sys
sys.path.insert(0, sys.argv[1])
import dbc_decode  # canmatrix for the DBC, its own strict reader for candump logs
db = dbc_decode.load_dbc(sys.argv[2])
out = sys.argv[3]
inputs = sum(1 for line in open(sys.argv[4]) if line.startswith("("))

def answers(path):
    """{sample index: {signal: value}} from the WL_LOADS_A/B and WL_LTR frames of source 0x3A,
    per AnsweredSample, the rolling counter unwrapped in order."""
    result, current, wraps, last = {}, {}, 0, None
    for frame in dbc_decode.read_log(path):
        if not frame.is_extended_id or frame.arbitration_id & 0xFF != 0x3A:
            continue
        msg, sigs = dbc_decode.decode_frame(db, frame)
        values = {s.name: v for s, raw, v, status in sigs}
        if msg.name == "WL_LOADS_A":
            current = dict(values)
        elif msg.name == "WL_LOADS_B":
            if current is None:
                continue                # the capture began between WL_LOADS_A and _B
            current.update(values)
            n = values["AnsweredSample"]
            if n is None:
                current = None          # a step on the ECU's timer: answers no sample
                continue
            n = int(n)
            if last is not None and n < last:
                wraps += 1
            last = n
            current["_index"] = wraps * 250 + n
        elif msg.name == "WL_LTR" and current and "_index" in current:
            current.update(values)
            result[current.pop("_index")] = current
            current = None
    return result

ecu, offline = answers(out + "/candump.log"), answers(out + "/offline.log")
stats = json.load(open(out + "/ecu-stats.json"))
print("ECU stats:", stats)
assert stats["rejected_total"] == 0, stats
assert len(offline) >= inputs // 40, (len(offline), inputs)   # one answer per 10 samples of about 3.1 frames
missing = sorted(set(offline) - set(ecu))
assert not missing, "the ECU did not answer samples %s (of %d)" % (missing[:10], len(offline))
worst, valid, compared = {}, 0, 0
for k in sorted(offline):
    a, b = ecu[k], offline[k]
    for name in b:
        if name == "AnsweredSample":
            continue
        x, y = a.get(name), b[name]
        compared += 1
        if x is None or y is None:
            assert x is None and y is None, (k, name, x, y)
            continue
        valid += 1
        step = 5.0 if name.startswith("F") else 1e-4
        d = abs(x - y)
        worst[name] = max(worst.get(name, 0.0), d)
        assert d <= step * (1 + 1e-9), "sample %d %s: ECU %r, offline %r (more than one raw step)" % (k, name, x, y)
print("%d answered samples, %d signal values (%d valid) compared: ECU over vcan0 vs offline replay" %
      (len(offline), compared, valid))
print("largest difference per signal:", {k: round(v, 6) for k, v in sorted(worst.items())})
print("identical" if not any(worst.values()) else "within one raw step")
PY
echo "PASS: canplayer -> wheelload-ecu on vcan0 agrees with wheelload-replay"
