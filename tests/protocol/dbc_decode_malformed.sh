#!/usr/bin/env bash
# dbc_decode.py on malformed candump -l lines (test protocol_dbc_decode_malformed): every one gets
# one line on stderr naming the file, the line number and the fault, with the line quoted (cut at
# 200 bytes, non-printables escaped), never a traceback. --strict: exit status 1 at the first one;
# without it the line is counted and skipped and the good frames still decode.
# Usage: dbc_decode_malformed.sh PYTHON DBC_DECODE DBC OUT_DIR
set -uo pipefail
py="$1"; decode="$2"; dbc="$3"; out="$4"
rm -rf "$out"; mkdir -p "$out"
fail() { echo "FAIL: $*" >&2; exit 1; }
good='(1700000000.000000) vcan0 18FEF100#FF0050FFFFFFFFFF'
long="(1700000000.000000) vcan0 18FEF100#$(printf 'AB%.0s' $(seq 150))"
n=0
# check LINE EXPECTED_MESSAGE (fixed text after "bad.log:3: ")
check() {
  local line="$1" want="$2"
  n=$((n + 1))
  local log="$out/bad$n.log"
  { printf '%s\n' "# a comment" "$good"; printf '%s\n' "$line"; printf '%s\n' "$good"; } > "$log"
  "$py" "$decode" --dbc "$dbc" --log "$log" --summary --strict > "$out/out$n.txt" 2> "$out/err$n.txt"
  local rc=$?
  grep -q Traceback "$out/err$n.txt" && fail "traceback on '$line': $(cat "$out/err$n.txt")"
  [ $rc -eq 1 ] || fail "--strict: exit status $rc on '$line' (expected 1): $(cat "$out/err$n.txt")"
  grep -qF "dbc_decode.py: $log:3: $want" "$out/err$n.txt" || fail "--strict on '$line': $(cat "$out/err$n.txt"), expected '$log:3: $want'"
  [ "$(wc -l < "$out/err$n.txt")" -eq 1 ] || fail "more than one line on stderr: $(cat "$out/err$n.txt")"
  "$py" "$decode" --dbc "$dbc" --log "$log" --summary > "$out/out$n.txt" 2> "$out/err$n.txt"
  rc=$?
  grep -q Traceback "$out/err$n.txt" && fail "traceback on '$line' (not strict): $(cat "$out/err$n.txt")"
  [ $rc -eq 0 ] || fail "exit status $rc on '$line' without --strict: $(cat "$out/err$n.txt")"
  grep -qF "$log:3: $want" "$out/err$n.txt" || fail "no message for '$line': $(cat "$out/err$n.txt")"
  grep -qF "$log: 1 malformed lines skipped (first at line 3)" "$out/err$n.txt" || fail "no count: $(cat "$out/err$n.txt")"
  grep -qx "2 frames, 2 decoded, 0 not decoded, 1 malformed lines skipped" "$out/out$n.txt" \
    || fail "summary for '$line': $(head -1 "$out/out$n.txt")"
}
check '(1.0) vcan0 0CFF102F##' "bad CAN FD frame '0CFF102F##': ## must be followed by one hex flags digit: '(1.0) vcan0 0CFF102F##'"
check '(1.0) vcan0 0CFF102F##1000102030405060708' "bad CAN FD frame '0CFF102F##1000102030405060708': 9 bytes is not a CAN FD length"
check '(1.0) vcan0 0CFF102F#0102G3' "bad data '0102G3': 'G' is not a hex digit"
check '(1.0) vcan0 123#001' "bad data '001': odd number of hex digits"
check '(1.0) vcan0 123#00112233445566778899' "bad data '00112233445566778899': 10 bytes, a classic CAN frame holds at most 8"
check '(1.0) vcan0 12345678901#00' "bad id '12345678901': more than 8 hex digits"
check '(1.0) vcan0 800#00' "bad id '800': a standard (1-3 digit) id is at most 7FF"
check '(1.0) vcan0 123#R9' "bad remote frame '123#R9': R may only be followed by one DLC digit 0-8"
check '(1.0) vcan0 123' "bad frame '123': no '#' after the id"
check '(1.0) vcan0' "no frame after interface 'vcan0'"
check '(1.0)' "no interface name after the timestamp"
check '(abc) vcan0 123#00' "bad timestamp '(abc)': expected (seconds.microseconds)"
check '(1.0 vcan0 123#00' "bad timestamp '(1.0': expected (seconds.microseconds)"
check '(1.0) vcan0 123#00 X' "unexpected text 'X' after the frame"
check $'(1.0) vcan0 123#00\x01' "bad data '00\\x01': '\\x01' is not a hex digit: '(1.0) vcan0 123#00\\x01'"
check $'(1.0) vcan0 123#00\t\x01' "unexpected text '\\x01' after the frame"
check $'(1.0) vcan0 123#00\xff' "not a candump line: a byte that is not ASCII: '(1.0) vcan0 123#00\\xff'"
check "$long" "bad data '"
grep -qF "... (335 bytes)" "$out/err$n.txt" || fail "a 335-byte line is not cut: $(cat "$out/err$n.txt")"
[ "$(wc -c < "$out/err$n.txt")" -lt 900 ] || fail "the long line floods stderr"
# A last line without its newline was cut off mid-write.
{ printf '%s\n' "$good"; printf '%s' "$good"; } > "$out/cut.log"
"$py" "$decode" --dbc "$dbc" --log "$out/cut.log" --summary --strict > /dev/null 2> "$out/cut.err"
[ $? -eq 1 ] || fail "--strict accepted a truncated last line"
grep -qF "cut.log:2: truncated last line (no newline at the end of the file)" "$out/cut.err" || fail "cut: $(cat "$out/cut.err")"
# More than 20 malformed lines: 20 shown, then counted.
{ for i in $(seq 30); do printf '(1.0) vcan0 123#0\n'; done; printf '%s\n' "$good"; } > "$out/many.log"
"$py" "$decode" --dbc "$dbc" --log "$out/many.log" --summary > "$out/many.txt" 2> "$out/many.err" || fail "many: exit status $?"
[ "$(grep -c 'odd number of hex digits' "$out/many.err")" -eq 20 ] || fail "many: $(head -3 "$out/many.err")"
grep -qF "many.log: 30 malformed lines skipped (first at line 1)" "$out/many.err" || fail "many: $(tail -2 "$out/many.err")"
echo "$n malformed lines, a truncated last line and 30 bad lines: each named with file and line, no traceback"
