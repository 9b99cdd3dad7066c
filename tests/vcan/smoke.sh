#!/usr/bin/env bash
# Smoke test of the SocketCAN test VM.
#
#   tests/vcan/run-in-vm.sh --out DIR -- tests/vcan/smoke.sh    (inside the VM: the test)
#   tests/vcan/smoke.sh --verify-host DIR                       (on the host, afterwards)
#
# In the VM it checks that vcan0/vcan1 are real vcan devices, that `candump -l` logs frames
# sent with `cansend` into the writable folder ($WHEELLOAD_VM_OUT) in candump's log format,
# that python-can's own reader parses that log, and that Debian's /usr/bin/python3 has
# socket.AF_CAN and python-can (python3-can) can send and receive on vcan0.
# --verify-host checks, on the host, that the log the VM wrote is there and right.
set -uo pipefail

# The frames sent, in cansend syntax, as candump -l writes them back.
CLASSIC_FRAMES=(18FEEA17#0102030405060708 123#DEADBEEF 18FEF100#FF00A0FFFFFFFFFF 7FF#R 00000042#)
# CAN FD, 12 bytes, flags 1 (bit rate switch). Kernels from 6.0 on also set CANFD_FDF (4) in
# the flags that candump prints (##5): the comparisons mask that bit.
FD_FRAME=123##1112233445566778899AABBCC
LOG_NAME=smoke-candump.log

passes=0 fails=0
ok() { echo "ok   - $*"; passes=$((passes + 1)); }
bad() { echo "FAIL - $*"; fails=$((fails + 1)); }
finish() {
  echo "smoke: $passes passed, $fails failed"
  [ "$fails" -eq 0 ]
  exit
}

expected_frames() { # the frames expected in the log, one a line
  printf '%s\n' "${CLASSIC_FRAMES[@]}"
  [ "$(cat /sys/class/net/vcan0/mtu 2>/dev/null)" != 72 ] || echo "$FD_FRAME"
}

check_log() { # check_log FILE EXPECTED-FILE: every line "(sec.usec) vcan0 FRAME", frames in order
  local log=$1 want=$2 re='^\([0-9]+\.[0-9]{6}\) vcan0 [0-9A-F]{3}([0-9A-F]{5})?#'
  if grep -Eqv "$re" "$log"; then
    echo "  lines not in candump -l format:"; grep -Ev "$re" "$log" | sed 's/^/  | /'
    return 1
  fi
  local got
  got=$(awk '{ print $3 }' "$log" | sed 's/##5/##1/; s/##4/##0/')
  if [ "$got" != "$(cat "$want")" ]; then
    echo "  frames logged differ from the frames sent (< logged, > sent):"
    diff <(echo "$got") "$want" | sed 's/^/  | /'
    return 1
  fi
}

if [ "${1:-}" = --verify-host ]; then
  dir=${2:?--verify-host needs the out folder}
  log=$dir/$LOG_NAME
  if [ -s "$log" ]; then ok "the VM's candump log is visible on the host: $log"; else bad "no $log on the host"; finish; fi
  want=$(mktemp); trap 'rm -f "$want"' EXIT
  # The FD frame is in the log when the VM's vcan0 had MTU 72; the host cannot tell: accept both.
  printf '%s\n' "${CLASSIC_FRAMES[@]}" > "$want"
  grep -q '##' "$log" && echo "$FD_FRAME" >> "$want"
  if out=$(check_log "$log" "$want"); then ok "host copy of the log holds the frames sent"; else bad "host copy of the log"; echo "$out"; fi
  finish
fi

if [ "${WHEELLOAD_VM:-}" != 1 ]; then
  echo "smoke.sh: run this inside the VM: tests/vcan/run-in-vm.sh -- tests/vcan/smoke.sh" >&2
  exit 2
fi
OUT=${WHEELLOAD_VM_OUT:?}
rm -f "$OUT/$LOG_NAME"   # never let vcan_smoke_host see a previous run's log

missing=
for t in candump:can-utils cansend:can-utils ip:iproute2 /usr/bin/python3:python3; do
  command -v "${t%%:*}" >/dev/null 2>&1 || missing="$missing ${t#*:}"
done
if [ -n "$missing" ]; then
  echo "smoke.sh: missing host tools; install the Debian packages:$missing (tests/vcan/install-deps.sh)" >&2
  exit 2
fi

# 1. vcan0 and vcan1 are vcan devices.
for dev in vcan0 vcan1; do
  if details=$(ip -details link show "$dev" 2>&1) && grep -qE '^ +vcan( |$)' <<<"$details" &&
     grep -q 'link/can' <<<"$details"; then
    ok "$dev is a vcan device (mtu $(cat "/sys/class/net/$dev/mtu"))"
  else
    bad "$dev is not a vcan device:"; echo "$details" | sed 's/^/  | /'
  fi
done
if [ "$(cat /sys/class/net/vcan0/operstate 2>/dev/null)" != down ]; then ok "vcan0 is up"; else bad "vcan0 is down"; fi

# 2. candump -l in the writable folder while cansend sends frames.
wait_for_receiver() { # until a CAN_RAW socket is bound on vcan0 (candump is listening)
  for _ in $(seq 1 100); do
    grep -q '^ *vcan0 ' /proc/net/can/rcvlist_all 2>/dev/null && return 0
    sleep 0.1
  done
  return 1
}
work=$(mktemp -d "$OUT/candump.XXXXXX")
(cd "$work" && exec candump -l vcan0) 2>"$work/candump.stderr" &
dump=$!
if wait_for_receiver; then ok "candump is listening on vcan0"; else bad "candump did not open vcan0"; fi
want=$(mktemp)
expected_frames > "$want"
sent=0
while read -r frame; do
  if cansend vcan0 "$frame"; then sent=$((sent + 1)); else bad "cansend vcan0 $frame"; fi
done < "$want"
sleep 0.3
kill -INT "$dump"; wait "$dump"
logs=("$work"/candump-*.log)
if [ ${#logs[@]} -eq 1 ] && [ -f "${logs[0]}" ]; then
  mv "${logs[0]}" "$OUT/$LOG_NAME"
  ok "candump -l wrote $(wc -l < "$OUT/$LOG_NAME") lines for $sent frames sent"
  if out=$(check_log "$OUT/$LOG_NAME" "$want"); then ok "the log holds the frames sent, in candump -l format"
  else bad "candump log contents"; echo "$out"; fi
  sed 's/^/  | /' "$OUT/$LOG_NAME"
else
  bad "candump -l wrote no log file in $work"; cat "$work/candump.stderr"
fi
rm -rf "$work"

# 3. Debian's python3: AF_CAN, python-can's SocketCAN bus and log reader.
if ver=$(/usr/bin/python3 -c 'import can; print(can.__version__)' 2>"$OUT/python-import.err"); then
  ok "/usr/bin/python3 -c 'import can' (python-can $ver)"
else
  bad "/usr/bin/python3 cannot import can (install python3-can):"; sed 's/^/  | /' "$OUT/python-import.err"
fi
rm -f "$OUT/python-import.err"

if /usr/bin/python3 - "$OUT/$LOG_NAME" "$want" <<'PY'
import socket, struct, sys
import can

fails = 0
def check(cond, what):
    global fails
    print(("  ok   - " if cond else "  FAIL - ") + what)
    fails += 0 if cond else 1

# Raw socket.AF_CAN
s = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
s.bind(("vcan0",))
r = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
r.bind(("vcan0",))
r.settimeout(5)
frame = struct.pack("=IB3x8s", 0x18FEEA17 | socket.CAN_EFF_FLAG, 8, bytes(range(1, 9)))
s.send(frame)
can_id, dlc, data = struct.unpack("=IB3x8s", r.recv(16))
check(can_id == 0x18FEEA17 | socket.CAN_EFF_FLAG and data == bytes(range(1, 9)),
      "socket.AF_CAN raw send/recv on vcan0")
s.close(); r.close()

# python-can SocketCAN bus
tx = can.Bus(interface="socketcan", channel="vcan0")
rx = can.Bus(interface="socketcan", channel="vcan0",
             can_filters=[{"can_id": 0xFEF100, "can_mask": 0x3FFFF00, "extended": True}])
tx.send(can.Message(arbitration_id=0x18FEEA17, is_extended_id=True, data=[1, 2, 3, 4, 5, 6, 7, 8]))
tx.send(can.Message(arbitration_id=0x18FEF10B, is_extended_id=True, data=[0xFF, 0x00, 0xA0, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF]))
m = rx.recv(timeout=5)
check(m is not None and m.arbitration_id == 0x18FEF10B and m.is_extended_id and bytes(m.data) == bytes([0xFF, 0, 0xA0, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF])
      and m.channel == "vcan0",
      "python-can socketcan send/recv on vcan0 with a J1939 PGN filter (got %r)" % (m,))
check(rx.recv(timeout=0.2) is None, "python-can filter dropped the other PGN")
tx.shutdown(); rx.shutdown()

# python-can reads candump's log
log, want = sys.argv[1], [l.strip() for l in open(sys.argv[2]) if l.strip()]
try:
    msgs = list(can.CanutilsLogReader(log))
    def fmt(m):
        ident = ("%08X" if m.is_extended_id else "%03X") % m.arbitration_id
        if m.is_fd:
            return ident + "##" + "%X" % (1 if m.bitrate_switch else 0) + bytes(m.data).hex().upper()
        return ident + ("#R" if m.is_remote_frame else "#" + bytes(m.data).hex().upper())
    got = [fmt(m) for m in msgs]
    check(got == want, "can.CanutilsLogReader reads the candump log back (%d frames)" % len(got))
    if got != want:
        print("  got  %s\n  want %s" % (got, want))
except Exception as e:  # noqa
    check(False, "can.CanutilsLogReader: %r" % e)
sys.exit(1 if fails else 0)
PY
then ok "python checks (AF_CAN, python-can bus, log reader)"; else bad "python checks"; fi
rm -f "$want"

finish
