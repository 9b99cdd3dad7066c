#!/usr/bin/python3
"""replay_canmatrix.py: the replay's answers decoded by canmatrix agree with its --csv (test replay_canmatrix).

wheelload-replay writes every frame the firmware sent (--out, candump -l) and the same answers
decoded by the C++ codec (--csv, harness::absorb_ecu_frame). This decodes every frame of the
output log with the committed DBC read by canmatrix (Debian python3-canmatrix), matched by PGN,
the J1939 not-available/error codes applied (tests/protocol/dbc_decode.py), and rebuilds each
CSV row: a row is written after each firmware step that sent WL_LOADS_B, so its values are those
of the frames up to the last one of that step (each step's frames carry the step's own log time:
a WL_STATUS sent by a step between two samples belongs to the next row). Every row and column must agree (10 significant digits,
the CSV's precision), and every frame must be a frame of the DBC from source address 0x3A.

Usage: replay_canmatrix.py SOURCE_DIR ANSWERS.log ANSWERS.csv
"""
import csv
import os
import sys

src, log_path, csv_path = sys.argv[1:4]
sys.path.insert(0, os.path.join(src, "tests", "protocol"))
import dbc_decode  # noqa: E402  (canmatrix for the DBC; the strict candump -l reader)

db = dbc_decode.load_dbc(os.path.join(src, "firmware", "protocol", "wheelload.dbc"))
STATUS = ["ObserverConverged", "DeflectionFresh", "SpeedFresh", "LateralAccelFresh", "RoadFresh", "LoadsValid",
          None, "DeflectionPlausible", "RejectedFrames", "MissedPeriods", None, "ObserverRestarts"]
STATUS_COLUMNS = ["converged", "deflection_fresh", "speed_fresh", "lateral_fresh", "road_fresh", "status_loads_valid",
                  None, "deflection_plausible", "rejected_frames", "missed_periods", None, "observer_restarts"]


def fail(text):
    sys.exit("FAIL: " + text)


rows = []        # rebuilt CSV rows: {column: value or None}
state = {}       # the report, as absorb_ecu_frame keeps it between frames
pending = None   # the row of the last WL_LOADS_B, completed by the frames after it
frames = 0
per_message = {}


def flush():
    global pending
    if pending is not None:
        row = dict(state)
        row["log_time"] = pending
        rows.append(row)
    pending = None


for frame in dbc_decode.read_log(log_path):
    frames += 1
    where = "%s:%d" % (log_path, frame.line_number)
    if pending is not None and "%.6f" % frame.timestamp != pending:
        flush()  # the step that sent the last WL_LOADS_B is over
    if not frame.is_extended_id or frame.arbitration_id & 0xFF != 0x3A:
        fail("%s: frame %s is not an extended frame from source address 0x3A" % (where, dbc_decode.format_id(frame)))
    try:
        msg, results = dbc_decode.decode_frame(db, frame)
    except dbc_decode.Undecodable as e:
        fail("%s: canmatrix cannot decode it: %s" % (where, e))
    per_message[msg.name] = per_message.get(msg.name, 0) + 1
    v = {sig.name: value for sig, raw, value, status in results}
    ok = all(status == dbc_decode.VALID for sig, raw, value, status in results)
    if msg.name == "WL_LOADS_A":
        flush()
        for i, name in enumerate(["F1_FrontLeftLoad", "F2_FrontRightLoad", "F3_RearLeftLoad", "F4_RearRightLoad"]):
            state["load%d_N" % (i + 1)] = v[name]
        state["loads_valid"] = ok
    elif msg.name == "WL_LOADS_B":
        flush()
        names = [s.name for s in msg.signals]
        state["load5_N"], state["load6_N"], state["ltr_vehicle"] = v[names[0]], v[names[1]], v[names[2]]
        state["loads_valid"] = bool(state.get("loads_valid")) and all(v[n] is not None for n in names[:3])
        state["answered_sample"] = v["AnsweredSample"]
        pending = "%.6f" % frame.timestamp
    elif msg.name == "WL_LTR":
        names = [s.name for s in msg.signals]
        for j in range(3):
            state["ltr_axle%d" % (j + 1)] = v[names[j]]
    elif msg.name == "WL_STATUS":
        for sig_name, column in zip(STATUS, STATUS_COLUMNS):
            if column:
                state[column] = -1 if v[sig_name] is None else int(v[sig_name])
flush()

with open(csv_path, newline="") as f:
    table = list(csv.DictReader(f))
if not rows:
    fail("%s: no WL_LOADS_B frames" % log_path)
if len(table) != len(rows):
    fail("%s has %d rows, the output log %d WL_LOADS_B frames" % (csv_path, len(table), len(rows)))


def same(csv_text, value):
    if value is None:
        return csv_text == ""
    if csv_text == "":
        return False
    x = float(csv_text)
    return abs(x - value) <= 1e-9 * max(1.0, abs(value))


columns = ["answered_sample"] + ["load%d_N" % i for i in range(1, 7)] + \
          ["ltr_axle1", "ltr_axle2", "ltr_axle3", "ltr_vehicle"] + [c for c in STATUS_COLUMNS if c]
mismatches = []
compared = valid = 0
for n, (want, got) in enumerate(zip(table, rows), 2):
    if want["log_time"] != got["log_time"]:
        mismatches.append("%s:%d log_time %s, WL_LOADS_B stamped %s" % (csv_path, n, want["log_time"], got["log_time"]))
    if want["loads_valid"] != ("1" if got["loads_valid"] else "0"):
        mismatches.append("%s:%d loads_valid %s, canmatrix %s" % (csv_path, n, want["loads_valid"], got["loads_valid"]))
    for c in columns:
        compared += 1
        value = got.get(c)
        if value is not None:
            valid += 1
        if not same(want[c], value):
            mismatches.append("%s:%d %s: CSV %r, canmatrix %r" % (csv_path, n, c, want[c], value))
if mismatches:
    for text in mismatches[:30]:
        print("MISMATCH " + text, file=sys.stderr)
    fail("%d differences between canmatrix's decode of %s and %s" % (len(mismatches), log_path, csv_path))
for m in ("WL_LOADS_A", "WL_LOADS_B", "WL_LTR", "WL_LOAD_SIGMA", "VW", "CVW", "WL_STATUS", "WL_STATUS_B"):
    if not per_message.get(m):
        fail("no %s frame in %s" % (m, log_path))
# The diagnostics go out on request only on a truck's bus (bus profiles, issue 16): none here.
for m in ("WL_RATES_A", "WL_RATES_B", "WL_STATE_A", "WL_STATE_B"):
    if per_message.get(m):
        fail("%d %s frames in %s: the diagnostics are sent on request only" % (per_message[m], m, log_path))
if valid < compared // 2:
    fail("only %d of %d values are valid: the comparison says little" % (valid, compared))
print("%d frames decoded by canmatrix; %d CSV rows x %d columns agree (%d valid values, the rest not available)"
      % (frames, len(rows), len(columns) + 2, valid))
