#!/usr/bin/env bash
# Command-line behaviour of wheelload-sim: outputs, their format, and the errors a user sees.
# Usage: sim_cli.sh SIM_BINARY CASE   (one ctest test per CASE)
set -uo pipefail
sim="$1"; case_name="$2"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
py=/usr/bin/python3
fail() { echo "FAIL: $*" >&2; exit 1; }

# Runs a scenario text (as $work/s.json) expecting failure with exit status RC; checks that
# stderr is one line holding every given fragment. Exit statuses (docs/outputs.md): 2 usage,
# 3 bad scenario or road data, 4 a file that cannot be opened, read or created.
expect_error_rc() {
  local want="$1" text="$2"; shift 2
  printf '%s' "$text" > "$work/s.json"
  "$sim" --scenario "$work/s.json" --out "$work/out" > "$work/stdout" 2> "$work/stderr"
  local rc=$?
  [ $rc -eq "$want" ] || fail "exit status $rc, expected $want for: $text (stderr: $(cat "$work/stderr"))"
  [ "$(wc -l < "$work/stderr")" -eq 1 ] || fail "not one line of error: $(cat "$work/stderr")"
  local frag
  for frag in "$@"; do
    grep -qF -- "$frag" "$work/stderr" || fail "stderr lacks '$frag': $(cat "$work/stderr")"
  done
}
# A bad scenario: exit 3.
expect_error() { expect_error_rc 3 "$@"; }
# Runs the simulator with the given arguments expecting exit status RC and stderr naming FRAG.
expect_usage() {
  local want="$1" frag="$2"; shift 2
  "$sim" "$@" > "$work/stdout" 2> "$work/stderr"
  local rc=$?
  [ $rc -eq "$want" ] || fail "exit status $rc, expected $want for: $* (stderr: $(cat "$work/stderr"))"
  grep -qF -- "$frag" "$work/stderr" || fail "stderr lacks '$frag' for: $*: $(cat "$work/stderr")"
}
# A road profile on a 0.1 m grid from -40 m to 120 m (enough for 3 s at 80 km/h), gently wavy.
make_road() {
  $py - "$1" <<'PY'
import math, sys
with open(sys.argv[1], "w") as f:
    f.write("distance_m,left_m,right_m\n")
    for k in range(-400, 1201):
        x = 0.1 * k
        f.write("%.1f,%.6f,%.6f\n" % (x, 0.004 * math.sin(0.9 * x), 0.003 * math.sin(1.3 * x + 0.5)))
PY
}
# summary.json without the one entry that differs between identical runs (the wall time).
summary_sans_wall() { $py -c 'import json,sys; d=json.load(open(sys.argv[1])); d.pop("wall_time_s"); print(json.dumps(d, sort_keys=True))' "$1"; }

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
          "ltr_rms_error", "ltr_max_abs_error", "settling_time_s", "stays_in_band_after_s", "first_estimate_s", "plant"]:
    assert k in s, "summary.json lacks " + k
assert len(s["wheel_load_rms_error_N"]) == 6 and len(s["wheel_load_rms_error_pct"]) == 6
assert s["plant"] == "truck" and s["scenario"] == "default"
assert abs(s["duration_s"] - 2.0) < 1e-9
rows = list(csv.DictReader(open(d + "/timeseries.csv")))
assert len(rows) == 401, len(rows)          # 200 Hz output over 2 s, both ends included
for col in ["t_s", "true_q1_m", "est_q1_m", "true_q1d_mps", "est_theta_rad", "true_load1_N", "est_load6_N",
            "true_ltr", "est_ltr", "true_ltr_axle2"]:
    assert col in rows[0], "timeseries.csv lacks " + col
for r in rows:
    for k, v in r.items():
        if k.endswith("_sigma_N") or k in ("pred_ltr", "time_to_rollover_s", "warning_level",
                                             "recommended_speed_mps", "baseline_trigger"):
            # the in-process observer reports no load band and runs no rollover monitor: empty cells
            assert v == "", (k, r)
        else:
            assert math.isfinite(float(v)), r
assert all("est_load%d_sigma_N" % i in rows[0] for i in range(1, 7)), "timeseries.csv lacks the band columns"
assert s["load_sigma_coverage"] is None and s["load_sigma_coverage_min"] is None, "no band, yet a coverage"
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
    # rows come at the ECU's 50 Hz load output rate (the default bus profile), the estimate columns are empty until the road
    # under every axle is known and the integrity monitor's window has filled, then filled; and
    # the run is deterministic.
    "$sim" --scenario default --duration 2 --out "$work/out" --quiet || fail "run failed"
    "$sim" --scenario default --duration 2 --out "$work/again" --quiet || fail "second run failed"
    cmp -s "$work/out/timeseries.csv" "$work/again/timeseries.csv" || fail "two runs differ"
    $py - "$work/out" <<'PY' || exit 1
import csv, json, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/timeseries.csv")))
assert len(rows) == 101, len(rows)
first = [r for r in rows if r["est_load1_N"] != ""]
assert first, "no estimate at all"
t0 = float(first[0]["t_s"])
# (8.94 m to the last real axle + 2 m preview) / 22.2 m/s = 0.49 s, then the payload's learning
# interval (0.3 s; the integrity monitor's 20 sensor periods fill within it) and its first check;
# 1.12 s on the default bus profile (the road preview at 100 Hz)
assert 0.75 < t0 < 1.2, t0
assert all(r["est_load1_N"] == "" for r in rows if float(r["t_s"]) < t0)
assert all(r["est_load6_N"] != "" for r in rows if float(r["t_s"]) >= t0)
s = json.load(open(d + "/summary.json"))
assert s["estimator"] == "ecu-float-memory-bus", s["estimator"]
assert abs(s["first_estimate_s"] - t0) < 1e-9
PY
    ;;
  unknown-field)
    expect_error '{"observer": {"bandwith_hz": 10}}' "s.json: observer.bandwith_hz: unknown field" ;;
  wrong-type)
    expect_error '{"duration_s": "long"}' "s.json: duration_s: expected a number" ;;
  out-of-range)
    expect_error '{"speed": {"kmh": -5}}' "s.json: speed.kmh: value -5 is outside" ;;
  bad-class)
    expect_error '{"road": {"type": "iso8608", "class": "Z"}}' "s.json: road.class: 'Z'" ;;
  bad-enum)
    expect_error '{"manoeuvre": {"type": "slalom"}}' "s.json: manoeuvre.type: 'slalom'" ;;
  bad-json)
    expect_error $'{\n  "duration_s": 3,\n  "plant": 8dof\n}' "line 3" "not valid JSON" ;;
  bad-speed-profile)
    expect_error '{"speed": {"profile": [{"t_s": 0, "kmh": 50}, {"t_s": 0, "kmh": 60}]}}' "s.json: speed.profile[1].t_s:" "increase" ;;
  missing-road-file)
    # a file that is not there is an I/O error (4), named with the scenario field that gave it
    expect_error_rc 4 '{"road": {"type": "csv", "path": "nowhere.csv"}}' "s.json: road.path: $work/nowhere.csv: no such file" ;;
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
  numbers)
    # Every numeric option takes plain finite decimals only, in range, or says which option is
    # wrong (exit 2): NaN used to run 30 s, 0x10 16 s, a 20-digit seed was clamped silently.
    expect_usage 2 "--duration" --duration NaN --out "$work/out"
    expect_usage 2 "--duration" --duration 0x10 --out "$work/out"
    expect_usage 2 "--duration" --duration inf --out "$work/out"
    expect_usage 2 "--duration" --duration "2 " --out "$work/out"
    expect_usage 2 "--seed" --seed 99999999999999999999 --out "$work/out"
    expect_usage 2 "--seed" --seed -1 --out "$work/out"
    expect_usage 2 "--seed" --seed 1.5 --out "$work/out"
    expect_usage 2 "--can-timeout" --can-timeout nan --can vcan0 --out "$work/out"
    [ -e "$work/out" ] && fail "a refused command line created --out"
    # and a good one still runs with exactly what it says: 0.5 s at 200 Hz is 101 rows
    "$sim" --duration 5e-1 --seed 7 --estimator observer --out "$work/ok" --quiet || fail "plain decimals refused"
    [ "$(tail -n +2 "$work/ok/timeseries.csv" | wc -l)" -eq 101 ] || fail "--duration 5e-1 is not 0.5 s" ;;
  version)
    "$sim" --version > "$work/stdout" || fail "--version failed"
    grep -qE '^wheelload-sim [0-9]+\.[0-9]+\.[0-9]+ \(' "$work/stdout" || fail "--version: $(cat "$work/stdout")"
    "$sim" --help | grep -q "Exit status" || fail "--help does not list the exit statuses" ;;
  exit-codes)
    # 2 usage, 3 bad scenario data, 4 I/O (an --out that cannot be created), each one line
    expect_usage 2 "--out DIR is required" --duration 1
    expect_usage 2 "--scenario" --scenario no-such-thing --out "$work/out"
    printf '{"duration_s": -1}' > "$work/bad.json"
    expect_usage 3 "bad.json: duration_s:" --scenario "$work/bad.json" --out "$work/out"
    : > "$work/a-file"
    expect_usage 4 "--out $work/a-file/sub: cannot create the folder" --duration 0.1 --out "$work/a-file/sub"
    expect_usage 4 "--scenario $work/missing-dir/x.json: no such file" --scenario "$work/missing-dir/x.json" --out "$work/out" ;;
  scenario-is-folder)
    # a folder given as the scenario file, or as the road file, says so with its path (it used to
    # say "basic_filebuf::underflow error reading the file")
    mkdir -p "$work/adir" "$work/roads"
    expect_usage 4 "--scenario $work/adir: is a folder, not a file" --scenario "$work/adir" --out "$work/out"
    grep -q "underflow" "$work/stderr" && fail "filebuf message: $(cat "$work/stderr")"
    expect_error_rc 4 '{"road": {"type": "csv", "path": "roads"}}' "s.json: road.path: $work/roads: is a folder"
    grep -q "underflow" "$work/stderr" && fail "filebuf message: $(cat "$work/stderr")" ;;
  firmware-limit-field)
    # a value the scenario reader accepts but the firmware refuses (config_problem()) names the
    # file and the scenario field that set the firmware's one
    expect_error '{"observer": {"bandwidth_hz": 500}}' "s.json: observer.bandwidth_hz: the firmware cannot run with it: bandwidth_hz"
    expect_error '{"observer": {"rate_hz": 100000}, "plant_rate_hz": 100000, "sensors": {"rate_hz": 1000}}' "s.json: observer.rate_hz: the firmware cannot run with it: tick_us"
    expect_error '{"sensors": {"deflection": {"sigma_m": 0, "quantum_m": 0}}}' "s.json: sensors.deflection: the firmware cannot run with it: deflection_band_m" ;;
  rollover-setting)
    # GIVEN a scenario's rollover-monitor settings WHEN a name is not the firmware's, a value is
    # not a number, or the firmware refuses the settings THEN exit 3, naming the file and field
    expect_error '{"rollover": {"warnig_ltr": 0.7}}' "s.json: rollover.warnig_ltr: not a setting of the firmware's rollover monitor"
    expect_error '{"rollover": {"warning_ltr": "high"}}' "s.json: rollover.warning_ltr: expected a number"
    expect_error '{"rollover": {"warning_ltr": 0.3}}' "s.json: rollover: the firmware cannot run with it: rollover: the ltr thresholds"
    expect_error '{"rollover": 0.3}' "s.json: rollover: expected an object" ;;
  rerun-from-elsewhere)
    # GIVEN a scenario whose CSV road path is relative to the scenario file, run from one folder
    # WHEN the written scenario.json is run again from another folder THEN it finds the road and
    # reproduces the run bit for bit (it used to keep the path relative to the first run's
    # working directory: "cannot open")
    mkdir -p "$work/proj/scen" "$work/elsewhere/deeper"
    make_road "$work/proj/scen/road.csv"
    printf '{"duration_s": 1, "road": {"type": "csv", "path": "road.csv"}}' > "$work/proj/scen/s.json"
    (cd "$work/proj" && "$sim" --scenario scen/s.json --estimator observer --out out --quiet) || fail "first run failed"
    (cd "$work/elsewhere/deeper" && "$sim" --scenario ../../proj/out/scenario.json --estimator observer --out again --quiet) ||
      fail "re-run of scenario.json from another folder failed"
    cmp -s "$work/proj/out/timeseries.csv" "$work/elsewhere/deeper/again/timeseries.csv" || fail "timeseries differs"
    [ "$(summary_sans_wall "$work/proj/out/summary.json")" = "$(summary_sans_wall "$work/elsewhere/deeper/again/summary.json")" ] ||
      fail "summary differs"
    # and from the run folder itself, by its bare name
    (cd "$work/proj/out" && "$sim" --scenario scenario.json --estimator observer --out "$work/third" --quiet) ||
      fail "re-run from its own folder failed"
    cmp -s "$work/proj/out/timeseries.csv" "$work/third/timeseries.csv" || fail "third run differs" ;;
  old-scenario-json)
    # a scenario.json written before the paths were file-relative (its road path relative to the
    # working directory of that run) still runs from that directory, with a warning
    mkdir -p "$work/proj/scen" "$work/proj/out"
    make_road "$work/proj/scen/road.csv"
    printf '{"duration_s": 1, "road": {"type": "csv", "path": "scen/road.csv"}}' > "$work/proj/out/scenario.json"
    (cd "$work/proj" && "$sim" --scenario out/scenario.json --estimator observer --out again 2> "$work/stderr" > /dev/null) ||
      fail "old scenario.json no longer runs: $(cat "$work/stderr")"
    grep -q "warning: out/scenario.json: road.path: 'scen/road.csv'" "$work/stderr" || fail "no warning: $(cat "$work/stderr")" ;;
  never-estimated)
    # a run without any estimate (0.1 s: the firmware needs the road under every axle first; or
    # standing still) has no first estimate, no settling time: null, and "no estimate" on the
    # console, not 0.0 s (it used to write first_estimate_s 0.0 and convergence_time_s -1)
    "$sim" --duration 0.1 --out "$work/short" > "$work/stdout" 2>/dev/null || fail "short run failed"
    grep -q "no estimate" "$work/stdout" || fail "console: $(cat "$work/stdout")"
    printf '{"duration_s": 1, "speed": {"kmh": 0}}' > "$work/still.json"
    "$sim" --scenario "$work/still.json" --out "$work/still" > "$work/stdout2" 2>/dev/null || fail "standing run failed"
    grep -q "no estimate" "$work/stdout2" || fail "console: $(cat "$work/stdout2")"
    $py - "$work/short/summary.json" "$work/still/summary.json" <<'PY' || exit 1
import json, sys
for p in sys.argv[1:]:
    s = json.load(open(p))
    for k in ("first_estimate_s", "settling_time_s", "stays_in_band_after_s"):
        assert k in s and s[k] is None, (p, k, s.get(k))
    assert "convergence_time_s" not in s, p
PY
    ;;
  streams-timeseries)
    # GIVEN earlier results WHEN a long run goes THEN its rows go to timeseries.csv.partial as it
    # runs (the old timeseries.csv untouched meanwhile) and replace it only at the end; memory
    # does not grow with the duration (a 600 s run held 180 MB of rows)
    "$sim" --duration 0.5 --out "$work/out" --quiet || fail "first run failed"
    cp "$work/out/timeseries.csv" "$work/old.csv"
    # Under ASan + UBSan (WHEELLOAD_SANITIZED, set by tests/cli/CMakeLists.txt) the run is 10x
    # slower and the allocator's shadow and quarantine make RSS meaningless: a shorter run, no RSS.
    long_s=300; [ -n "${WHEELLOAD_SANITIZED:-}" ] && long_s=60
    # (the 10-dof plant: streaming is the plant's business as little as memory is, and it runs
    # 3x faster than the truck plant)
    "$sim" --plant 10dof --duration $long_s --out "$work/out" --quiet & pid=$!
    grew=0
    for _ in $(seq 1 200); do
      sleep 0.05
      # past the header and the road synthesis: rows arriving
      if [ "$(stat -c %s "$work/out/timeseries.csv.partial" 2>/dev/null || echo 0)" -gt 100000 ]; then
        a=$(stat -c %s "$work/out/timeseries.csv.partial"); sleep 0.3
        b=$(stat -c %s "$work/out/timeseries.csv.partial" 2>/dev/null || echo 0)
        [ "$b" -gt "$a" ] && grew=1
        break
      fi
    done
    cmp -s "$work/old.csv" "$work/out/timeseries.csv" || fail "the old timeseries.csv changed during the run"
    wait $pid || fail "long run failed"
    [ $grew -eq 1 ] || fail "no timeseries.csv.partial growing during the run"
    [ -e "$work/out/timeseries.csv.partial" ] && fail "partial file left after a good run"
    # (one row per ECU load output: every 20 ms on the default bus profile)
    [ "$(tail -n +2 "$work/out/timeseries.csv" | wc -l)" -eq $((long_s * 50 + 1)) ] || fail "rows: $(wc -l < "$work/out/timeseries.csv")"
    if [ -x /usr/bin/time ] && [ -z "${WHEELLOAD_SANITIZED:-}" ]; then
      /usr/bin/time -f '%M' -o "$work/rss" "$sim" --duration 300 --out "$work/out2" --quiet || fail "measured run failed"
      rss_kb=$(tail -1 "$work/rss")
      [ "$rss_kb" -lt 60000 ] || fail "peak RSS of a 300 s run is $rss_kb kB (rows held in memory?)"
    fi ;;
  summary-names)
    # the per-wheel arrays say which wheel each entry is, the 8-element arrays which coordinate
    # and in which unit (m, rad; m/s, rad/s for the rates)
    "$sim" --duration 2 --out "$work/out" --quiet || fail "run failed"
    $py - "$work/out/summary.json" <<'PY' || exit 1
import json, sys
s = json.load(open(sys.argv[1]))
assert s["wheel_names"] == ["front_left", "front_right", "rear_left", "rear_right", "trailer_left", "trailer_right"], s.get("wheel_names")
assert s["axle_names"] == ["front", "rear", "trailer"], s.get("axle_names")
assert s["state_names"] == ["q%d_m" % i for i in range(1, 7)] + ["z_m", "theta_rad"], s.get("state_names")
assert s["rate_names"] == ["q%dd_mps" % i for i in range(1, 7)] + ["zd_mps", "thetad_radps"], s.get("rate_names")
for k in ("static_load_N", "wheel_load_rms_error_N", "wheel_load_rms_error_pct", "wheel_load_max_abs_error_N",
          "direct_load_rms_error_pct"):
    assert len(s[k]) == len(s["wheel_names"]), k
assert len(s["axle_ltr_rms_error"]) == len(s["axle_names"])
for k in ("state_rms_error", "convergence_band"):
    assert len(s[k]) == len(s["state_names"]), k
for k in ("rate_rms_error", "chattering_rms", "chattering_rms_true"):
    assert len(s[k]) == len(s["rate_names"]), k
# the front axle is the lightest, as the names say
st = dict(zip(s["wheel_names"], s["static_load_N"]))
assert st["front_left"] < st["rear_left"] and st["front_left"] < st["trailer_left"], st
PY
    ;;
  settling-time)
    # the console and summary.json give the settling time (how long the initial 10 mm error takes
    # to fall inside the noise band: tens of ms) apart from the strict "inside until the end";
    # on the 10-dof plant, where the seed's observer does settle (on the truck plant its model
    # cannot place the wheels: docs/results.md); the observer in-process, whose estimate is
    # scored from its first step (the firmware holds its loads back until its integrity window
    # has filled, by when the start-up error has long closed)
    "$sim" --plant 10dof --estimator observer --duration 3 --out "$work/out" > "$work/stdout" 2>/dev/null || fail "run failed"
    grep -qE "settling time: every \|x~1\| inside its noise band 0\.0[0-9]+ s after the first estimate" "$work/stdout" ||
      fail "console: $(cat "$work/stdout")"
    grep -q "inside the band until the end" "$work/stdout" || fail "console: $(cat "$work/stdout")"
    $py - "$work/out/summary.json" <<'PY' || exit 1
import json, sys
s = json.load(open(sys.argv[1]))
st = s["settling_time_s"]
assert st is not None and 0.0 < st <= 0.1, st
strict = s["stays_in_band_after_s"]
assert strict is None or strict >= st, (strict, st)
assert "convergence_time_s" not in s
PY
    ;;
  *) fail "unknown case $case_name" ;;
esac
echo "PASS: $case_name"
