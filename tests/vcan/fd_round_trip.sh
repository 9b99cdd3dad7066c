#!/usr/bin/env bash
# CAN FD over a real vcan0 (MTU 72) between can-utils and the project's backends, real tools and
# real files (run inside the VM: tests/vcan/run-in-vm.sh -- tests/vcan/fd_round_trip.sh BIN OUT):
#
# 1. cansend -> SocketCanBus: `cansend vcan0 ID##<flags><data>` sends CAN FD frames (12 to 64
#    bytes, BRS on and off, standard and extended ids) and classic ones; wheelload-can-io
#    receives them with SocketCanBus and writes them with CandumpLogWriter; read back with
#    CandumpLogReader they are the frames sent.
# 2. SocketCanBus -> candump -L: wheelload-can-io sends a log of FD and classic frames with
#    SocketCanBus while `candump -L vcan0` logs the bus; the log reader reads candump's log back
#    identical to the log sent (kernels from 6.0 log BRS as flags 5, the FDF bit added: the
#    reader takes BRS from bit 0, so the frames compare equal).
set -uo pipefail
BIN=${1:?usage: fd_round_trip.sh BIN_DIR OUT_DIR}
OUT=${2:?usage: fd_round_trip.sh BIN_DIR OUT_DIR}
io=$BIN/wheelload-can-io
passes=0 fails=0
ok() { echo "ok   - $*"; passes=$((passes + 1)); }
bad() { echo "FAIL - $*"; fails=$((fails + 1)); }
[ "${WHEELLOAD_VM:-}" = 1 ] || { echo "fd_round_trip.sh: run inside the VM (tests/vcan/run-in-vm.sh)" >&2; exit 2; }
[ -x "$io" ] || { echo "fd_round_trip.sh: $io not built" >&2; exit 2; }
mkdir -p "$OUT"; rm -f "$OUT"/fd-*.log

mtu=$(cat /sys/class/net/vcan0/mtu)
if [ "$mtu" = 72 ]; then ok "vcan0 has MTU 72 (CAN FD)"; else bad "vcan0 MTU is $mtu, not 72"; fi

hex() { # hex N SEED: N bytes as hex, each byte (SEED + 7 i) mod 256
  local i out=
  for ((i = 0; i < $1; i++)); do out+=$(printf '%02X' $((($2 + 7 * i) % 256))); done
  echo "$out"
}
# The frames, in cansend syntax: FD with flags 1 (BRS) / 0, classic, standard and extended.
FRAMES=(
  "123##1$(hex 64 1)"
  "18FF1903##1$(hex 32 2)"
  "18FF1903##0$(hex 12 3)"
  "7FF##0$(hex 8 4)"
  "0CFF102F#$(hex 8 5)"
  "321##1"
  "18FF2903##1$(hex 48 6)"
  "100#R"
)
printf '%s\n' "${FRAMES[@]}" > "$OUT/fd-sent.txt"
# What CandumpLogWriter makes of them (time 0, interface "-"): what both directions must give.
sed 's/^/(0000000000.000000) - /' "$OUT/fd-sent.txt" > "$OUT/fd-want.log"

# 1. cansend -> SocketCanBus -> CandumpLogWriter
"$io" recv vcan0 ${#FRAMES[@]} "$OUT/fd-recv.log" 30 > "$OUT/fd-recv.stdout" 2>&1 &
rx=$!
for _ in $(seq 1 100); do grep -q '^listening' "$OUT/fd-recv.stdout" 2>/dev/null && break; sleep 0.1; done
grep -q 'fd on' "$OUT/fd-recv.stdout" && ok "SocketCanBus enabled CAN_RAW_FD_FRAMES on vcan0" ||
  bad "SocketCanBus did not enable FD on vcan0: $(cat "$OUT/fd-recv.stdout")"
for f in "${FRAMES[@]}"; do cansend vcan0 "$f" || bad "cansend vcan0 $f"; done
if wait "$rx"; then
  ok "SocketCanBus received the ${#FRAMES[@]} frames cansend sent: $(tail -n1 "$OUT/fd-recv.stdout")"
else
  bad "wheelload-can-io recv: $(cat "$OUT/fd-recv.stdout")"
fi
if got=$("$io" cat "$OUT/fd-recv.log") && [ "$got" = "$(cat "$OUT/fd-want.log")" ]; then
  ok "the frames received (through SocketCanBus and the log writer, read back by the log reader) are those cansend sent"
else
  bad "frames received differ from those sent (< received, > sent):"
  diff <(echo "$got") "$OUT/fd-want.log" | sed 's/^/  | /'
fi
grep -q '##1' "$OUT/fd-recv.log" && ok "CandumpLogWriter wrote FD frames as ## lines:" || bad "no ## line in $OUT/fd-recv.log"
cut -c1-110 "$OUT/fd-recv.log" | sed 's/^/  | /'

# 2. CandumpLogReader -> SocketCanBus -> candump -L
(exec candump -L vcan0 > "$OUT/fd-candump.log" 2> "$OUT/fd-candump.stderr") &
dump=$!
for _ in $(seq 1 100); do grep -q '^ *vcan0 ' /proc/net/can/rcvlist_all 2>/dev/null && break; sleep 0.1; done
if "$io" send vcan0 "$OUT/fd-want.log" > "$OUT/fd-send.stdout" 2>&1; then
  ok "SocketCanBus sent the log: $(cat "$OUT/fd-send.stdout")"
else
  bad "wheelload-can-io send: $(cat "$OUT/fd-send.stdout")"
fi
for _ in $(seq 1 50); do [ "$(grep -c . "$OUT/fd-candump.log")" -ge ${#FRAMES[@]} ] && break; sleep 0.1; done
kill -INT "$dump"; wait "$dump" 2>/dev/null
echo "  candump -L vcan0 logged:"; cut -c1-110 "$OUT/fd-candump.log" | sed 's/^/  | /'
if got=$("$io" cat "$OUT/fd-candump.log") && [ "$got" = "$(cat "$OUT/fd-want.log")" ]; then
  ok "candump -L's log, read by CandumpLogReader, holds the frames SocketCanBus sent, identical"
else
  bad "candump's log differs from the frames sent (< candump, > sent):"
  diff <(echo "$got") "$OUT/fd-want.log" | sed 's/^/  | /'
fi
echo "fd_round_trip: $passes passed, $fails failed"
[ "$fails" -eq 0 ]
