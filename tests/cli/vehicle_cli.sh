#!/bin/sh
# wheelload-vehicle as a user runs it: the record's CRC checked by another implementation
# (python3's zlib), the committed MCU record current, bad files with their exit codes.
#   vehicle_cli.sh WHEELLOAD_VEHICLE SOURCE_DIR CASE
set -u
tool=$1 src=$2 case=$3
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
cd "$src" || exit 1
case $case in
  crc-is-zlibs)
    for f in vehicles/*.json; do
      "$tool" record "$f" -o "$tmp/r.bin" || fail "record $f"
      python3 - "$tmp/r.bin" <<'PY' || fail "CRC of $f"
import sys, zlib
d = open(sys.argv[1], "rb").read()
assert d[:4] == b"WLVD", d[:4]
assert int.from_bytes(d[6:8], "little") == len(d), "length field"
crc = int.from_bytes(d[-4:], "little")
assert zlib.crc32(d[:-4]) == crc, (hex(zlib.crc32(d[:-4])), hex(crc))
PY
    done ;;
  mcu-record-current)
    # ports/mcu/reference_calibration.inc is the tool's output for vehicles/reference.json
    # (regenerate: cmake --build build --target reference-calibration).
    "$tool" c-array vehicles/reference.json -o "$tmp/r.inc" || fail "c-array"
    cmp "$tmp/r.inc" ports/mcu/reference_calibration.inc || fail "ports/mcu/reference_calibration.inc is not current"
    ;;
  check)
    out=$("$tool" check vehicles/6x4-tanker.json) || fail "check exit $?"
    echo "$out" | grep -q "static axle loads" || fail "no axle loads: $out" ;;
  bad-file)
    sed 's/"spring_rate_N_per_m": 2052000.0/"spring_rate_N_per_m": -1/' vehicles/reference.json > "$tmp/bad.json"
    err=$("$tool" check "$tmp/bad.json" 2>&1 >/dev/null); rc=$?
    [ $rc -eq 3 ] || fail "exit $rc, want 3"
    echo "$err" | grep -q "^wheelload-vehicle: $tmp/bad.json: /axle_groups/1/spring_rate_N_per_m: must be a number" || fail "message: $err"
    [ "$(echo "$err" | wc -l)" -eq 1 ] || fail "not one line: $err"
    "$tool" check "$tmp/none.json" 2>/dev/null; rc=$?
    [ $rc -eq 4 ] || fail "missing file: exit $rc, want 4"
    "$tool" record vehicles/reference.json -o vehicles/reference.json 2>/dev/null; rc=$?
    [ $rc -eq 2 ] || fail "output over the input: exit $rc, want 2"
    ;;
  *) fail "unknown case $case" ;;
esac
