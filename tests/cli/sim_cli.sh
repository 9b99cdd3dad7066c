#!/usr/bin/env bash
# Command-line behaviour of wheelload-sim: outputs, their format, and the errors a user sees.
# Usage: sim_cli.sh SIM_BINARY CASE   (one ctest test per CASE)
set -uo pipefail
sim="$1"; case_name="$2"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
py=/usr/bin/python3
fail() { echo "FAIL: $*" >&2; exit 1; }

# Runs a scenario text expecting failure; checks the exit status and that stderr holds every
# given fragment.
expect_error() {
  local text="$1"; shift
  printf '%s' "$text" > "$work/s.json"
  "$sim" --scenario "$work/s.json" --out "$work/out" > "$work/stdout" 2> "$work/stderr"
  local rc=$?
  [ $rc -eq 2 ] || fail "exit status $rc, expected 2 for: $text (stderr: $(cat "$work/stderr"))"
  local frag
  for frag in "$@"; do
    grep -qF -- "$frag" "$work/stderr" || fail "stderr lacks '$frag': $(cat "$work/stderr")"
  done
}

case "$case_name" in
  outputs)
    # GIVEN the default scenario shortened to 2 s WHEN it runs THEN the three files exist, the
    # CSV has a header and one row per output period, the summary holds the documented keys.
    "$sim" --scenario default --duration 2 --estimator observer --out "$work/out" > "$work/stdout" || fail "run failed"
    for f in timeseries.csv summary.json scenario.json; do [ -s "$work/out/$f" ] || fail "missing $f"; done
    ls -a "$work/out" | grep -q '\.tmp$' && fail "a temporary file was left behind"
    grep -q "wheel load RMS error" "$work/stdout" || fail "no human summary printed"
    $py - "$work/out" <<'PY' || exit 1
import csv, json, math, sys
d = sys.argv[1]
s = json.load(open(d + "/summary.json"))
for k in ["scenario", "duration_s", "observer_rate_hz", "wheel_load_rms_error_N", "wheel_load_rms_error_pct",
          "ltr_rms_error", "ltr_max_abs_error", "convergence_time_s", "plant"]:
    assert k in s, "summary.json lacks " + k
assert len(s["wheel_load_rms_error_N"]) == 6 and len(s["wheel_load_rms_error_pct"]) == 6
assert s["plant"] == "10dof" and s["scenario"] == "default"
assert abs(s["duration_s"] - 2.0) < 1e-9
rows = list(csv.DictReader(open(d + "/timeseries.csv")))
assert len(rows) == 401, len(rows)          # 200 Hz output over 2 s, both ends included
for col in ["t_s", "true_q1_m", "est_q1_m", "true_q1d_mps", "est_theta_rad", "true_load1_N", "est_load6_N",
            "true_ltr", "est_ltr", "true_ltr_axle2"]:
    assert col in rows[0], "timeseries.csv lacks " + col
for r in rows:
    for v in r.values():
        assert math.isfinite(float(v)), r
# Loads are physical: sum of the true loads is the weight within the dynamic range.
w = sum(float(rows[-1]["true_load%d_N" % i]) for i in range(1, 7))
assert 0.7 * 330008 < w < 1.3 * 330008, w
# The resolved scenario re-reads to the same run.
json.load(open(d + "/scenario.json"))
PY
    # The written scenario.json is itself a valid scenario that reproduces the run bit for bit.
    "$sim" --scenario "$work/out/scenario.json" --estimator observer --out "$work/again" --quiet || fail "scenario.json does not re-run"
    cmp -s "$work/out/timeseries.csv" "$work/again/timeseries.csv" || fail "re-run of scenario.json differs"
    ;;
  ecu-outputs)
    # GIVEN the default estimator (the firmware behind the in-memory bus) WHEN 2 s run THEN the
    # rows come at the ECU's 100 Hz output rate, the estimate columns are empty until the road
    # under every axle is known, then filled; and the run is deterministic.
    "$sim" --scenario default --duration 2 --out "$work/out" --quiet || fail "run failed"
    "$sim" --scenario default --duration 2 --out "$work/again" --quiet || fail "second run failed"
    cmp -s "$work/out/timeseries.csv" "$work/again/timeseries.csv" || fail "two runs differ"
    $py - "$work/out" <<'PY' || exit 1
import csv, json, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/timeseries.csv")))
assert len(rows) == 201, len(rows)
first = [r for r in rows if r["est_load1_N"] != ""]
assert first, "no estimate at all"
t0 = float(first[0]["t_s"])
assert 0.3 < t0 < 0.6, t0                       # (7.63 m + 2 m preview) / 22.2 m/s = 0.43 s
assert all(r["est_load1_N"] == "" for r in rows if float(r["t_s"]) < t0)
assert all(r["est_load6_N"] != "" for r in rows if float(r["t_s"]) >= t0)
s = json.load(open(d + "/summary.json"))
assert s["estimator"] == "ecu-float-memory-bus", s["estimator"]
assert abs(s["first_estimate_s"] - t0) < 1e-9
PY
    ;;
  unknown-field)
    expect_error '{"observer": {"bandwith_hz": 10}}' "field 'observer.bandwith_hz'" "unknown field" ;;
  wrong-type)
    expect_error '{"duration_s": "long"}' "field 'duration_s'" "expected a number" ;;
  out-of-range)
    expect_error '{"speed": {"kmh": -5}}' "field 'speed.kmh'" "outside" ;;
  bad-class)
    expect_error '{"road": {"type": "iso8608", "class": "Z"}}' "field 'road.class'" "'Z'" ;;
  bad-enum)
    expect_error '{"manoeuvre": {"type": "slalom"}}' "field 'manoeuvre.type'" "'slalom'" ;;
  bad-json)
    expect_error $'{\n  "duration_s": 3,\n  "plant": 8dof\n}' "line 3" "not valid JSON" ;;
  bad-speed-profile)
    expect_error '{"speed": {"profile": [{"t_s": 0, "kmh": 50}, {"t_s": 0, "kmh": 60}]}}' "speed.profile[1].t_s" "increase" ;;
  missing-road-file)
    expect_error '{"road": {"type": "csv", "path": "nowhere.csv"}}' "nowhere.csv" ;;
  bad-road-file)
    printf 'distance_m,left_m,right_m\n0,0,0\n1,abc,0\n' > "$work/road.csv"
    expect_error '{"road": {"type": "csv", "path": "road.csv"}}' "road.csv:3" "left_m" ;;
  nothing-scored)
    # the firmware gives its first estimate once the road under the last axle is known (0.44 s
    # at 80 km/h): a 0.4 s run has nothing to score, and says so instead of printing 0 % errors
    printf '{"duration_s": 0.4, "output": {"metrics_start_s": 0.1}}' > "$work/short.json"
    "$sim" --scenario "$work/short.json" --out "$work/out" --quiet 2> "$work/stderr" || fail "short run failed"
    grep -q "nothing scored" "$work/stderr" || fail "no warning: $(cat "$work/stderr")"
    $py - "$work/out/summary.json" <<'PY' || fail "summary of an unscored run"
import json, sys
s = json.load(open(sys.argv[1]))
assert s["scored_samples"] == 0, s["scored_samples"]
for k in ("wheel_load_rms_error_pct", "wheel_load_rms_error_N", "ltr_rms_error", "axle_ltr_rms_error"):
    assert s[k] is None, (k, s[k])
PY
    ;;
  absurd-road-elevation)
    # a finite but absurd bump (1e200 m) used to reach the plant and give NaN scores
    printf 'distance_m,left_m,right_m\n0,0,0\n1,1e200,0\n2,0,0\n' > "$work/road.csv"
    expect_error '{"road": {"type": "csv", "path": "road.csv"}}' "road.csv:3" "column 'left_m': elevation 1e200 m is outside" ;;
  unknown-scenario)
    "$sim" --scenario no-such-thing --out "$work/out" 2> "$work/stderr"; rc=$?
    [ $rc -eq 2 ] || fail "exit $rc"
    grep -q "default" "$work/stderr" || fail "the built-in names are not listed: $(cat "$work/stderr")" ;;
  bad-option)
    "$sim" --plant 12dof --out "$work/out" 2> "$work/stderr" && fail "bad --plant accepted"
    grep -q -- "--plant" "$work/stderr" || fail "message does not name --plant: $(cat "$work/stderr")" ;;
  keeps-old-results)
    # GIVEN results of a good run WHEN a bad scenario is run into the same folder THEN the old
    # files are untouched (nothing half-written replaces them).
    "$sim" --scenario default --duration 1 --out "$work/out" --quiet || fail "good run failed"
    cp -r "$work/out" "$work/before"
    printf '{"road": {"type": "csv", "path": "missing.csv"}}' > "$work/bad.json"
    "$sim" --scenario "$work/bad.json" --out "$work/out" 2>/dev/null && fail "bad run succeeded"
    diff -r "$work/before" "$work/out" > /dev/null || fail "a failed run changed the previous results" ;;
  *) fail "unknown case $case_name" ;;
esac
echo "PASS: $case_name"
