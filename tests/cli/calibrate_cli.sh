#!/bin/sh
# wheelload-calibrate against the real plant (docs/calibration.md): standstill logs recorded by
# wheelload-sim on a truck whose semitrailer springs are 20 % stiffer than the nominal file's and
# whose ride-height sensors carry known offset errors, empty and laden; the true axle weights
# from truth.csv. The fit must find the offsets (0.3 mm), the stiffer group's scale (2 %) and
# read the weights back (1 %); bad input must be refused with the vehicle file unchanged.
#   calibrate_cli.sh SIM CALIBRATE SOURCE_DIR CASE     CASE: fit | errors
set -u
sim=$1 calibrate=$2 src=$3 case=$4
py=/usr/bin/python3
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

offsets='[0.004, -0.003, 0.002, 0.0, -0.005, 0.006, 0.001, -0.002, 0.003, 0.0045, -0.0015, 0.0025]'
cp "$src/vehicles/reference.json" "$tmp/nominal.json"
# The simulated truck: the semitrailer group's springs 20 % stiffer than the nominal's.
"$py" - "$src/vehicles/reference.json" "$tmp/stiff.json" <<'PY' || fail "making stiff.json"
import json, sys
d = json.load(open(sys.argv[1]))
d["axle_groups"][2]["spring_rate_N_per_m"] *= 1.2
json.dump(d, open(sys.argv[2], "w"), indent=2)
PY

# record NAME PAYLOAD_FRACTION SPEED_KMH ROAD: a 6 s standstill (or drive) log of the stiff truck.
record() {
  cat > "$tmp/$1.json" <<JSON
{"duration_s": 6, "speed": {"kmh": $3}, "manoeuvre": {"type": "straight"}, "road": $4,
 "plant": {"model": "truck", "payload_fraction": $2, "ride_height_offset_error_m": $offsets}}
JSON
  "$sim" --scenario "$tmp/$1.json" --vehicle "$tmp/stiff.json" --out "$tmp/$1.out" --record "$tmp/$1" --quiet \
    || fail "recording $1: exit $?"
  [ -s "$tmp/$1/bus.log" ] || fail "no bus.log for $1"
}
# The true axle weights: each group's true wheel loads (truth.csv, averaged over the log) shared
# equally by its real axles, as the plant's statics share them.
weights() {
  "$py" - "$tmp/$1/truth.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
g = 9.81
mean = [sum(float(r[f"true_load{i}_N"]) for r in rows) / len(rows) for i in range(1, 7)]
groups = [(mean[0] + mean[1]) / g, (mean[2] + mean[3]) / g / 2, (mean[4] + mean[5]) / g / 3]
print(", ".join(f"{w:.3f}" for w in [groups[0]] + [groups[1]] * 2 + [groups[2]] * 3))
PY
}
weighbridge() {  # weighbridge FILE LOG:WEIGHTS...
  out=$1; shift
  { printf '{"schema": "wheelload-weighbridge/1", "records": ['
    sep=""
    for r in "$@"; do printf '%s{"log": "%s", "axle_weights_kg": [%s]}' "$sep" "${r%%=*}" "${r#*=}"; sep=", "; done
    printf ']}\n'; } > "$out"
}
expect() {  # expect RC TEXT ARGS...
  rc_want=$1 text=$2; shift 2
  err=$("$@" 2>&1 >/dev/null); rc=$?
  [ -z "${CAL_VERBOSE:-}" ] || echo "exit $rc: $err" >&2
  [ $rc -eq "$rc_want" ] || fail "$*: exit $rc, want $rc_want: $err"
  [ -z "$text" ] || echo "$err" | grep -qF -- "$text" || fail "$*: message '$err' lacks '$text'"
}

flat='{"type": "flat"}'
record empty 0 0 "$flat"
record laden 1 0 "$flat"
w0=$(weights empty) w1=$(weights laden)

case $case in
fit)
  weighbridge "$tmp/wb.json" "empty/bus.log=$w0" "laden/bus.log=$w1"
  "$calibrate" --vehicle "$tmp/nominal.json" --weighbridge "$tmp/wb.json" --out "$tmp/cal.json" --date 2024-01-02 \
    > "$tmp/fit.txt" 2>&1 || { cat "$tmp/fit.txt"; fail "calibrate: exit $?"; }
  cat "$tmp/fit.txt"
  cmp -s "$tmp/nominal.json" "$src/vehicles/reference.json" || fail "--out given, but the nominal file changed"
  "$py" - "$tmp/cal.json" "$offsets" "$tmp/fit.txt" <<'PY' || fail "fitted calibration off"
import json, re, sys
c = json.load(open(sys.argv[1]))["calibration"]
want = json.loads(sys.argv[2])
bad = []
for i, (o, w) in enumerate(zip(c["ride_height_offset_m"], want)):
    if abs(o - w) > 0.0003: bad.append(f"sensor {i}: offset {o*1e3:.3f} mm, set {w*1e3:.3f} mm")
for j, want_s in enumerate([1.0, 1.0, 1.2]):
    s = c["spring_rate_scale"][j]
    if abs(s / want_s - 1) > 0.02: bad.append(f"group {j}: scale {s:.4f}, truth {want_s}")
if c["source"] != "wb.json" or c["date"] != "2024-01-02": bad.append(f"source/date {c['source']!r} {c['date']!r}")
res = [float(m) for m in re.findall(r"^\s+\S+/bus.log\s+.*?([+-]\d+\.\d+)$", open(sys.argv[3]).read(), re.M)]
if len(res) != 12: bad.append(f"{len(res)} residual lines, want 12")
if any(abs(r) > 1.0 for r in res): bad.append(f"residuals {res} % beyond 1 %")
print("\n".join(bad)); sys.exit(1 if bad else 0)
PY
  # One weighing: offsets only, said so; the stiffer group's offsets are then as good as the
  # weighing (the datum's statics are the nominal's), the scales stay 1.
  weighbridge "$tmp/one.json" "empty/bus.log=$w0"
  "$calibrate" --vehicle "$tmp/nominal.json" --weighbridge "$tmp/one.json" --dry-run > "$tmp/one.txt" 2>&1 \
    || fail "one record: exit $?"
  grep -q "offsets only, the spring-rate scales kept at 1" "$tmp/one.txt" || fail "one record not said: $(cat "$tmp/one.txt")"
  # In place: the vehicle file itself calibrated, its other fields and layout kept.
  cp "$tmp/nominal.json" "$tmp/inplace.json"
  "$calibrate" --vehicle "$tmp/inplace.json" --weighbridge "$tmp/wb.json" --date 2024-01-02 >/dev/null || fail "in place: exit $?"
  "$py" -c "import json,sys; a=json.load(open(sys.argv[1])); b=json.load(open(sys.argv[2])); sys.exit(0 if a==b else 1)" \
    "$tmp/inplace.json" "$tmp/cal.json" || fail "in-place result differs from --out's"
  ;;
errors)
  cp "$tmp/nominal.json" "$tmp/keep.json"
  unchanged() { cmp -s "$tmp/nominal.json" "$tmp/keep.json" || fail "$1: the vehicle file changed"; }
  # A moving log: the same truck at 30 km/h on a class C road.
  record moving 0 30 '{"type": "iso8608", "class": "C", "seed": 3}'
  weighbridge "$tmp/m.json" "empty/bus.log=$w0" "moving/bus.log=$w1"
  expect 3 "moving/bus.log: the truck moved: CCVS speed" "$calibrate" --vehicle "$tmp/nominal.json" --weighbridge "$tmp/m.json"
  unchanged "moving log"
  # The same log without its speed frames: the readings' spread gives it away.
  grep -v ' 18FEF100#' "$tmp/moving/bus.log" > "$tmp/moving/nospeed.log"
  weighbridge "$tmp/n.json" "empty/bus.log=$w0" "moving/nospeed.log=$w1"
  expect 3 "moving/nospeed.log: ride-height sensor" "$calibrate" --vehicle "$tmp/nominal.json" --weighbridge "$tmp/n.json"
  unchanged "moving log without speed"
  # A missing log, a missing weighbridge file.
  weighbridge "$tmp/x.json" "empty/bus.log=$w0" "nothere.log=$w1"
  expect 4 "nothere.log: cannot open" "$calibrate" --vehicle "$tmp/nominal.json" --weighbridge "$tmp/x.json"
  expect 4 "--weighbridge" "$calibrate" --vehicle "$tmp/nominal.json" --weighbridge "$tmp/none.json"
  unchanged "missing file"
  # A wrong axle count.
  weighbridge "$tmp/a.json" "empty/bus.log=$w0" "laden/bus.log=1000, 2000, 3000, 4000, 5000"
  expect 3 "a.json: /records/1/axle_weights_kg: must be 6 numbers" "$calibrate" --vehicle "$tmp/nominal.json" --weighbridge "$tmp/a.json"
  unchanged "wrong axle count"
  # Two weighings at the same load: no scale is observable.
  weighbridge "$tmp/s.json" "empty/bus.log=$w0" "empty/bus.log=$w0"
  expect 3 "spring-rate scale is not observable" "$calibrate" --vehicle "$tmp/nominal.json" --weighbridge "$tmp/s.json"
  unchanged "same load twice"
  # An output that is an input; an unknown key.
  weighbridge "$tmp/ok.json" "empty/bus.log=$w0" "laden/bus.log=$w1"
  expect 2 "" "$calibrate" --vehicle "$tmp/nominal.json" --weighbridge "$tmp/ok.json" --out "$tmp/empty/bus.log"
  sed 's/"records"/"recrods"/' "$tmp/ok.json" > "$tmp/k.json"
  expect 3 "k.json: /recrods: unknown key" "$calibrate" --vehicle "$tmp/nominal.json" --weighbridge "$tmp/k.json"
  unchanged "bad options"
  ;;
*) fail "unknown case $case" ;;
esac
echo ok
