#!/usr/bin/python3
"""dbc_decode.py: decode a candump -l log with a DBC file, matching J1939 frames by PGN.

A small DBC reader of our own (cantools is not packaged in Debian 12) for Debian's
/usr/bin/python3 with python3-can (apt-get install -y python3-can). It reads BO_ and SG_
lines and ignores the rest of the file. Extended frames are matched on their PGN, never on
the whole identifier: the DBC's identifier carries a default source address, and a node
configured to another address still decodes (tools that match exact ids break; see
docs and facts.md section 3). The source address is reported as data.

Raw values are classified as J1939 does for their width (16 bit: 0xFF00-0xFFFF not
available, 0xFE00-0xFEFF error, 0xFB00-0xFDFF reserved; 8 bit: 0xFF, 0xFE, 0xFB-0xFD;
2 bit: 3, 2), and a valid-looking value outside the DBC's [min|max] (by more than half a
scale step) as out of range, exactly as the C++ codec (codec.hpp) does.

Usage:
  dbc_decode.py --dbc wheelload.dbc --log bus.log [--csv out.csv] [--summary] [--strict]
                [--expect values.csv]

  (no --csv, no --summary)  prints one line per frame with its decoded signals
  --csv FILE      writes one row per decoded signal (frame, timestamp, id, pgn, source, ...)
  --summary       prints per message: frames, source addresses, per signal range and codes
  --strict        exits 1 on the first frame it cannot decode (unknown PGN, short data, ...)
  --expect FILE   checks the decoded values against a CSV written by encode_samples (tests)
"""

import argparse
import csv
import io
import math
import re
import signal
import sys

EXIT_USAGE = 2

# ----------------------------------------------------------------------------------------
# DBC


class Signal:
    __slots__ = ("name", "start", "length", "little_endian", "signed", "scale", "offset", "minimum",
                 "maximum", "unit")

    def __init__(self, name, start, length, little_endian, signed, scale, offset, minimum, maximum, unit):
        self.name = name
        self.start = start
        self.length = length
        self.little_endian = little_endian
        self.signed = signed
        self.scale = scale
        self.offset = offset
        self.minimum = minimum
        self.maximum = maximum
        self.unit = unit

    def bit_positions(self):
        """The frame bit numbers (byte * 8 + bit, bit 0 = LSB) from LSB to MSB of the value."""
        if self.little_endian:
            return list(range(self.start, self.start + self.length))
        # Motorola: start is the MSB; walk towards the LSB in the DBC sawtooth order.
        bits = []
        pos = self.start
        for _ in range(self.length):
            bits.append(pos)
            if pos % 8 == 0:
                pos += 15
            else:
                pos -= 1
        return list(reversed(bits))

    def extract(self, data):
        raw = 0
        for i, pos in enumerate(self.bit_positions()):
            byte = pos // 8
            if byte >= len(data):
                raise ValueError("signal %s needs byte %d, frame has %d" % (self.name, byte, len(data)))
            if (data[byte] >> (pos % 8)) & 1:
                raw |= 1 << i
        return raw


class Message:
    __slots__ = ("frame_id", "extended", "name", "dlc", "sender", "signals")

    def __init__(self, frame_id, extended, name, dlc, sender):
        self.frame_id = frame_id
        self.extended = extended
        self.name = name
        self.dlc = dlc
        self.sender = sender
        self.signals = []


_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_BO = re.compile(r"^BO_\s+(\d+)\s+(\w+)\s*:\s*(\d+)\s+(\w+)")
_SG = re.compile(r"^SG_\s+(\w+)\s*(\w+)?\s*:\s*(\d+)\|(\d+)@([01])([+-])\s*\(\s*(" + _NUM + r")\s*,\s*(" + _NUM +
                 r")\s*\)\s*\[\s*(" + _NUM + r")\s*\|\s*(" + _NUM + r")\s*\]\s*\"([^\"]*)\"")


def pgn_of(can_id):
    """J1939 PGN of a 29-bit identifier; the PS byte (destination) is cleared for PDU1."""
    pgn = (can_id >> 8) & 0x3FFFF
    if ((pgn >> 8) & 0xFF) < 240:
        pgn &= 0x3FF00
    return pgn


def load_dbc(path):
    """Returns (messages by PGN for extended ids, messages by exact id for standard ids)."""
    by_pgn = {}
    by_std_id = {}
    current = None
    with open(path, encoding="latin-1") as f:
        for lineno, line in enumerate(f, 1):
            text = line.strip()
            if text.startswith("BO_ "):
                m = _BO.match(text)
                if not m:
                    raise SystemExit("%s:%d: cannot parse message line: %s" % (path, lineno, text))
                dbc_id = int(m.group(1))
                extended = bool(dbc_id & 0x80000000)
                frame_id = dbc_id & 0x1FFFFFFF
                if not extended and frame_id > 0x7FF:
                    raise SystemExit("%s:%d: standard id 0x%X does not fit 11 bits" % (path, lineno, frame_id))
                if m.group(2) == "VECTOR__INDEPENDENT_SIG_MSG":
                    current = None  # CANdb++'s holder of signals not in any message
                    continue
                current = Message(frame_id, extended, m.group(2), int(m.group(3)), m.group(4))
                table, key = (by_pgn, pgn_of(frame_id)) if extended else (by_std_id, frame_id)
                if key in table:
                    raise SystemExit("%s:%d: %s has the same %s as %s" % (
                        path, lineno, current.name, "PGN" if extended else "id", table[key].name))
                table[key] = current
            elif text.startswith("SG_ "):
                if current is None:
                    continue
                m = _SG.match(text)
                if not m:
                    raise SystemExit("%s:%d: cannot parse signal line: %s" % (path, lineno, text))
                name, mux, start, length, order, sign, scale, offset, lo, hi, unit = m.groups()
                if mux:
                    raise SystemExit("%s:%d: multiplexed signal %s is not supported" % (path, lineno, name))
                current.signals.append(Signal(name, int(start), int(length), order == "1", sign == "-",
                                              float(scale), float(offset), float(lo), float(hi), unit))
            elif text and not text.startswith("SG_"):
                # Everything else (CM_, BA_, VAL_, NS_, ...) ends the signal list of a message.
                current = None
    return by_pgn, by_std_id


# ----------------------------------------------------------------------------------------
# Decoding

VALID, NOT_AVAILABLE, ERROR, RESERVED, OUT_OF_RANGE = "valid", "not_available", "error", "reserved", "out_of_range"


def classify_raw(raw, bits):
    """The J1939 meaning of a raw unsigned value by its field width (codec.hpp's classify_raw)."""
    if bits == 2:
        return NOT_AVAILABLE if raw == 3 else (ERROR if raw == 2 else VALID)
    if bits == 8:
        if raw == 0xFF:
            return NOT_AVAILABLE
        if raw == 0xFE:
            return ERROR
        return VALID if raw <= 0xFA else RESERVED
    if bits == 16:
        if raw >= 0xFF00:
            return NOT_AVAILABLE
        if raw >= 0xFE00:
            return ERROR
        return VALID if raw <= 0xFAFF else RESERVED
    return VALID


def decode_signal(sig, data):
    """(raw, value or None, status)."""
    raw = sig.extract(data)
    if not sig.signed:
        state = classify_raw(raw, sig.length)
        if state != VALID:
            return raw, None, state
        value_raw = raw
    else:
        value_raw = raw - (1 << sig.length) if raw & (1 << (sig.length - 1)) else raw
    value = value_raw * sig.scale + sig.offset
    if not (sig.minimum == 0.0 and sig.maximum == 0.0):  # [0|0]: no range given
        slack = 0.5 * sig.scale
        if value < sig.minimum - slack or value > sig.maximum + slack:
            return raw, None, OUT_OF_RANGE
    return raw, value, VALID


class Undecodable(Exception):
    pass


def find_message(db, frame):
    by_pgn, by_std_id = db
    if frame.is_error_frame:
        raise Undecodable("error frame")
    if frame.is_remote_frame:
        raise Undecodable("remote frame")
    if frame.is_extended_id:
        msg = by_pgn.get(pgn_of(frame.arbitration_id))
        if msg is None:
            raise Undecodable("no message with PGN 0x%05X in the DBC" % pgn_of(frame.arbitration_id))
    else:
        msg = by_std_id.get(frame.arbitration_id)
        if msg is None:
            raise Undecodable("no message with standard id 0x%03X in the DBC" % frame.arbitration_id)
    if len(frame.data) < msg.dlc:
        raise Undecodable("%s needs %d data bytes, frame has %d" % (msg.name, msg.dlc, len(frame.data)))
    return msg


def decode_frame(db, frame):
    """(message, [(signal, raw, value, status)])."""
    msg = find_message(db, frame)
    return msg, [(sig,) + decode_signal(sig, frame.data) for sig in msg.signals]


def format_id(frame):
    return ("%08X" if frame.is_extended_id else "%03X") % frame.arbitration_id


def format_value(sig, value, status):
    if status != VALID:
        return status.upper() if status != NOT_AVAILABLE else "NA"
    text = "%.10g" % value
    return text + (" " + sig.unit if sig.unit else "")


# ----------------------------------------------------------------------------------------
# Log reading


def read_log(path):
    """Frames of a candump -l log. Lines not starting with '(' are skipped (as canplayer does)."""
    try:
        import can  # python3-can
    except ImportError:
        raise SystemExit("dbc_decode.py: python-can is missing. Run with Debian's /usr/bin/python3 after "
                         "apt-get install -y python3-can")
    with open(path, encoding="ascii", errors="replace") as f:
        lines = [ln for ln in f if ln.lstrip().startswith("(")]
    reader = can.CanutilsLogReader(io.StringIO("".join(lines)))
    try:
        for frame in reader:
            yield frame
    except ValueError as e:
        raise SystemExit("dbc_decode.py: %s: malformed candump line (%s)" % (path, e))


# ----------------------------------------------------------------------------------------
# Expected values (tests: the C++ codec's encode_samples writes them)


def check_expected(path, decoded_frames):
    """Compares decoded_frames ({frame index: (frame, msg, [(sig, raw, value, status)])}) with the
    rows of `path`. Returns a list of failure texts."""
    failures = []
    checked = 0
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            checked += 1
            index = int(row["frame"])
            where = "frame %d %s.%s (%s, requested %s)" % (index, row["message"], row["signal"], row["kind"],
                                                           row["requested"])
            entry = decoded_frames.get(index)
            if entry is None:
                failures.append("%s: frame not decoded" % where)
                continue
            frame, msg, results = entry
            if msg.name != row["message"]:
                failures.append("%s: decoded as message %s" % (where, msg.name))
                continue
            found = [r for r in results if r[0].name == row["signal"]]
            if not found:
                failures.append("%s: signal not in the DBC message" % where)
                continue
            sig, raw, value, status = found[0]
            if int(row["codec_raw"]) != raw:
                failures.append("%s: DBC extracts raw %d, the codec wrote %s" % (where, raw, row["codec_raw"]))
            if (OUT_OF_RANGE if status == RESERVED else status) != row["codec_status"]:
                failures.append("%s: DBC decodes %s, the codec decodes %s" % (where, status, row["codec_status"]))
            # When the DBC decoder and the codec agree but not with the requested value, the
            # value did not survive the codec's encoding (a table or codec problem, not the DBC's).
            same = "" if (OUT_OF_RANGE if status == RESERVED else status) != row["codec_status"] else \
                " (the codec decodes the same: the value did not survive encoding)"
            if status != row["expected_status"]:
                failures.append("%s: decoded %s (raw 0x%X), expected %s%s" % (
                    where, status, raw, row["expected_status"], same))
                continue
            if status != VALID:
                continue
            requested = float(row["requested"])
            codec_value = float(row["codec_value"])
            half_step = 0.5 * sig.scale
            codec_agrees = abs(value - codec_value) <= 1e-9 * max(1.0, abs(codec_value))
            if not codec_agrees:
                failures.append("%s: DBC decodes %r, the codec %r" % (where, value, codec_value))
            if abs(value - requested) > half_step * (1 + 1e-9) + 1e-12 * max(1.0, abs(requested)):
                failures.append("%s: decoded %r (raw %d), off by %.6g, more than half a step (%g)%s" % (
                    where, value, raw, value - requested, half_step, same if codec_agrees else ""))
    if checked == 0:
        failures.append("%s holds no expected values" % path)
    return checked, failures


# ----------------------------------------------------------------------------------------


def main(argv=None):
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)  # quiet exit when piped into head
    ap = argparse.ArgumentParser(description="Decode a candump -l log with a DBC, matching J1939 frames by PGN.")
    ap.add_argument("--dbc", required=True, help="the DBC file")
    ap.add_argument("--log", required=True, help="a candump -l log")
    ap.add_argument("--csv", help="write one row per decoded signal to this CSV file")
    ap.add_argument("--summary", action="store_true", help="print per-message statistics")
    ap.add_argument("--strict", action="store_true", help="exit 1 on a frame that cannot be decoded")
    ap.add_argument("--expect", help="check decoded values against this CSV (encode_samples)")
    args = ap.parse_args(argv)

    try:
        db = load_dbc(args.dbc)
    except OSError as e:
        print("dbc_decode.py: cannot read the DBC: %s" % e, file=sys.stderr)
        return EXIT_USAGE
    if not db[0] and not db[1]:
        print("dbc_decode.py: %s defines no messages" % args.dbc, file=sys.stderr)
        return 1

    print_frames = not args.csv and not args.summary and not args.expect
    csv_file = None
    writer = None
    if args.csv:
        csv_file = open(args.csv, "w", newline="")
        writer = csv.writer(csv_file, lineterminator="\n")
        writer.writerow(["frame", "timestamp", "channel", "id", "pgn", "source", "priority", "message", "signal",
                         "raw", "value", "unit", "status"])

    stats = {}  # message name -> dict
    undecodable = 0
    decoded_frames = {}
    total = 0
    try:
        frames = read_log(args.log)
        for index, frame in enumerate(frames):
            total += 1
            try:
                msg, results = decode_frame(db, frame)
            except Undecodable as e:
                undecodable += 1
                text = "frame %d (%.6f %s %s#%s): cannot decode: %s" % (
                    index, frame.timestamp, frame.channel, format_id(frame),
                    bytes(frame.data or b"").hex().upper(), e)
                if args.strict:
                    print("dbc_decode.py: " + text, file=sys.stderr)
                    return 1
                if print_frames:
                    print(text)
                continue
            decoded_frames[index] = (frame, msg, results)
            source = frame.arbitration_id & 0xFF if frame.is_extended_id else None
            if print_frames:
                parts = ["%s=%s" % (sig.name, format_value(sig, value, status)) for sig, raw, value, status in results]
                sa = " SA=0x%02X" % source if source is not None else ""
                print("%.6f %s %s %s%s  %s" % (frame.timestamp, frame.channel, format_id(frame), msg.name, sa,
                                               "  ".join(parts)))
            if writer:
                for sig, raw, value, status in results:
                    writer.writerow([index, "%.6f" % frame.timestamp, frame.channel, format_id(frame),
                                     "0x%05X" % pgn_of(frame.arbitration_id) if frame.is_extended_id else "",
                                     "0x%02X" % source if source is not None else "",
                                     (frame.arbitration_id >> 26) & 7 if frame.is_extended_id else "",
                                     msg.name, sig.name, raw, repr(value) if value is not None else "", sig.unit,
                                     status])
            st = stats.setdefault(msg.name, {"frames": 0, "sources": set(), "signals": {}})
            st["frames"] += 1
            if source is not None:
                st["sources"].add(source)
            for sig, raw, value, status in results:
                s = st["signals"].setdefault(sig.name, {"min": math.inf, "max": -math.inf, "unit": sig.unit})
                s[status] = s.get(status, 0) + 1
                if value is not None:
                    s["min"] = min(s["min"], value)
                    s["max"] = max(s["max"], value)
    finally:
        if csv_file:
            csv_file.close()

    if args.summary:
        print("%d frames, %d decoded, %d not decoded" % (total, total - undecodable, undecodable))
        for name, st in stats.items():
            sources = ", ".join("0x%02X" % s for s in sorted(st["sources"])) or "-"
            print("%s: %d frames, source addresses %s" % (name, st["frames"], sources))
            for sname, s in st["signals"].items():
                counts = ", ".join("%s %d" % (k, s[k]) for k in (NOT_AVAILABLE, ERROR, RESERVED, OUT_OF_RANGE)
                                   if s.get(k))
                rng = ("%.10g .. %.10g %s" % (s["min"], s["max"], s["unit"])).rstrip() if s.get(VALID) else "no value"
                print("  %-28s valid %d, %s%s" % (sname, s.get(VALID, 0), rng, "; " + counts if counts else ""))

    if args.expect:
        checked, failures = check_expected(args.expect, decoded_frames)
        if undecodable:
            failures.append("%d frames of the log could not be decoded" % undecodable)
        if failures:
            for text in failures[:50]:
                print("MISMATCH " + text, file=sys.stderr)
            if len(failures) > 50:
                print("... and %d more" % (len(failures) - 50), file=sys.stderr)
            print("dbc_decode.py: %d problems in %d expected values (DBC %s, log %s)" % (
                len(failures), checked, args.dbc, args.log), file=sys.stderr)
            return 1
        print("dbc_decode.py: all %d expected values of %d frames agree (DBC %s)" % (checked, total, args.dbc))
    return 0


if __name__ == "__main__":
    sys.exit(main())
