#!/usr/bin/python3
"""dbc_decode.py: decode a candump -l log with a DBC file, J1939 frames matched by PGN.

The DBC is read, and frames are matched and unpacked, by canmatrix (Debian python3-canmatrix,
for Debian's /usr/bin/python3: apt-get install -y python3-canmatrix). canmatrix 0.9.5 matches a
29-bit frame of a DBC whose ProtocolType is J1939 on its PGN when no message has the exact
identifier (CanMatrix.decode falls back to frame_by_pgn), so a node configured to another
source address still decodes. canmatrix issue #335 is cited for lacking PGN matching; the
installed version (Debian 12's 0.9.5~github-3) has it, as protocol_dbc_decode_reports_unknown
shows (a CCVS from source 0x17 decodes).

What this script does itself, because canmatrix does not:
  - reading the log: canmatrix reads no logs, and python-can's CanutilsLogReader takes
    malformed lines without a word or dies on them ("123#001" becomes 00 01, an 11-digit id is
    cut to 8, "0CFF102F##" raises IndexError), none with a line number. read_log() checks every
    line against the candump -l format (as can-utils writes it) and names the file, the line
    and what is wrong;
  - J1939 value meanings: canmatrix returns raw * factor + offset for every raw value (0xFFFF
    of a load is 327675 N). Raw values are classified as J1939 does for their width (16 bit:
    0xFF00-0xFFFF not available, 0xFE00-0xFEFF error, 0xFB00-0xFDFF reserved; 8 bit: 0xFF,
    0xFE, 0xFB-0xFD; 9..15 bit (10 bit: 0x3FF, 0x3FE, 0x3FD), the protocol's own codes (j1939.hpp); 2 bit:
    3, 2), and a valid-looking value outside the DBC's [min|max] (by
    more than half a scale step) as out of range, exactly as the C++ codec (codec.hpp) does;
  - reporting: the source address as data, per-message summaries, --expect for the tests.

Usage:
  dbc_decode.py --dbc wheelload.dbc --log bus.log [--csv out.csv] [--summary] [--strict]
                [--expect values.csv]

  (no --csv, no --summary)  prints one line per frame with its decoded signals
  --csv FILE      writes one row per decoded signal (frame, timestamp, id, pgn, source, ...)
  --summary       prints per message: frames, source addresses, per signal range and codes
  --strict        exits 1 at the first malformed line or frame it cannot decode (unknown PGN,
                  short data, ...); without it those are reported, counted and skipped
  --expect FILE   checks the decoded values against a CSV written by encode_samples (tests)
"""

import argparse
import csv
import logging
import math
import re
import signal
import sys

EXIT_USAGE = 2
TOOL = "dbc_decode.py"


def import_canmatrix():
    # canmatrix names, on import, every optional format it cannot load (xls, ldf, ...) as a
    # warning: noise for a DBC reader.
    logging.getLogger("canmatrix").setLevel(logging.ERROR)
    try:
        import canmatrix
        import canmatrix.formats
    except ImportError:
        raise SystemExit("%s: canmatrix is missing. Run with Debian's /usr/bin/python3 after "
                         "apt-get install -y python3-canmatrix" % TOOL)
    return canmatrix


# ----------------------------------------------------------------------------------------
# Bad input is quoted as wheelload/common/text.hpp's printable_excerpt does.


def printable_excerpt(data, max_bytes=200):
    """At most max_bytes of `data` (bytes), non-printable bytes as \\xHH, and the length after a cut."""
    out = []
    for c in data[:max_bytes]:
        if c == 0x09:
            out.append("\\t")
        elif c == 0x0D:
            out.append("\\r")
        elif c == 0x5C:
            out.append("\\\\")
        elif 0x20 <= c < 0x7F:
            out.append(chr(c))
        else:
            out.append("\\x%02x" % c)
    if len(data) > max_bytes:
        out.append("... (%d bytes)" % len(data))
    return "".join(out)


# ----------------------------------------------------------------------------------------
# DBC (canmatrix)


class Signal:
    """What the decoder needs of a canmatrix signal, as plain numbers."""
    __slots__ = ("name", "start", "length", "little_endian", "signed", "scale", "offset", "minimum",
                 "maximum", "unit")

    def __init__(self, cm_signal):
        self.name = cm_signal.name
        self.start = int(cm_signal.start_bit)
        self.length = int(cm_signal.size)
        self.little_endian = bool(cm_signal.is_little_endian)
        self.signed = bool(cm_signal.is_signed)
        self.scale = float(cm_signal.factor)
        self.offset = float(cm_signal.offset)
        self.minimum = float(cm_signal.min)
        self.maximum = float(cm_signal.max)
        self.unit = cm_signal.unit or ""


class Message:
    __slots__ = ("frame_id", "extended", "name", "dlc", "sender", "signals", "cm_frame")

    def __init__(self, cm_frame):
        self.cm_frame = cm_frame
        self.frame_id = cm_frame.arbitration_id.id
        self.extended = bool(cm_frame.arbitration_id.extended)
        self.name = cm_frame.name
        self.dlc = int(cm_frame.size)
        self.sender = cm_frame.transmitters[0] if cm_frame.transmitters else ""
        self.signals = [Signal(s) for s in cm_frame.signals]


class Database:
    """A canmatrix CanMatrix and our views of its messages (by canmatrix frame name)."""

    def __init__(self, path, matrix, canmatrix):
        self.path = path
        self.matrix = matrix
        self.canmatrix = canmatrix
        self.j1939 = bool(matrix.contains_j1939)
        self.messages = {f.name: Message(f) for f in matrix.frames}


def pgn_of(can_id):
    """J1939 PGN of a 29-bit identifier; the PS byte (destination) is cleared for PDU1."""
    pgn = (can_id >> 8) & 0x3FFFF
    if ((pgn >> 8) & 0xFF) < 240:
        pgn &= 0x3FF00
    return pgn


def load_dbc(path):
    """The DBC at `path`, read by canmatrix. SystemExit with a one-line reason when it cannot be used."""
    canmatrix = import_canmatrix()
    try:
        with open(path, "rb"):
            pass
        matrix = canmatrix.formats.loadp_flat(path)
    except OSError as e:
        raise SystemExit("%s: cannot read the DBC %s: %s" % (TOOL, path, e.strerror or e))
    except Exception as e:  # canmatrix's parser raises whatever its grammar hits
        raise SystemExit("%s: %s: canmatrix cannot read it as a DBC: %s" % (TOOL, path, e))
    if matrix is None:
        raise SystemExit("%s: %s: canmatrix cannot read it as a DBC" % (TOOL, path))
    db = Database(path, matrix, canmatrix)
    # Two messages with one PGN would make PGN matching ambiguous (canmatrix takes the first).
    seen = {}
    for msg in db.messages.values():
        if msg.extended and db.j1939:
            key = ("PGN 0x%05X" % pgn_of(msg.frame_id))
        else:
            key = ("id 0x%X" % msg.frame_id)
        if key in seen:
            raise SystemExit("%s: %s: %s has the same %s as %s" % (TOOL, path, msg.name, key, seen[key]))
        seen[key] = msg.name
        if msg.cm_frame.is_multiplexed:
            raise SystemExit("%s: %s: multiplexed message %s is not supported" % (TOOL, path, msg.name))
    return db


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
    if 9 <= bits <= 15:  # the 10-bit codes, for every width from 9 to 15 bits (j1939.hpp)
        ones = (1 << bits) - 1
        if raw == ones:
            return NOT_AVAILABLE
        if raw == ones - 1:
            return ERROR
        return VALID if raw <= ones - 3 else RESERVED
    if bits == 24:
        if raw >= 0xFF0000:
            return NOT_AVAILABLE
        if raw >= 0xFE0000:
            return ERROR
        return VALID if raw <= 0xFAFFFF else RESERVED
    if bits == 3:
        if raw == 7:
            return NOT_AVAILABLE
        if raw == 6:
            return ERROR
        return VALID if raw <= 4 else RESERVED
    return VALID


def judge_signal(sig, raw, phys):
    """(raw, value or None, status) from canmatrix's raw and physical value."""
    if not sig.signed:
        state = classify_raw(raw, sig.length)
        if state != VALID:
            return raw, None, state
    value = float(phys)
    if not (sig.minimum == 0.0 and sig.maximum == 0.0):  # [0|0]: no range given
        slack = 0.5 * sig.scale
        if value < sig.minimum - slack or value > sig.maximum + slack:
            return raw, None, OUT_OF_RANGE
    return raw, value, VALID


class Undecodable(Exception):
    pass


def find_message(db, frame):
    if frame.is_error_frame:
        raise Undecodable("error frame")
    if frame.is_remote_frame:
        raise Undecodable("remote frame")
    cm = db.canmatrix
    aid = cm.ArbitrationId(frame.arbitration_id, extended=frame.is_extended_id)
    # canmatrix's own matching (CanMatrix.decode): the exact identifier, then, for a J1939
    # DBC, the PGN.
    cm_frame = db.matrix.frame_by_id(aid)
    if cm_frame is None and frame.is_extended_id and db.j1939:
        cm_frame = db.matrix.frame_by_pgn(aid.pgn)
        if cm_frame is None:
            raise Undecodable("no message with PGN 0x%05X in the DBC" % aid.pgn)
    if cm_frame is None:
        raise Undecodable("no message with %s id 0x%0*X in the DBC" % (
            "extended" if frame.is_extended_id else "standard", 8 if frame.is_extended_id else 3,
            frame.arbitration_id))
    msg = db.messages[cm_frame.name]
    if len(frame.data) < msg.dlc:
        raise Undecodable("%s needs %d data bytes, frame has %d" % (msg.name, msg.dlc, len(frame.data)))
    return msg


def decode_frame(db, frame):
    """(message, [(signal, raw, value, status)]); values unpacked by canmatrix."""
    msg = find_message(db, frame)
    data = bytes(frame.data[:msg.dlc])
    try:
        decoded = msg.cm_frame.decode(data)
    except Exception as e:
        raise Undecodable("canmatrix cannot unpack it as %s: %s" % (msg.name, e))
    results = []
    for sig in msg.signals:
        d = decoded[sig.name]
        results.append((sig,) + judge_signal(sig, int(d.raw_value), d.phys_value))
    return msg, results


def format_id(frame):
    return ("%08X" if frame.is_extended_id else "%03X") % frame.arbitration_id


def format_value(sig, value, status):
    if status != VALID:
        return status.upper() if status != NOT_AVAILABLE else "NA"
    text = "%.10g" % value
    return text + (" " + sig.unit if sig.unit else "")


# ----------------------------------------------------------------------------------------
# Log reading: the candump -l format as can-utils writes it (lib.c), checked line by line.
#   (SECONDS.FRACTION) INTERFACE FRAME [R|T]
#   FRAME: III#DD..  (1-3 hex digits: standard id <= 7FF; 4-8: extended <= 1FFFFFFF, with
#          20000000 added an error frame), DD.. up to 8 bytes, '.' allowed between bytes,
#          _9.._F after 8 bytes a raw DLC; III#R[0-8] remote; III##F DD.. CAN FD (flags digit
#          F, up to 64 bytes).
# Lines whose first non-blank character is not '(' are comments or blanks, skipped as canplayer
# and wheelload-replay skip them.

_FD_LENGTHS = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64}
_HEX = re.compile(r"[0-9A-Fa-f]+\Z")
_TIMESTAMP = re.compile(r"\((\d+)\.(\d{1,9})\)\Z")


class LogFrame:
    """A frame of a candump log, with the attributes of python-can's Message that we use."""
    __slots__ = ("timestamp", "channel", "arbitration_id", "is_extended_id", "is_error_frame", "is_remote_frame",
                 "is_fd", "data", "dlc", "line_number")

    def __init__(self, **kw):
        for k in self.__slots__:
            setattr(self, k, kw.get(k))


class MalformedLine(Exception):
    """A line that is not in the candump -l format: str() is 'FILE:LINE: what: 'line''."""

    def __init__(self, path, line_number, what, line):
        self.path, self.line_number, self.what, self.line = path, line_number, what, line
        super().__init__("%s:%d: %s: '%s'" % (path, line_number, what, printable_excerpt(line)))


def q(text):
    """A field of a bad line, quoted and escaped for an error message."""
    return "'" + printable_excerpt(text.encode("ascii", "backslashreplace"), 80) + "'"


def _parse_data(text, max_bytes, kind):
    """Bytes of hex pairs with optional '.' between pairs; raises ValueError(why)."""
    digits = []
    for i, c in enumerate(text):
        if c == "." and len(digits) % 2 == 0:
            continue
        if c not in "0123456789abcdefABCDEF":
            raise ValueError("bad data %s: %s is not a hex digit" % (q(text), q(c)))
        digits.append(c)
    if len(digits) % 2:
        raise ValueError("bad data %s: odd number of hex digits" % q(text))
    n = len(digits) // 2
    if n > max_bytes:
        raise ValueError("bad data %s: %d bytes, a %s holds at most %d" % (q(text), n, kind, max_bytes))
    return bytes(int("".join(digits[2 * i:2 * i + 2]), 16) for i in range(n))


def parse_line(text):
    """A LogFrame from one candump -l line (str, no line end); ValueError(why) when malformed."""
    fields = text.split()
    if len(fields) < 2:
        if not _TIMESTAMP.match(fields[0]):
            raise ValueError("bad timestamp %s: expected (seconds.microseconds)" % q(fields[0]))
        raise ValueError("no interface name after the timestamp")
    m = _TIMESTAMP.match(fields[0])
    if not m:
        raise ValueError("bad timestamp %s: expected (seconds.microseconds)" % q(fields[0]))
    timestamp = int(m.group(1)) + int(m.group(2)) / 10 ** len(m.group(2))
    channel = fields[1]
    if len(fields) < 3:
        raise ValueError("no frame after interface %s" % q(channel))
    if len(fields) > 4 or (len(fields) == 4 and fields[3] not in ("R", "T")):
        raise ValueError("unexpected text %s after the frame (only a direction marker R or T may follow it)"
                         % q(" ".join(fields[3:])))
    frame = fields[2]
    id_text, hash_, body = frame.partition("#")
    if not hash_:
        raise ValueError("bad frame %s: no '#' after the id" % q(frame))
    if not id_text:
        raise ValueError("bad frame %s: no id before the '#'" % q(frame))
    if not _HEX.match(id_text):
        raise ValueError("bad id %s: not a hex number" % q(id_text))
    if len(id_text) > 8:
        raise ValueError("bad id %s: more than 8 hex digits" % q(id_text))
    can_id = int(id_text, 16)
    error = False
    if len(id_text) <= 3:
        extended = False
        if can_id > 0x7FF:
            raise ValueError("bad id %s: a standard (1-3 digit) id is at most 7FF" % q(id_text))
    else:
        if can_id & ~0x3FFFFFFF:
            raise ValueError("bad id %s: an extended (4-8 digit) id is at most 1FFFFFFF "
                             "(20000000 added marks an error frame)" % q(id_text))
        error = bool(can_id & 0x20000000)
        extended = not error
        can_id &= 0x1FFFFFFF
    remote = fd = False
    if body[:1] in ("R", "r"):
        if error:
            raise ValueError("bad frame %s: an error frame cannot be a remote frame" % q(frame))
        if len(body) > 2 or (len(body) == 2 and body[1] not in "012345678"):
            raise ValueError("bad remote frame %s: R may only be followed by one DLC digit 0-8" % q(frame))
        remote = True
        data = b""
        dlc = int(body[1]) if len(body) == 2 else 0
    elif body[:1] == "#":
        if error:
            raise ValueError("bad frame %s: an error frame cannot be a CAN FD frame" % q(frame))
        if len(body) < 2 or body[1] not in "0123456789abcdefABCDEF":
            raise ValueError("bad CAN FD frame %s: ## must be followed by one hex flags digit" % q(frame))
        fd = True
        data = _parse_data(body[2:], 64, "CAN FD frame")
        if len(data) not in _FD_LENGTHS:
            raise ValueError("bad CAN FD frame %s: %d bytes is not a CAN FD length" % (q(frame), len(data)))
        dlc = len(data)
    else:
        data_text, underscore, raw_dlc = body.partition("_")
        if underscore and (len(raw_dlc) != 1 or raw_dlc not in "9ABCDEFabcdef" or len(data_text.replace(".", "")) != 16):
            raise ValueError("bad data %s: a raw DLC _9.._F may only follow exactly 8 data bytes" % q(body))
        data = _parse_data(data_text, 8, "classic CAN frame")
        dlc = len(data)
    return LogFrame(timestamp=timestamp, channel=channel, arbitration_id=can_id, is_extended_id=extended,
                    is_error_frame=error, is_remote_frame=remote, is_fd=fd, data=data, dlc=dlc)


def read_log(path, malformed=None):
    """Frames of the candump -l log at `path`, in order, each with its line_number. A malformed
    line raises MalformedLine; when `malformed` is a list, it is appended there instead and the
    line skipped. OSError when the file cannot be read."""
    with open(path, "rb") as f:
        raw_lines = f.read().split(b"\n")
    terminated_last = raw_lines[-1] == b""
    if terminated_last:
        raw_lines.pop()
    for number, raw in enumerate(raw_lines, 1):
        line = raw.rstrip(b"\r")
        stripped = line.strip(b" \t\v\f\r")
        if not stripped.startswith(b"("):
            continue  # a comment or a blank line
        try:
            text = stripped.decode("ascii")
        except UnicodeDecodeError:
            what = "not a candump line: a byte that is not ASCII"
        else:
            try:
                frame = parse_line(text)
            except ValueError as e:
                what = str(e)
            else:
                if number == len(raw_lines) and not terminated_last:
                    what = "truncated last line (no newline at the end of the file)"
                else:
                    frame.line_number = number
                    yield frame
                    continue
        err = MalformedLine(path, number, what, line)
        if malformed is None:
            raise err
        malformed.append(err)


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


SHOWN_MALFORMED = 20  # then counted, not shown


def main(argv=None):
    import os
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)  # quiet exit when piped into head
    ap = argparse.ArgumentParser(description="Decode a candump -l log with a DBC (read by canmatrix), matching "
                                             "J1939 frames by PGN.")
    ap.add_argument("--dbc", required=True, help="the DBC file")
    ap.add_argument("--log", required=True, help="a candump -l log")
    ap.add_argument("--csv", help="write one row per decoded signal to this CSV file")
    ap.add_argument("--summary", action="store_true", help="print per-message statistics")
    ap.add_argument("--strict", action="store_true",
                    help="exit 1 at the first malformed line or frame that cannot be decoded")
    ap.add_argument("--expect", help="check decoded values against this CSV (encode_samples)")
    args = ap.parse_args(argv)

    if args.csv:
        if os.path.isdir(args.csv):
            print("%s: --csv %s: is a folder, not a file" % (TOOL, args.csv), file=sys.stderr)
            return EXIT_USAGE
        for opt, path in (("--log", args.log), ("--dbc", args.dbc), ("--expect", args.expect)):
            if path and os.path.exists(path) and os.path.exists(args.csv) and os.path.samefile(path, args.csv):
                print("%s: --csv %s is the same file as %s %s: refusing to overwrite an input" % (
                    TOOL, args.csv, opt, path), file=sys.stderr)
                return EXIT_USAGE
    db = load_dbc(args.dbc)
    if not db.messages:
        print("%s: %s defines no messages" % (TOOL, args.dbc), file=sys.stderr)
        return 1

    print_frames = not args.csv and not args.summary and not args.expect
    csv_file = None
    writer = None
    csv_tmp = None
    if args.csv:
        # Written beside the target and renamed at the end: an earlier CSV is never half-overwritten.
        csv_tmp = os.path.join(os.path.dirname(os.path.abspath(args.csv)),
                               ".%s.tmp.%d" % (os.path.basename(args.csv), os.getpid()))
        csv_file = open(csv_tmp, "w", newline="")
        writer = csv.writer(csv_file, lineterminator="\n")
        writer.writerow(["frame", "timestamp", "channel", "id", "pgn", "source", "priority", "message", "signal",
                         "raw", "value", "unit", "status"])

    stats = {}  # message name -> dict
    undecodable = 0
    decoded_frames = {}
    total = 0
    malformed = []
    shown = 0
    done = False
    try:
        for index, frame in enumerate(read_log(args.log, None if args.strict else malformed)):
            # Report malformed lines as they come, in order with the frames.
            while shown < len(malformed) and shown < SHOWN_MALFORMED:
                print("%s: %s (line skipped)" % (TOOL, malformed[shown]), file=sys.stderr)
                shown += 1
                if shown == SHOWN_MALFORMED:
                    print("%s: further malformed lines are counted, not shown" % TOOL, file=sys.stderr)
            total += 1
            try:
                msg, results = decode_frame(db, frame)
            except Undecodable as e:
                undecodable += 1
                text = "frame %d (line %d, %.6f %s %s#%s): cannot decode: %s" % (
                    index, frame.line_number, frame.timestamp, frame.channel, format_id(frame),
                    bytes(frame.data or b"").hex().upper(), e)
                if args.strict:
                    print("%s: %s" % (TOOL, text), file=sys.stderr)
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
        done = True
    except MalformedLine as e:  # --strict
        print("%s: %s" % (TOOL, e), file=sys.stderr)
        return 1
    except OSError as e:
        print("%s: cannot read the log %s: %s" % (TOOL, args.log, e.strerror or e), file=sys.stderr)
        return 4
    finally:
        if csv_file:
            csv_file.close()
            if done:
                os.replace(csv_tmp, args.csv)
            else:
                os.unlink(csv_tmp)
    while shown < len(malformed) and shown < SHOWN_MALFORMED:
        print("%s: %s (line skipped)" % (TOOL, malformed[shown]), file=sys.stderr)
        shown += 1
    if malformed:
        print("%s: %s: %d malformed lines skipped (first at line %d)" % (
            TOOL, args.log, len(malformed), malformed[0].line_number), file=sys.stderr)

    if args.summary:
        print("%d frames, %d decoded, %d not decoded%s" % (
            total, total - undecodable, undecodable,
            ", %d malformed lines skipped" % len(malformed) if malformed else ""))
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
        if malformed:
            failures.append("%d lines of the log are malformed" % len(malformed))
        if failures:
            for text in failures[:50]:
                print("MISMATCH " + text, file=sys.stderr)
            if len(failures) > 50:
                print("... and %d more" % (len(failures) - 50), file=sys.stderr)
            print("%s: %d problems in %d expected values (DBC %s, log %s)" % (
                TOOL, len(failures), checked, args.dbc, args.log), file=sys.stderr)
            return 1
        print("%s: all %d expected values of %d frames agree (DBC %s read by canmatrix)" % (
            TOOL, checked, total, args.dbc))
    return 0


if __name__ == "__main__":
    sys.exit(main())
