#!/usr/bin/env bash
# Command-line behaviour of wheelload-ecu that needs no CAN interface: the number rule, the exit
# codes and --version (docs/tools.md). Its behaviour on a bus is tested in the VM (tests/vcan).
# Usage: ecu_cli.sh ECU_BINARY
set -uo pipefail
ecu="$1"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# GIVEN values that used to mean "never stop" or undefined behaviour WHEN given THEN a one-line
# usage error naming the option, exit 2, before any interface is opened.
for bad in "--duration -5" "--exit-when-idle -1" "--stuck-timeout-ms nan" "--stuck-timeout-ms 1e300" \
           "--duration 0x10" "--duration NaN" "--rate-hz inf" "--rate-hz 10" "--start-offset-mm 5mm"; do
  read -r opt val <<< "$bad"
  "$ecu" --can vcan0 "$opt" "$val" > "$work/out" 2> "$work/err"
  rc=$?
  [ $rc -eq 2 ] || fail "$bad: exit status $rc, expected 2 ($(cat "$work/err"))"
  grep -q -- "^wheelload-ecu: $opt: " "$work/err" || fail "$bad: message does not name $opt: $(cat "$work/err")"
  [ "$(wc -l < "$work/err")" -eq 1 ] || fail "$bad: not one line: $(cat "$work/err")"
done
"$ecu" --can vcan0 --stats-json "$work" 2> "$work/err"
[ $? -eq 2 ] || fail "--stats-json naming a folder: not a usage error"
grep -q "is a folder" "$work/err" || fail "--stats-json folder message: $(cat "$work/err")"
"$ecu" --version > "$work/v" || fail "--version failed"
grep -qE '^wheelload-ecu [0-9]+\.[0-9]+\.[0-9]+ \(.+\)$' "$work/v" || fail "--version: $(cat "$work/v")"
"$ecu" --help | grep -q "Exit status: 0 done" || fail "--help lacks the exit codes"
# An interface that cannot be opened is an I/O error (4), named. (This machine's kernel has no
# CAN at all; on one with CAN the name does not exist.)
"$ecu" --can wl-no-such-if0 --duration 0.1 2> "$work/err"
rc=$?
[ $rc -eq 4 ] || fail "an interface that cannot be opened: exit status $rc, expected 4 ($(cat "$work/err"))"
grep -q -- "--can wl-no-such-if0" "$work/err" || fail "the interface is not named: $(cat "$work/err")"
echo "PASS: wheelload-ecu refuses bad numbers, names the option, and uses the exit codes"
