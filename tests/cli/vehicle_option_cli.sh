#!/bin/sh
# --vehicle FILE on the firmware-running tools (docs/vehicles.md): a bad file is exit 3 with the
# file and field named, a missing one exit 4, and the tanker runs.
#   vehicle_option_cli.sh SIM REPLAY ECU SOURCE_DIR
set -u
sim=$1 replay=$2 ecu=$3 src=$4
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
sed 's/"spring_rate_N_per_m": 2052000.0/"spring_rate_N_per_m": -1/' "$src/vehicles/reference.json" > "$tmp/bad.json"
want="--vehicle: $tmp/bad.json: /axle_groups/1/spring_rate_N_per_m: must be a number"
expect() {  # expect RC TEXT TOOL ARGS...
  rc_want=$1 text=$2; shift 2
  err=$("$@" 2>&1 >/dev/null); rc=$?
  [ $rc -eq "$rc_want" ] || fail "$*: exit $rc, want $rc_want: $err"
  [ -z "$text" ] || echo "$err" | grep -qF -- "$text" || fail "$*: message: $err"
}
expect 3 "$want" "$sim" --scenario default --duration 1 --out "$tmp/o" --vehicle "$tmp/bad.json"
expect 4 "" "$sim" --scenario default --duration 1 --out "$tmp/o" --vehicle "$tmp/none.json"
[ ! -e "$tmp/o/summary.json" ] || fail "sim wrote results with a bad vehicle"
printf '(1700000000.000000) vcan0 18FF0080#0000000000000000\n' > "$tmp/in.log"
expect 3 "$want" "$replay" --in "$tmp/in.log" --out "$tmp/out.log" --vehicle "$tmp/bad.json"
if [ -x "$ecu" ]; then
  expect 3 "$want" "$ecu" --can wl-no-such-if --vehicle "$tmp/bad.json"
fi
# The tanker: the plant and the in-process firmware both on it.
"$sim" --scenario default --duration 2 --estimator ecu --out "$tmp/t" --vehicle "$src/vehicles/6x4-tanker.json" --quiet \
  || fail "sim on the tanker: exit $?"
[ -s "$tmp/t/summary.json" ] || fail "no summary for the tanker"
