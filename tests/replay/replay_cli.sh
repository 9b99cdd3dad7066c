#!/usr/bin/env bash
# Bench replay (docs/replay.md): wheelload-sim --record and wheelload-replay as a test-bench
# engineer runs them. One ctest test per CASE.
# Usage: replay_cli.sh CASE SIM REPLAY SOURCE_DIR OUT_DIR
#   record          fixture: a 3 s default-scenario recording in OUT_DIR/rec (others read it)
#   determinism     the same log gives byte-identical output logs and CSVs; so does re-recording
#   reproduces-sim  replaying a recording with its scenario reproduces wheelload-sim's summary.json
#   reference       the committed reference input replays to the committed reference output
#   truck-frames    the truck sensor set's frames carry the estimate; SSI mixed in is known but
#                   unused (estimate unchanged); the legacy traffic alone gives no loads; DBC decodes
#   messy           comments, blanks, CRLF, FD / remote / error frames, other traffic, a malformed
#                   line, out-of-order and repeated timestamps, a truncated last line
#   strict          --strict stops at the first malformed line: exit status 3, no output
#   gap             300 ms without sensor frames: timer steps, timeouts, observer restart
#   clock-step      the logger's clock set back an hour mid-log: the replay goes on unchanged
#   realtime        --realtime takes the log's time and gives the same output
#   interface       --interface keeps one interface of a two-interface log
#   dbc             output and recorded logs decoded against wheelload.dbc (canmatrix, dbc_decode.py)
#   errors          the messages of a missing input, a bad truth file, a log without samples, ...
#   overwrite       an output that is an input or another output is refused, nothing is touched
#   pipe            a log on standard input (--in -, /dev/stdin) replays exactly as the file
#   keeps-outputs   a failed replay (no sample, garbage, no matching interface) changes no output
#   numbers         NaN, hex and out-of-range numbers are refused, naming the option
#   warnings        a truth file or --rate-hz that does not fit the log is warned about
#   long-line       a huge malformed line is quoted cut and escaped, not echoed whole
#   version         --version and --help, with the exit-status scheme
set -uo pipefail
case_name="$1"; sim="$2"; replay="$3"; src="$4"; out="$5"
py=/usr/bin/python3   # Debian's interpreter, which has python3-canmatrix (not the python3 first on PATH)
dbc="$src/firmware/protocol/wheelload.dbc"
decode="$src/tests/protocol/dbc_decode.py"
data="$src/tests/replay/data"
rec="$out/rec"
work="$out/$case_name"
fail() { echo "FAIL: $*" >&2; exit 1; }
[ "$case_name" = record ] || { rm -rf "$work"; mkdir -p "$work"; }
need_rec() { [ -s "$rec/bus.log" ] && [ -s "$rec/truth.csv" ] || fail "no recording in $rec (the replay_record test makes it)"; }
# A JSON value from a stats file: json_get FILE KEY [SUBKEY]
json_get() { $py -c 'import json, sys
d = json.load(open(sys.argv[1]))
for k in sys.argv[2:]: d = d[k]
print(d)' "$@"; }
expect_stat() {  # expect_stat FILE VALUE KEY [SUBKEY]
  local f="$1" want="$2"; shift 2
  local got; got=$(json_get "$f" "$@") || fail "no $* in $f"
  [ "$got" = "$want" ] || fail "$* = $got, expected $want ($f)"
}

# Frames in the 3 s default recording the cases share (see the record case).
recorded_frames=2139
# The recording without the truck sensor set's frames (ARI, ACCS, SSI, ride height A-C, the
# semitrailer IMU): the legacy traffic the older cases count lines of.
legacy_traffic() { grep -vE ' (0CF02AE2|0CF02DE2|0CF013E2|0CFF152F|0CFF162F|0CFF172F|0CFF18E3)#' "$rec/bus.log"; }

case "$case_name" in
record)
  rm -rf "$rec" "$out/rec-sim"; mkdir -p "$out"
  "$sim" --scenario default --duration 3 --out "$out/rec-sim" --record "$rec" > "$out/record.txt" || fail "wheelload-sim --record failed"
  grep -q "recorded .* sensor frames" "$out/record.txt" || fail "no recording message: $(cat "$out/record.txt")"
  for f in bus.log truth.csv scenario.json; do [ -s "$rec/$f" ] || fail "missing $rec/$f"; done
  ls -a "$rec" | grep -qE '\.partial$|\.tmp$' && fail "a temporary file was left behind"
  # The default bus profile (j1939-500k) over 3 s: CCVS every 100 ms (31), VDC2, the road
  # preview, ARI and the three ride-height frames every 10 ms (6 x 301), ACCS and the semitrailer
  # IMU every 20 ms (2 x 151); no SSI (not read), no legacy suspension frames.
  lines=$(wc -l < "$rec/bus.log")
  [ "$lines" -eq $recorded_frames ] || fail "bus.log has $lines lines, expected $recorded_frames"
  head -1 "$rec/bus.log" | grep -qx '(1700000000.000000) vcan0 18FEF100#[0-9A-F]\{16\}' || fail "first line: $(head -1 "$rec/bus.log")"
  tail -1 "$rec/bus.log" | grep -q '^(1700000003.000000) vcan0 0CFF1230#' || fail "last line: $(tail -1 "$rec/bus.log")"
  grep -v '^(17000000[0-9][0-9]\.[0-9]\{6\}) vcan0 [0-9A-F]\{8\}#[0-9A-F]\{16\}$' "$rec/bus.log" | head -3 | grep . && fail "lines not in candump -l format"
  rows=$(($(wc -l < "$rec/truth.csv") - 1))
  [ "$rows" -eq 151 ] || fail "truth.csv has $rows rows, expected 151 (the rows with a fresh estimate: the loads every 20 ms)"
  head -1 "$rec/truth.csv" | grep -q '^t_s,true_load1_N,.*,true_ltr,true_q1_m,.*,direct_load6_N$' || fail "truth.csv header: $(head -1 "$rec/truth.csv")"
  # Firmware estimators only: the observer alone sends no frames.
  "$sim" --scenario default --duration 1 --estimator observer --out "$work-x" --record "$work-x" 2> "$out/record.err" \
    && fail "--record with --estimator observer accepted"
  grep -q -- "--record" "$out/record.err" || fail "message does not name --record: $(cat "$out/record.err")"
  rm -rf "$work-x"
  ;;

determinism)
  need_rec
  for k in 1 2; do
    "$replay" --in "$rec/bus.log" --out "$work/out$k.log" --csv "$work/out$k.csv" --quiet || fail "replay $k failed"
  done
  cmp "$work/out1.log" "$work/out2.log" || fail "two replays of the same log differ"
  cmp "$work/out1.csv" "$work/out2.csv" || fail "two replays of the same log give different CSVs"
  # (3 s of the default profile's outputs: the loads and LTR every 20 ms, bands, status, weights)
  [ "$(grep -c '^(' "$work/out1.log")" -gt 500 ] || fail "only $(grep -c '^(' "$work/out1.log") frames out"
  grep -v '^(17000000[0-9][0-9]\.[0-9]\{6\}) vcan0 [0-9A-F]\{5\}[0-9A-F]3A#[0-9A-F]\{16\}$' "$work/out1.log" | head -3 | grep . \
    && fail "output lines not in candump -l format or not from source 0x3A"
  # The recording is deterministic too: record again, compare.
  "$sim" --scenario default --duration 3 --out "$work/sim" --record "$work/rec" --quiet || fail "second recording failed"
  cmp "$rec/bus.log" "$work/rec/bus.log" || fail "two recordings of the same scenario differ"
  cmp "$rec/truth.csv" "$work/rec/truth.csv" || fail "two recordings give different truth.csv"
  echo "byte-identical: 2 replays ($(grep -c '^(' "$work/out1.log") frames, $(md5sum < "$work/out1.log" | cut -c1-12)), 2 recordings"
  ;;

reproduces-sim)
  need_rec
  "$replay" --in "$rec/bus.log" --out "$work/out.log" --scenario "$rec/scenario.json" --truth "$rec/truth.csv" \
      --summary "$work/summary.json" > "$work/stdout" || fail "replay failed"
  grep -q "scored 151 outputs against 151 truth rows (0 without a truth row)" "$work/stdout" || fail "scoring: $(cat "$work/stdout")"
  $py - "$out/rec-sim/summary.json" "$work/summary.json" <<'PY' || exit 1
import json, sys
sim, rep = (json.load(open(p)) for p in sys.argv[1:3])
assert rep["estimator"] == "ecu-float-replay", rep["estimator"]
# The replay steps the ECU sensor-synchronously (one step per 100 Hz road sample, its ten
# predictions inside), the simulator on its 1 ms timer: the same frames, the same estimator, the
# corrections at the same instants, but the timer loop sends each answer at its tick and the
# synchronous one at the road sample's. Counts and times agree exactly; the error statistics
# within 8 % of their value (measured on the default 3 s: 2.5 % on the wheel loads, 11 % on the
# LTR's RMS, hence 0.004 absolute; single-sample maxima not compared). A feed that is wrong
# shows as a factor, not a few percent (a 10 ms stale state was 2x).
exact = ("scored_samples", "first_estimate_s", "static_load_N", "wheel_names", "axle_names", "duration_s")
def close(a, b, rel=0.08, ab=0.004):
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(close(x, y, rel, ab) for x, y in zip(a, b))
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return abs(a - b) <= max(rel * max(abs(a), abs(b)), ab)
    return a == b
skip = ("estimator", "wall_time_s", "observer_steps", "chattering_rms", "ltr_max_abs_error", "wheel_load_max_abs_error_N", "settling_time_s", "stays_in_band_after_s",
        "state_rms_error", "rate_rms_error", "load_sigma_coverage", "load_sigma_coverage_min")
bad = [k for k in sim if k not in skip and not (sim[k] == rep.get(k) if k in exact else close(sim[k], rep.get(k)))]
# the bands' coverage: within 5 points; the steps: one per road sample against one per tick
bad += [k for k in ("load_sigma_coverage", "load_sigma_coverage_min") if not close(sim[k], rep.get(k), 0.0, 0.05)]
if rep.get("observer_steps") * 10 != sim["observer_steps"]:
    bad.append("observer_steps")
extra = [k for k in rep if k not in sim]
for k in bad:
    print("  %s: wheelload-sim %r, wheelload-replay %r" % (k, sim[k], rep.get(k)))
if bad or extra:
    sys.exit("FAIL: the replay's summary differs from wheelload-sim's in %s%s (both score with "
             "harness::Scorer: look at what wheelload-replay feeds it)" % (bad, "; extra keys %s" % extra if extra else ""))
print("summary.json: counts as wheelload-sim's, errors within 8 %% (wheel loads %s against %s)" % (
    ["%.2f" % x for x in rep["wheel_load_rms_error_pct"]], ["%.2f" % x for x in sim["wheel_load_rms_error_pct"]]))
PY
  ;;

reference)
  # The change indication: the firmware's answers to a fixed 2 s log, compared byte for byte.
  "$replay" --in "$data/reference_input.log" --out "$work/reference_output.log" --csv "$work/reference_output.csv" \
      --quiet || fail "replay of the reference input failed"
  if ! cmp -s "$data/reference_output.log" "$work/reference_output.log" || ! cmp -s "$data/reference_output.csv" "$work/reference_output.csv"; then
    echo "The firmware's answers to tests/replay/data/reference_input.log changed. Decoded (CSV) difference:" >&2
    diff "$data/reference_output.csv" "$work/reference_output.csv" | head -30 >&2
    echo "($(diff "$data/reference_output.log" "$work/reference_output.log" | grep -c '^>') output frames differ)" >&2
    echo "If the change in the estimator's behaviour is intended, review it and regenerate the reference:" >&2
    echo "    scripts/update-replay-reference.sh <build-dir>      # then commit tests/replay/data/reference_output.*" >&2
    fail "reference output differs"
  fi
  echo "reference output identical ($(grep -c '^(' "$work/reference_output.log") frames)"
  ;;

messy)
  need_rec
  # A clean 0.7 s log and the same with everything a real log holds mixed in. Junk carries the
  # timestamps of its neighbours (one DM1 is stamped 5 ms early: out of order).
  # (the whole 3 s recording: its loads are valid from 1.12 s)
  cp "$rec/bus.log" "$work/clean.log"
  {
    printf '# bench log written by a logger, with a header comment\n'
    printf '\n'
    sed -n 1,20p "$work/clean.log"
    ts=$(sed -n 20p "$work/clean.log" | cut -d' ' -f1)
    printf '%s vcan0 123#DEADBEEF\r\n' "$ts"                              # 11-bit frame, CRLF: other traffic
    printf '%s vcan0 18FECA00#0000000000000000 R\n' "$ts"                # DM1 (an R direction marker): other traffic
    printf '   ; a comment of another style\n'
    printf '  \t \n'                                                       # blanks only: a blank line
    sed -n 21,40p "$work/clean.log" | sed 's/$/\r/'                       # 20 lines with CRLF
    ts=$(sed -n 40p "$work/clean.log" | cut -d' ' -f1)
    printf '%s vcan0 123##1010203040506070809101112\n' "$ts"            # CAN FD, 12 bytes, other traffic: ignored
    printf '%s vcan0 0CFF102F#R\n' "$ts"                                 # remote: skipped
    printf '%s vcan0 20000080#0000000000000000\n' "$ts"                   # error frame: skipped
    printf '%s vcan0 0CFF203A#0000000000000000\n' "$ts"                   # our own output, looped back: ignored
    printf '%s vcan0 0CFF2055#0000000000000000\n' "$ts"                   # another node claims our PGN: rejected (source)
    printf '%s vcan0 0CFF102F#01020G\n' "$ts"                             # malformed: line 52
    sed -n 41,45p "$work/clean.log"
    ts=$(sed -n 45p "$work/clean.log" | cut -c2-18)
    awk -v t="$ts" 'BEGIN { printf "(%.6f) vcan0 18FECA00#0000000000000000\n", t - 0.005 }'  # 5 ms back in time: out of order
    sed -n '46,$p' "$work/clean.log"
    printf '(1700000003.000000) vcan0 0CFF1230#A979'                      # cut off mid-write: the last line
  } > "$work/messy.log"
  sed -n 52p "$work/messy.log" | grep -q '#01020G' || fail "test set-up: the malformed line is not line 52"
  "$replay" --in "$work/clean.log" --out "$work/clean.out.log" --quiet || fail "replay of the clean log failed"
  "$replay" --in "$work/messy.log" --out "$work/messy.out.log" --stats-json "$work/stats.json" \
      > "$work/stdout" 2> "$work/stderr"
  rc=$?
  [ $rc -eq 0 ] || fail "exit status $rc on the messy log: $(cat "$work/stderr")"
  grep -qF "messy.log:52: bad data '01020G': not a hex digit (line skipped)" "$work/stderr" || fail "stderr: $(cat "$work/stderr")"
  last_line=$(( $(wc -l < "$work/messy.log") + 1 ))
  grep -qF "messy.log:$last_line: truncated last line" "$work/stderr" || fail "no truncated-line message: $(cat "$work/stderr")"
  s="$work/stats.json"
  expect_stat "$s" 2 comments
  expect_stat "$s" 2 blank_lines
  expect_stat "$s" 2 malformed
  expect_stat "$s" 1 fd_frames
  expect_stat "$s" 1 remote_skipped
  expect_stat "$s" 1 error_frames_skipped
  expect_stat "$s" 1 out_of_order
  expect_stat "$s" 0.005 max_backwards_s
  expect_stat "$s" 5 ecu frames_ignored     # 11-bit, the 11-bit FD frame, 2 x DM1, our own looped-back output
  expect_stat "$s" 1 ecu rejected_source
  expect_stat "$s" 1 ecu rejected_total
  expect_stat "$s" $(( $(grep -c . "$work/clean.log") + 6 )) frames_to_firmware  # + 6 junk frames the firmware sees (FD included)
  expect_stat "$s" 0 ecu missed_periods
  grep -q "malformed 2" "$work/stdout" || fail "no malformed count printed: $(cat "$work/stdout")"
  grep -q "CAN FD frames replayed: 1" "$work/stdout" || fail "no FD count printed: $(cat "$work/stdout")"
  grep -q "skipped: remote 1, error frames 1" "$work/stdout" || fail "no skip counts printed: $(cat "$work/stdout")"
  # None of it changes the estimate: the load and LTR frames are those of the clean log.
  grep -E '0CFF2[0-2]3A#' "$work/clean.out.log" > "$work/clean.loads"
  grep -E '0CFF2[0-2]3A#' "$work/messy.out.log" > "$work/messy.loads"
  valued=$(grep -c '0CFF203A#' "$work/clean.loads"); valued=$(( valued - $(grep -c '0CFF203A#FFFF' "$work/clean.loads") ))
  [ "$valued" -ge 50 ] || fail "only $valued load frames with values"
  cmp "$work/clean.loads" "$work/messy.loads" || fail "the messy log changed the load frames"
  # The status frames count the one rejected frame.
  grep -q '18FF2F3A#....0100' "$work/messy.out.log" || fail "no status frame reports 1 rejected frame"
  echo "messy log: counts and messages as expected, load frames identical to the clean log's"
  ;;

truck-frames)
  need_rec
  # The recording (the truck sensor set at the default profile's rates: the default estimator's
  # inputs) and the same with SSI frames added after every WL_ROAD_PREVIEW, stamped like it
  # (-0.5 / 1 deg: the slope sensor, known to the table but not read: the estimator takes its
  # attitude from the rates). And the legacy traffic alone (no ride heights, no IMU).
  awk '{ print } / 0CFF1230#/ { print $1, $2, "0CF013E2#FA7D0C7BFFFFFFFF" }' "$rec/bus.log" > "$work/ssi.log"
  added=$(( $(grep -c . "$work/ssi.log") - $(grep -c . "$rec/bus.log") ))
  [ "$added" -ge 250 ] || fail "test set-up: only $added SSI frames added"
  legacy_traffic > "$work/legacy.log"
  for n in full ssi legacy; do
    in="$rec/bus.log"; [ $n = full ] || in="$work/$n.log"
    "$replay" --in "$in" --out "$work/$n.out.log" --stats-json "$work/$n.json" --quiet 2> "$work/$n.err" ||
      fail "replay of the $n log failed: $(cat "$work/$n.err")"
    grep -E '0CFF2[0-2]3A#' "$work/$n.out.log" > "$work/$n.loads"
  done
  s="$work/ssi.json"
  expect_stat "$s" 0 ecu rejected_total
  ignored=$(( $(json_get "$s" ecu frames_ignored) - $(json_get "$work/full.json" ecu frames_ignored) ))
  [ "$ignored" -eq "$added" ] || fail "$ignored more frames ignored, expected the $added SSI frames"
  expect_stat "$s" $(( $(json_get "$work/full.json" frames_to_firmware) + added )) frames_to_firmware
  # The truck frames carry the estimate: the full log's loads have values (a WL_LOADS_A whose
  # first load is not 0xFFFF), the SSI frames change none of them.
  valued=$(grep -c '0CFF203A#' "$work/full.loads"); valued=$(( valued - $(grep -c '0CFF203A#FFFF' "$work/full.loads") ))
  [ "$valued" -ge 50 ] || fail "only $valued load frames with values from the full log"
  cmp "$work/full.loads" "$work/ssi.loads" || fail "the SSI frames changed the load frames"
  # Without them (the legacy traffic alone) the ECU sends its loads as not available.
  [ "$(grep -c . "$work/legacy.loads")" -gt 50 ] || fail "too few load frames from the legacy traffic"
  grep '0CFF203A#' "$work/legacy.loads" | grep -qv '#FFFFFFFFFFFFFFFF' && fail "loads sent without the truck sensor set"
  # And canmatrix, with the committed DBC, decodes every frame of the log, the truck frames too.
  $py "$decode" --dbc "$dbc" --log "$work/ssi.log" --strict --summary > "$work/decode.txt" 2>&1 ||
    fail "the DBC does not decode the log: $(cat "$work/decode.txt")"
  grep -q "SSI: $added frames" "$work/decode.txt" || fail "SSI frames not decoded: $(cat "$work/decode.txt")"
  grep -q "ARI: 301 frames" "$work/decode.txt" || fail "ARI frames not decoded: $(cat "$work/decode.txt")"
  grep -q "WL_SEMITRAILER_IMU: 151 frames" "$work/decode.txt" || fail "no semitrailer IMU frames decoded: $(cat "$work/decode.txt")"
  echo "truck frames: $valued load frames with values, $added SSI frames known but unused (none rejected, loads unchanged), legacy traffic alone: loads not available; all decoded by the DBC"
  ;;
strict)
  need_rec
  { head -n 100 "$rec/bus.log"; echo '(1700000000.040000) vcan0 0CFF102F#0102030'; sed -n '101,200p' "$rec/bus.log"; } > "$work/bad.log"
  "$replay" --in "$work/bad.log" --out "$work/out.log" --strict > "$work/stdout" 2> "$work/stderr"
  rc=$?
  [ $rc -eq 3 ] || fail "--strict exit status $rc, expected 3 (bad input data)"
  grep -qF "bad.log:101: bad data" "$work/stderr" || fail "stderr lacks the line: $(cat "$work/stderr")"
  grep -qF -- "--strict: stopped at line 101" "$work/stderr" || fail "stderr: $(cat "$work/stderr")"
  [ -e "$work/out.log" ] && fail "--strict left an output log"
  ls "$work" | grep -q partial && fail "--strict left a partial file"
  # Without --strict the same log replays, the line skipped.
  "$replay" --in "$work/bad.log" --out "$work/out.log" --quiet 2> "$work/stderr" || fail "non-strict replay failed"
  grep -qF "bad.log:101: bad data '0102030': odd number of hex digits (line skipped)" "$work/stderr" || fail "stderr: $(cat "$work/stderr")"
  ;;

gap)
  need_rec
  # The sensors fall silent from 1.25 s to 1.45 s (every frame of that time removed; the loads
  # are valid from 1.12 s, after the payload's learning).
  awk '{ t = substr($1, 2, 17) + 0; if (t >= 1700000001.25 && t < 1700000001.45) next; print }' "$rec/bus.log" > "$work/gap.log"
  "$replay" --in "$work/gap.log" --out "$work/out.log" --csv "$work/out.csv" --stats-json "$work/stats.json" --quiet \
      || fail "replay failed"
  s="$work/stats.json"
  expect_stat "$s" 1 gaps
  # (the last sample before it at 1.24 s, the first after at 1.45 s: 209 ticks between them)
  expect_stat "$s" 209 gap_timer_steps
  expect_stat "$s" 0.21 longest_gap_s
  expect_stat "$s" 2 ecu observer_restarts   # the start, and after the gap
  expect_stat "$s" 0 ecu missed_periods
  $py - "$work/out.csv" <<'PY' || exit 1
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
by_t = {round(float(r["t_s"]), 3): r for r in rows}
# (the SampleCounter counts the 100 Hz road frames: 1.24 s is sample 124)
assert by_t[1.24]["loads_valid"] == "1" and by_t[1.24]["answered_sample"] == "124", by_t[1.24]
# In the gap: timer steps answer no sample (the loads every 20 ms from 1.276 s: 9); the loads go "not
# available" once the ride-height timeout has passed; the status frame says the inputs are stale.
gap = [r for r in rows if 1.25 <= float(r["t_s"]) < 1.45]
assert len(gap) == 9 and all(r["answered_sample"] == "" for r in gap), (len(gap), gap[:2])
assert all(r["loads_valid"] == "0" and r["load1_N"] == "" for r in gap if float(r["t_s"]) >= 1.3), gap
assert any(r["deflection_fresh"] == "0" and r["road_fresh"] == "0" for r in gap), "no status frame shows the silence"
# After it, the road under every real axle must be known again (0.49 s at 80 km/h) and the
# integrity monitor satisfied before loads return (measured: the restart at 2.0 s, valid 0.64 s
# later, where the 1 kHz feed took 0.25 s).
after = [r for r in rows if float(r["t_s"]) >= 1.45]
first_valid = min(float(r["t_s"]) for r in after if r["loads_valid"] == "1")
assert 1.9 <= first_valid <= 2.8, first_valid
assert rows[-1]["loads_valid"] == "1" and rows[-1]["deflection_fresh"] == "1"
print("gap: %d outputs without a sample, loads n/a, back at %.2f s" % (len(gap), first_valid))
PY
  ;;

clock-step)
  need_rec
  # From 1.5 s on, every stamp is an hour earlier (an NTP step on the logging PC).
  awk '{ t = substr($1, 2, 17) + 0; if (t >= 1700000001.5) { $1 = sprintf("(%.6f)", t - 3600) } print }' "$rec/bus.log" > "$work/step.log"
  grep -q '^(1699996401.500000) vcan0 ' "$work/step.log" || fail "test set-up: no stepped stamps"
  "$replay" --in "$rec/bus.log" --out "$work/clean.out.log" --quiet || fail "replay failed"
  "$replay" --in "$work/step.log" --out "$work/step.out.log" --stats-json "$work/stats.json" > "$work/stdout" || fail "replay failed"
  s="$work/stats.json"
  expect_stat "$s" 1 clock_steps_back
  expect_stat "$s" 3599.99 largest_clock_step_s   # the frames 10 ms apart: 1.49 s, then 1.5 s - 1 h
  expect_stat "$s" 0 out_of_order
  expect_stat "$s" 0 gaps
  expect_stat "$s" 1 ecu observer_restarts
  expect_stat "$s" 0 ecu missed_periods
  grep -q "1 clock steps back (largest 3599.990000 s)" "$work/stdout" || fail "stdout: $(cat "$work/stdout")"
  # The same answers; after the step they carry the log's (stepped) clock, as the input does.
  cmp <(cut -d' ' -f2- "$work/clean.out.log") <(cut -d' ' -f2- "$work/step.out.log") || fail "the clock step changed the answers"
  grep -q '^(1699996401.500000) vcan0 0CFF203A#' "$work/step.out.log" || fail "answers after the step are not on the log's clock"
  ;;

realtime)
  need_rec
  awk '{ if (substr($1, 2, 17) + 0 < 1700000000.5) print }' "$rec/bus.log" > "$work/short.log"
  "$replay" --in "$work/short.log" --out "$work/fast.log" --quiet || fail "replay failed"
  start=$(date +%s%N)
  "$replay" --in "$work/short.log" --out "$work/paced.log" --realtime > "$work/stdout" || fail "--realtime replay failed"
  ms=$(( ($(date +%s%N) - start) / 1000000 ))
  [ "$ms" -ge 490 ] || fail "--realtime took $ms ms for a 0.499 s log"
  [ "$ms" -le 5000 ] || fail "--realtime took $ms ms for a 0.499 s log"
  grep -q "x real time (--realtime)" "$work/stdout" || fail "stdout: $(cat "$work/stdout")"
  cmp "$work/fast.log" "$work/paced.log" || fail "--realtime changed the output"
  echo "--realtime: $ms ms for 0.499 s of log, same output"
  ;;

interface)
  need_rec
  # Every frame also logged on can1 (a logger on two buses): --interface vcan0 keeps one copy.
  head -n 1000 "$rec/bus.log" > "$work/one.log"
  sed 'p; s/ vcan0 / can1 /' "$work/one.log" > "$work/two.log"
  "$replay" --in "$work/one.log" --out "$work/one.out.log" --quiet || fail "replay failed"
  "$replay" --in "$work/two.log" --out "$work/two.out.log" --interface vcan0 --stats-json "$work/stats.json" --quiet \
      || fail "replay with --interface failed"
  expect_stat "$work/stats.json" 1000 other_interface_skipped
  cmp "$work/one.out.log" "$work/two.out.log" || fail "--interface vcan0 output differs from the one-interface log's"
  # --out-interface names the output's interface.
  "$replay" --in "$work/one.log" --out "$work/can0.log" --out-interface can0 --quiet || fail "--out-interface failed"
  [ "$(sed 's/ can0 / vcan0 /' "$work/can0.log" | md5sum)" = "$(md5sum < "$work/one.out.log")" ] || fail "--out-interface"
  ;;

dbc)
  need_rec
  "$replay" --in "$rec/bus.log" --out "$work/out.log" --quiet || fail "replay failed"
  # dbc_decode.py (canmatrix) reads the output; every frame decodes.
  $py "$decode" --dbc "$dbc" --log "$work/out.log" --summary --strict > "$work/out.txt" \
      || fail "the output log does not decode: $(tail -3 "$work/out.txt")"
  n=$(grep -c '^(' "$work/out.log")
  grep -q "^$n frames, $n decoded, 0 not decoded" "$work/out.txt" || fail "decode summary: $(head -1 "$work/out.txt")"
  for m in WL_LOADS_A WL_LOADS_B WL_LTR WL_LOAD_SIGMA VW CVW WL_STATUS WL_STATUS_B; do
    grep -q "^$m: .* source addresses 0x3A" "$work/out.txt" || fail "no $m from 0x3A in the decoded output"
  done
  # (the diagnostics WL_RATES_* / WL_STATE_* are sent on request only)
  grep -q "^WL_RATES_A: " "$work/out.txt" && fail "WL_RATES_A sent unrequested"
  grep -A6 '^WL_LOADS_B' "$work/out.txt" | grep -q 'AnsweredSample .*valid [1-9]' || fail "no AnsweredSample decoded"
  # The recording decodes too: every sensor frame is a frame of the DBC.
  $py "$decode" --dbc "$dbc" --log "$rec/bus.log" --summary --strict > "$work/rec.txt" \
      || fail "the recorded log does not decode: $(tail -3 "$work/rec.txt")"
  grep -q "^$recorded_frames frames, $recorded_frames decoded" "$work/rec.txt" || fail "recorded log: $(head -1 "$work/rec.txt")"
  echo "output ($n frames) and recording ($recorded_frames frames) decoded with canmatrix against wheelload.dbc"
  ;;

errors)
  need_rec
  "$replay" --in "$work/missing.log" --out "$work/o.log" 2> "$work/stderr" && fail "missing input accepted"
  grep -q "missing.log" "$work/stderr" || fail "message does not name the input: $(cat "$work/stderr")"
  "$replay" --in "$rec/bus.log" --out "$work/o.log" --summary "$work/s.json" 2> "$work/stderr" && fail "--summary without --truth accepted"
  grep -q -- "--truth" "$work/stderr" || fail "message does not name --truth: $(cat "$work/stderr")"
  printf 'time,load\n0,1\n' > "$work/bad-truth.csv"
  "$replay" --in "$rec/bus.log" --out "$work/o.log" --truth "$work/bad-truth.csv" 2> "$work/stderr"
  [ $? -eq 3 ] || fail "bad truth file: wrong exit status"
  grep -q "bad-truth.csv:1: not a truth.csv header" "$work/stderr" || fail "bad truth message: $(cat "$work/stderr")"
  grep -q "expected the 33 columns t_s,true_load1_N,.*direct_load6_N" "$work/stderr" || fail "the truth message does not list the columns: $(cat "$work/stderr")"
  printf '(1700000000.000000) vcan0 123#00\n(1700000000.001000) vcan0 18FECA00#0000000000000000\n' > "$work/other.log"
  "$replay" --in "$work/other.log" --out "$work/o.log" --quiet 2> "$work/stderr"
  [ $? -eq 3 ] || fail "a log without samples: exit status not 3"
  grep -q "no complete sensor sample" "$work/stderr" || fail "no-sample message: $(cat "$work/stderr")"
  "$replay" --in "$rec/bus.log" --out "$work/no/such/dir/o.log" 2> "$work/stderr"
  [ $? -eq 4 ] || fail "unwritable output: exit status not 4 (I/O)"
  grep -q "cannot create" "$work/stderr" || fail "unwritable output message: $(cat "$work/stderr")"
  "$replay" --in "$work" --out "$work/o.log" 2> "$work/stderr"
  [ $? -eq 4 ] || fail "a folder as --in: exit status not 4"
  grep -q -- "--in $work: is a folder" "$work/stderr" || fail "folder input message: $(cat "$work/stderr")"
  # A configuration the firmware cannot run: a 50 Hz observer with its 15 Hz bandwidth (the
  # explicit observer would be unstable); refused before anything is written
  rm -f "$work/o.log"
  "$replay" --in "$rec/bus.log" --out "$work/o.log" --rate-hz 50 2> "$work/stderr" && fail "an unstable observer rate accepted"
  grep -q "firmware cannot run with these options: bandwidth_hz" "$work/stderr" || fail "bad config message: $(cat "$work/stderr")"
  [ ! -e "$work/o.log" ] || fail "an output was written for a refused configuration"
  ;;

overwrite)
  need_rec
  cp "$rec/bus.log" "$work/a.log"; cp "$rec/truth.csv" "$work/t.csv"
  ln "$work/a.log" "$work/hard.log"; ln -s a.log "$work/soft.log"
  cp "$work/a.log" "$work/a.orig"; cp "$work/t.csv" "$work/t.orig"
  # GIVEN an output path that is the input under any spelling WHEN replaying THEN refused (usage, 2)
  for o in "$work/a.log" "$work/hard.log" "$work/soft.log" "$work/./a.log"; do
    "$replay" --in "$work/a.log" --out "$o" --quiet 2> "$work/stderr"
    [ $? -eq 2 ] || fail "--out $o (the input): exit status not 2"
    grep -q "is the same file as --in" "$work/stderr" || fail "message: $(cat "$work/stderr")"
  done
  "$replay" --in "$work/a.log" --out "$work/o.log" --truth "$work/t.csv" --summary "$work/t.csv" --quiet 2> "$work/stderr"
  [ $? -eq 2 ] || fail "--summary over --truth accepted"
  grep -q -- "--summary .* is the same file as --truth" "$work/stderr" || fail "message: $(cat "$work/stderr")"
  "$replay" --in "$work/a.log" --out "$work/x.log" --csv "$work/x.log" --quiet 2> "$work/stderr"
  [ $? -eq 2 ] || fail "--out and --csv on one file accepted"
  grep -q -- "--out .* and --csv .* are the same file" "$work/stderr" || fail "message: $(cat "$work/stderr")"
  "$replay" --in "$work/a.log" --out "$work/y.log" --stats-json "$work/hard.log" --quiet 2> "$work/stderr"
  [ $? -eq 2 ] || fail "--stats-json over an input accepted"
  "$replay" --in - --out "$work/a.log" --quiet < "$work/a.log" 2> "$work/stderr"
  [ $? -eq 2 ] || fail "--out over the file redirected to standard input accepted"
  cmp -s "$work/a.log" "$work/a.orig" || fail "the input log was changed"
  cmp -s "$work/t.csv" "$work/t.orig" || fail "the truth file was changed"
  for f in x.log y.log o.log; do [ -e "$work/$f" ] && fail "$f was created"; done
  ls "$work" | grep -q partial && fail "a partial file was left"
  echo "outputs over inputs and over each other refused; inputs unchanged"
  ;;

pipe)
  need_rec
  "$replay" --in "$rec/bus.log" --out "$work/file.log" --csv "$work/file.csv" --stats-json "$work/file.json" --quiet || fail "file replay failed"
  # GIVEN the log through a pipe WHEN replayed from - and from /dev/stdin THEN the same answers
  cat "$rec/bus.log" | "$replay" --in - --out "$work/dash.log" --csv "$work/dash.csv" --stats-json "$work/dash.json" --quiet \
    || fail "--in - failed"
  cat "$rec/bus.log" | "$replay" --in /dev/stdin --out "$work/dev.log" --stats-json "$work/dev.json" --quiet \
    || fail "--in /dev/stdin failed"
  for v in dash dev; do
    cmp -s "$work/file.log" "$work/$v.log" || fail "$v: the answers differ from the file replay's"
    expect_stat "$work/$v.json" $recorded_frames frames
  done
  cmp -s "$work/file.csv" "$work/dash.csv" || fail "the CSV differs"
  grep -q '^(1700000000.[0-9]*) vcan0 ' "$work/dash.log" || fail "the piped replay lost the interface name"
  echo "a piped log replays as the file: $recorded_frames frames, identical answers"
  ;;

keeps-outputs)
  need_rec
  # GIVEN earlier results in place WHEN a replay fails THEN every one is left as it was, none is created
  printf 'old answers\n' > "$work/o.log"; printf 'old csv\n' > "$work/o.csv"; printf '{"old": 1}\n' > "$work/o.json"
  cp "$work/o.log" "$work/o.log.orig"; cp "$work/o.csv" "$work/o.csv.orig"; cp "$work/o.json" "$work/o.json.orig"
  : > "$work/empty.log"
  printf '# a comment\n\n# another\n' > "$work/comments.log"
  head -c 20000 /dev/urandom > "$work/garbage.log"
  n=0
  for bad in empty comments garbage iface; do
    args=(--in "$work/$bad.log")
    [ "$bad" = iface ] && args=(--in "$rec/bus.log" --interface can7)
    "$replay" "${args[@]}" --out "$work/o.log" --csv "$work/o.csv" --stats-json "$work/o.json" \
        --truth "$rec/truth.csv" --summary "$work/new-summary.json" --quiet 2> "$work/stderr"
    rc=$?
    [ $rc -eq 3 ] || fail "$bad: exit status $rc, expected 3"
    grep -q "no complete sensor sample" "$work/stderr" || fail "$bad: message: $(head -3 "$work/stderr")"
    grep -q "no output written" "$work/stderr" || fail "$bad: message does not say that nothing was written"
    for f in o.log o.csv o.json; do cmp -s "$work/$f" "$work/$f.orig" || fail "$bad: $f was changed"; done
    [ -e "$work/new-summary.json" ] && fail "$bad: a summary was created"
    ls "$work" | grep -q partial && fail "$bad: a partial file was left"
    n=$((n + 1))
  done
  echo "$n failed replays left the earlier outputs untouched"
  ;;

numbers)
  need_rec
  for bad in "--rate-hz nan" "--rate-hz 0x10" "--rate-hz 1e5" "--start-offset-mm nan" "--stuck-timeout-ms nan" \
             "--stuck-timeout-ms -1" "--metrics-start nan" "--metrics-start inf" "--rate-hz 1000x"; do
    read -r opt val <<< "$bad"
    "$replay" --in "$rec/bus.log" --out "$work/o.log" --truth "$rec/truth.csv" "$opt" "$val" 2> "$work/stderr"
    rc=$?
    [ $rc -eq 2 ] || fail "$bad: exit status $rc, expected 2"
    grep -q -- "$opt" "$work/stderr" || fail "$bad: message does not name the option: $(cat "$work/stderr")"
    [ "$(wc -l < "$work/stderr")" -eq 1 ] || fail "$bad: not a one-line error: $(cat "$work/stderr")"
    [ -e "$work/o.log" ] && fail "$bad: an output was written"
  done
  "$replay" --in "$rec/bus.log" --out "$work/o.log" --rate-hz 1000 --stuck-timeout-ms 100 --metrics-start 0.5 --quiet \
    || fail "plain numbers refused"
  echo "NaN, infinity, hex, trailing text and out-of-range values refused with one line naming the option"
  ;;

warnings)
  need_rec
  "$replay" --in "$rec/bus.log" --out "$work/o.log" --truth "$rec/truth.csv" --quiet 2> "$work/clean.err" || fail "clean replay failed"
  grep -q warning "$work/clean.err" && fail "a matching truth file was warned about: $(cat "$work/clean.err")"
  # A truth file of another (shorter) drive: its rows end at 1 s.
  awk -F, 'NR == 1 || $1 <= 1.0' "$rec/truth.csv" > "$work/short.csv"
  "$replay" --in "$rec/bus.log" --out "$work/o.log" --truth "$work/short.csv" --quiet 2> "$work/short.err" || fail "replay failed"
  grep -q "warning: only [0-9]* of [0-9]* answers have a truth row" "$work/short.err" || fail "no coverage warning: $(cat "$work/short.err")"
  grep -q "warning: .*short.csv ends at 1.000 s but the log's samples at 3.000 s" "$work/short.err" || fail "no duration warning: $(cat "$work/short.err")"
  # A log whose road samples do not come at the profile's period: every other WL_ROAD_PREVIEW
  # left out (20 ms where the default profile has 10 ms).
  awk '/ 0CFF1230#/ { if (n++ % 2) next } { print }' "$rec/bus.log" > "$work/thin.log"
  "$replay" --in "$work/thin.log" --out "$work/o.log" --quiet 2> "$work/rate.err" || fail "replay failed"
  grep -q "warning: the log's sensor samples come every 20.000 ms (50.0 Hz) but the firmware expects them every 10.000 ms" \
    "$work/rate.err" || fail "no rate warning: $(cat "$work/rate.err")"
  # --rate-hz changes the tick, not the road period: a 100 Hz log at 500 Hz is no mismatch.
  "$replay" --in "$rec/bus.log" --out "$work/o.log" --rate-hz 500 --quiet 2> "$work/rate500.err" || fail "replay failed"
  grep -q warning "$work/rate500.err" && fail "--rate-hz 500 warned: $(cat "$work/rate500.err")"
  # Nothing scored: said so, not "0.00 %".
  "$replay" --in "$rec/bus.log" --out "$work/o.log" --truth "$rec/truth.csv" --metrics-start 100 --summary "$work/s.json" \
    > "$work/late.out" 2>&1 || fail "replay failed"
  grep -q "scored nothing" "$work/late.out" || fail "nothing scored not said: $(cat "$work/late.out")"
  grep -q "0.00 0.00" "$work/late.out" && fail "zero errors printed for nothing scored"
  [ "$(json_get "$work/s.json" ltr_rms_error)" = None ] || fail "summary.json has a number for nothing scored"
  echo "mismatched truth, wrong rate and nothing scored are reported"
  ;;

long-line)
  need_rec
  { head -n 50 "$rec/bus.log"; printf '(1700000000.020000) vcan0 0CFF102F#'; head -c 1000000 /dev/zero | tr '\0' 'Z'; printf '\001\n'; sed -n '51,$p' "$rec/bus.log"; } > "$work/long.log"
  "$replay" --in "$work/long.log" --out "$work/o.log" --quiet 2> "$work/stderr" || fail "replay failed"
  longest=$(awk '{ if (length($0) > m) m = length($0) } END { print m }' "$work/stderr")
  [ "$longest" -lt 400 ] || fail "an error line of $longest bytes was printed"
  grep -q "long.log:51: .*(1000001 bytes)" "$work/stderr" || fail "the cut is not said: $(cut -c1-300 "$work/stderr")"
  echo "a 1 MB malformed line is quoted in $longest bytes"
  ;;

version)
  "$replay" --version > "$work/v.txt" || fail "--version failed"
  grep -qE '^wheelload-replay [0-9]+\.[0-9]+\.[0-9]+ \(.+\)$' "$work/v.txt" || fail "--version: $(cat "$work/v.txt")"
  "$replay" --help > "$work/h.txt" || fail "--help failed"
  grep -q "Exit status: 0 done; 1 the run failed; 2 a usage error" "$work/h.txt" || fail "--help lacks the exit codes"
  "$replay" --no-such-option 2> "$work/e.txt"
  [ $? -eq 2 ] || fail "an unknown option: exit status not 2"
  [ "$(wc -l < "$work/e.txt")" -eq 1 ] || fail "an unknown option: not one line: $(cat "$work/e.txt")"
  echo "--version: $(cat "$work/v.txt")"
  ;;

*) fail "unknown case $case_name" ;;
esac
echo "PASS: $case_name"
