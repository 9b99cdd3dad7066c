#!/usr/bin/env bash
# Bus load of each profile measured on vcan0 with can-utils' canbusload (issue 16), in the VM:
#   tests/vcan/run-in-vm.sh -- tests/vcan/bus_load.sh SRC_DIR OUT_DIR [SECONDS]
# For each profile: its frames for SECONDS (default 8) as a candump log
# (bus_profile_traffic.py), played with `canplayer -I` on vcan0 while `canbusload -e
# vcan0@BITRATE` (exact bit stuffing) measures; the mean of canbusload's full 1 s windows must
# lie between the computed unstuffed and worst-case-stuffed bit rates (8 % tolerance for the
# windows and the TCG guest's timing). Prints the measured figures.
# can-utils 2020.11's canbusload has no CAN FD support (no data bit rate, and it does not
# receive FD frames at all: measured 0): for the FD profile it measures the classic frames only,
# which is what is checked there.
set -uo pipefail
SRC=${1:?usage: bus_load.sh SRC_DIR OUT_DIR [SECONDS]}
OUT=${2:?usage: bus_load.sh SRC_DIR OUT_DIR [SECONDS]}
SECS=${3:-8}
TOL=0.08
mkdir -p "$OUT"
fails=0
printf '%-12s %10s %12s %12s %12s %12s %8s\n' profile "frames/s" "meas bit/s" "unstuffed" "worst" "meas %" "result"
for spec in j1939-500k:500000 j1939-250k:250000 j1939-fd:500000; do
  p=${spec%%:*} rate=${spec#*:}
  log=$OUT/bus-$p.log
  fig=$(/usr/bin/python3 "$SRC/tests/vcan/bus_profile_traffic.py" "$p" "$SECS" "$log") || { echo "FAIL - traffic for $p"; fails=$((fails+1)); continue; }
  stdbuf -oL canbusload -e "vcan0@$rate" > "$OUT/canbusload-$p.txt" 2>&1 &
  cb=$!
  sleep 1
  canplayer -I "$log" vcan0=vcan0
  sleep 1.2
  kill -INT "$cb"; wait "$cb" 2>/dev/null
  res=$(/usr/bin/python3 - "$OUT/canbusload-$p.txt" "$fig" "$rate" "$TOL" <<'PY'
import json, sys
lines = [l.split() for l in open(sys.argv[1]) if l.strip().startswith("vcan0@")]
fig, rate, tol = json.loads(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4])
# windows with traffic; the first and last are partial (canplayer starts and ends inside them)
busy = [(int(l[1]), int(l[2])) for l in lines if int(l[1]) > 0]
full = busy[1:-1]
if not full:
    print("nan nan %s %s nan FAIL" % (fig["classic_bits_per_s_unstuffed"], fig["classic_bits_per_s_worst"])); sys.exit()
frames = sum(f for f, _ in full) / len(full)
bits = sum(b for _, b in full) / len(full)
lo, hi = fig["classic_bits_per_s_unstuffed"], fig["classic_bits_per_s_worst"]
ok = lo * (1 - tol) <= bits <= hi * (1 + tol)
print("%.0f %.0f %.0f %.0f %.1f %s" % (frames, bits, lo, hi, 100.0 * bits / rate, "ok" if ok else "FAIL"))
PY
)
  read -r fr bits lo hi pct verdict <<<"$res"
  printf '%-12s %10s %12s %12s %12s %11s%% %8s\n' "$p" "$fr" "$bits" "$lo" "$hi" "$pct" "$verdict"
  [ "$verdict" = ok ] || { fails=$((fails+1)); sed 's/^/  | /' "$OUT/canbusload-$p.txt" | grep -v '^  | $' | tail -n 14; }
done
echo "bus_load: $fails failed"
[ "$fails" -eq 0 ]
