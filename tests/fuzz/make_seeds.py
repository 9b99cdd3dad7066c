#!/usr/bin/python3
"""Writes the fuzzers' seed corpora (tests/fuzz/corpus/<name>/) from real outputs.

Origins (docs/robustness.md):
  codec, candump, app  the committed replay reference logs: tests/replay/data/reference_input.log
                       (the default scenario's first 2 s of sensor frames, recorded by
                       wheelload-sim --record) and reference_output.log (the firmware's answers);
                       candump also gets the constructs of a real bench log that replay_messy uses
  road_csv             the road under the front wheels from wheelload-sim's timeseries.csv
                       (--timeseries FILE), as distance_m,left_m,right_m, plus format variants
  scenario             scenario.json written by wheelload-sim (--scenario-json FILE), the
                       docs/scenarios.md example, and the scenario fragments of tests/cli
  config               EcuConfig layouts: the defaults, accepted variants, one refused
                       configuration per kind of problem

The message order of the protocol table (MessageId, which the fuzz targets' selector bytes index)
is read from the generated DBC (firmware/protocol/wheelload.dbc: wheelload-dbc writes its
messages in table order) with canmatrix, so it is not typed here a second time; hence Debian's
/usr/bin/python3 with python3-canmatrix.

Deterministic: the same inputs give the same files. Usage:
  tests/fuzz/make_seeds.py [--timeseries build/out/timeseries.csv] [--scenario-json build/out/scenario.json]
"""
import argparse
import csv
import logging
import os
import re
import shutil
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
DATA = os.path.join(ROOT, "tests", "replay", "data")

def read_log(name):
    frames = []
    pat = re.compile(r"^\((\d+)\.(\d{6})\) (\S+) ([0-9A-F]{8})#([0-9A-F]*)$")
    with open(os.path.join(DATA, name)) as f:
        for line in f:
            m = pat.match(line.strip())
            if m:
                t_us = int(m.group(1)) * 1000000 + int(m.group(2))
                frames.append((t_us, int(m.group(4), 16), bytes.fromhex(m.group(5))))
    return frames


def pgn_of(can_id):
    pgn = (can_id >> 8) & 0x3FFFF
    return pgn & 0x3FF00 if ((pgn >> 8) & 0xFF) < 240 else pgn


def read_table_pgns():
    """The protocol table's message order (protocol_table.hpp, MessageId) as PGNs, from the DBC
    generated from that table; SystemExit with a one-line reason when it cannot be read."""
    dbc = os.path.join(ROOT, "firmware", "protocol", "wheelload.dbc")
    # canmatrix names, on import, every optional format it cannot load (xls, ldf, ...): noise here.
    logging.getLogger("canmatrix").setLevel(logging.ERROR)
    try:
        import canmatrix.formats
    except ImportError:
        raise SystemExit("make_seeds.py: canmatrix is missing. Run with Debian's /usr/bin/python3 after "
                         "apt-get install -y python3-canmatrix")
    try:
        matrix = canmatrix.formats.loadp_flat(dbc)
    except Exception as e:  # OSError, or whatever canmatrix's parser hits
        raise SystemExit("make_seeds.py: %s: cannot read it as a DBC: %s" % (dbc, e))
    pgns = [pgn_of(frame.arbitration_id.id) for frame in (matrix.frames if matrix else [])]
    if not pgns or len(set(pgns)) != len(pgns):
        raise SystemExit("make_seeds.py: %s: no messages, or two with one PGN" % dbc)
    return pgns


TABLE_PGNS = read_table_pgns()


def fresh_dir(name):
    d = os.path.join(HERE, "corpus", name)
    if os.path.isdir(d):
        shutil.rmtree(d)
    os.makedirs(d)
    return d


def write(d, name, data):
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def codec_seeds(inp, out):
    d = fresh_dir("codec")
    seen = {}
    for t, cid, data in inp + out:
        seen.setdefault(pgn_of(cid), (cid, data))
    values = {  # plausible physical values for the encoder part, one per signal
        0xFF10: [0.01, -0.02, 0.003, 0.0], 0xFF20: [30000.0, 31000.0, 60000.0, 61000.0],
        0xFF21: [50000.0, 52000.0, 0.02, 17.0], 0xFF2F: [1, 1, 1, 1, 1, 1, 0, 7, 3, 12, 1],
        0xFEF1: [80.0], 0xF009: [float("nan"), float("nan"), 2.0, float("nan")],
    }
    for pgn, (cid, data) in sorted(seen.items()):
        frame = struct.pack("<IBB", cid, 1, len(data)) + data.ljust(8, b"\xff")
        write(d, "frame-%05X" % pgn, frame)
        if pgn in values:
            idx = TABLE_PGNS.index(pgn)
            vals = b"".join(struct.pack("<d", v) for v in values[pgn])
            write(d, "encode-%05X" % pgn, frame + struct.pack("<BH", idx, 0) + vals)
    # The odd ones a bus carries: a short DLC, a remote frame, an 11-bit frame, an error frame.
    cid, data = seen[0xFF10]
    write(d, "short-dlc", struct.pack("<IBB", cid, 1, 6) + data[:6])
    write(d, "remote", struct.pack("<IBB", cid, 3, 8))
    write(d, "standard-id", struct.pack("<IBB", 0x123, 0, 4) + b"\xde\xad\xbe\xef")
    write(d, "error-frame", struct.pack("<IBB", 0x80, 4, 8) + bytes(8))
    # A status frame with every field "not available" is regressions/codec/status-not-available-float-cast.


def candump_seeds():
    d = fresh_dir("candump")
    lines = {}
    for name in ("reference_input.log", "reference_output.log"):
        with open(os.path.join(DATA, name)) as f:
            text = f.read().splitlines()
        for line in text:
            key = line.split()[2].split("#")[0]
            lines.setdefault(key, line)
        write(d, name.replace(".log", "-head"), "\n".join(text[:12]) + "\n")
    for i, (key, line) in enumerate(sorted(lines.items())):
        write(d, "line-%s" % key, line + "\n")
    ts = "(1700000000.020000)"
    extras = {
        "comment": "# bench log written by a logger, with a header comment\n",
        "blank": "  \t \n",
        "crlf-standard": ts + " vcan0 123#DEADBEEF\r\n",
        "direction-marker": ts + " vcan0 18FECA00#0000000000000000 R\n",
        "fd": ts + " vcan0 0CFF102F##10102030405060708\n",
        "remote": ts + " vcan0 0CFF102F#R\n",
        "remote-dlc": ts + " vcan0 0CFF102F#R8\n",
        "error-frame": ts + " vcan0 20000080#0000000000000000\n",
        "foreign-source": ts + " vcan0 0CFF2055#0000000000000000\n",
        "malformed": ts + " vcan0 0CFF102F#01020G\n",
        "truncated": "(1700000000.700000) vcan0 0CFF1230#A979",
        "raw-dlc": ts + " can1 0CFF102F#0102030405060708_C\n",
        "dotted": ts + " can1 0CFF102F#01.02.03.04\n",
        "padded-interface": ts + "  vcan0 0CFF102F#0102\n",
        "nine-digit-fraction": "(1700000000.123456789) vcan0 7FF#\n",
    }
    for name, text in extras.items():
        write(d, name, text)


def app_seeds(inp):
    d = fresh_dir("app")

    def header(mode, kmh=80, amp_mm=5, refuse=0, start_ms=12345):
        return struct.pack("<BBBBI", mode, kmh, amp_mm, refuse, start_ms)

    def record(cid, data, ticks, table=True, jitter=0, late=0):
        pgn = pgn_of(cid)
        if table and pgn in TABLE_PGNS:
            sel = TABLE_PGNS.index(pgn) | (((cid >> 26) & 7) << 5)
            src = 0  # the message's default source
        else:
            sel, src = 0x1F, 0
        dlc = len(data)
        t = (ticks & 0x0F) | ((jitter & 7) << 4) | (0x80 if late else 0)
        raw = cid if not late else late
        return struct.pack("<BBBBI", sel, src, dlc << 4, t, raw) + data.ljust(8, b"\xff")

    def slice_records(frames):
        out = b""
        for i, (t, cid, data) in enumerate(frames):
            nxt = frames[i + 1][0] if i + 1 < len(frames) else t + 1000
            out += record(cid, data, min(15, (nxt - t) // 1000))
        return out

    t0 = inp[0][0]
    window = lambda a_ms, n: [f for f in inp if f[0] >= t0 + a_ms * 1000][:n]
    # The real sensor stream alone (preview road), from the start and from 1 s in.
    write(d, "log-start", header(0) + slice_records(window(0, 250)))
    write(d, "log-1s", header(0) + slice_records(window(1000, 250)))
    # Among background traffic, after the road under every axle is known (observer running).
    write(d, "background-log", header(2 | 8) + slice_records(window(500, 120)))
    write(d, "background-sync", header(2 | 4 | 8) + slice_records(window(700, 120)))
    # Bench mode (road under each wheel), refused sends and loopback.
    write(d, "bench", header(1 | 2, kmh=60, refuse=3) + slice_records(window(300, 60)))
    write(d, "loopback-refuse", header(2 | 8 | 16 | 32, kmh=120, refuse=1) + slice_records(window(900, 60)))
    # A flood of other traffic in one tick, then a silent gap, then a late tick.
    flood = b"".join(record(0x18FECA21, bytes(8), 0, table=False) for _ in range(150))
    write(d, "flood", header(2 | 8, kmh=200) + flood + record(0x18FECA21, bytes(8), 5, table=False))
    gap = slice_records(window(1200, 30)) + record(inp[0][1], inp[0][2], 1, late=400) + slice_records(window(1300, 30))
    write(d, "gap-late-tick", header(2 | 8, kmh=90) + gap)
    # A second node on a sensor PGN, wrong DLCs and not-available values.
    odd = b""
    for t, cid, data in window(800, 40):
        odd += record(cid, data, 0)
        odd += struct.pack("<BBBBI", TABLE_PGNS.index(0xFF10), 0xC8, 8 << 4, 0, 0x77) + bytes.fromhex("10271027102710 27")
        odd += struct.pack("<BBBBI", TABLE_PGNS.index(0xFF11), 0, 6 << 4, 0, 0) + data[:6].ljust(8, b"\xff")
        odd += struct.pack("<BBBBI", TABLE_PGNS.index(0xFEF1), 0, 8 << 4, 1, 0) + b"\xff" * 8
    write(d, "foreign-dlc-na", header(2 | 8) + odd)


def road_seeds(timeseries):
    d = fresh_dir("road_csv")
    rows = []
    if timeseries:
        with open(timeseries) as f:
            r = csv.DictReader(f)
            x = 0.0
            last_t = None
            for row in r:
                t, v = float(row["t_s"]), float(row["speed_mps"])
                if last_t is not None:
                    x += v * (t - last_t)
                last_t = t
                rows.append((x, float(row["road1_m"]), float(row["road2_m"])))
                if len(rows) >= 120:
                    break
    if len(rows) < 3:  # without a simulator output: a gentle two-track profile
        rows = [(0.111 * i, 0.001 * ((i * 7) % 5 - 2), 0.001 * ((i * 3) % 4 - 1.5)) for i in range(120)]
    body = "".join("%.6f,%.9g,%.9g\n" % r for r in rows)
    write(d, "sim-front-wheels", "distance_m,left_m,right_m\n" + body)
    write(d, "reordered-extra", "# columns in another order, with one more\nright_m,note,distance_m,left_m\n" +
          "".join("%.9g,x,%.6f,%.9g\n" % (r[2], r[0], r[1]) for r in rows[:40]))
    write(d, "crlf-bom", "\ufeffdistance_m,left_m,right_m\r\n" + body[:2000].rsplit("\n", 1)[0].replace("\n", "\r\n") + "\r\n")
    uniform = "".join("%g,%g,%g\n" % (0.05 * i, 0.002 * (i % 3), -0.001 * (i % 2)) for i in range(30))
    write(d, "uniform", "distance_m,left_m,right_m\n" + uniform)
    write(d, "plus-signs", "distance_m,left_m,right_m\n+0,+0.001,-0.001\n+1.5,+0.002,+0\n+2.5e0,-1e-3,+1E-3\n")
    write(d, "bad-number", "distance_m,left_m,right_m\n0,0,0\n1,abc,0\n")
    write(d, "not-increasing", "distance_m,left_m,right_m\n0,0,0\n1,0,0\n1,0,0\n")


def scenario_seeds(scenario_json):
    d = fresh_dir("scenario")
    if scenario_json:
        shutil.copyfile(scenario_json, os.path.join(d, "sim-scenario.json"))
    doc = open(os.path.join(ROOT, "docs", "scenarios.md")).read()
    m = re.search(r"```json\n(.*?)```", doc, re.S)
    if m:
        write(d, "docs-example.json", m.group(1))
    fragments = {
        "speed-profile.json": '{"speed": {"profile": [{"t_s": 0, "kmh": 60}, {"t_s": 10, "kmh": 90}]}, "duration_s": 12}',
        "turn-flat.json": '{"manoeuvre": {"type": "steady_turn", "peak_mps2": 3, "ramp_s": 1}, "road": {"type": "flat"}}',
        "csv-road.json": '/* a csv road */ {"road": {"type": "csv", "path": "road.csv", "events": '
                         '[{"kind": "pothole", "track": "right", "position_m": 40, "length_m": 0.4, "height_m": 0.03}]}}',
        "observer.json": '{"observer": {"rate_hz": 500, "model": "10dof", "switching": "sign"}, "sensors": {"rate_hz": 500,'
                         ' "noise": false}, "plant_rate_hz": 5000, "output": {"rate_hz": 100, "metrics_start_s": 1}}',
        "unknown-field.json": '{"observer": {"bandwith_hz": 10}}',
        "bad-class.json": '{"road": {"type": "iso8608", "class": "Z"}}',
        "bad-json.json": '{"duration_s": 10,',
        "max-speed.json": '{"speed": {"kmh": 200}, "seed": 18446744073709551615}',
    }
    for name, text in fragments.items():
        write(d, name, text)


def config_seeds():
    """EcuConfig layouts for fuzz_config (see its header): the defaults, variants the firmware
    accepts, and one refused configuration per kind of problem."""
    d = fresh_dir("config")

    def cfg(tick=1000, budget=48, flags=0, kmh=80, timeouts=(20000, 20000, 50000, 300000), stuck=100000,
            gap=10000, floats=(15.0, 1.0, 9e-4, 1.5e-3, 9e-4, 2.0, 5.0, 0.0), allowed=None):
        head = struct.pack("<IHBB4III", tick, budget, flags, kmh, *timeouts, stuck, gap)
        return head + struct.pack("<8f", *floats) + bytes(allowed if allowed is not None else [1] * len(TABLE_PGNS))

    nan = float("nan")
    write(d, "defaults", cfg())
    write(d, "bench-sync-sign", cfg(flags=1 | 2 | 4, kmh=60))
    write(d, "frozen-sensors", cfg(flags=16, kmh=90))
    write(d, "stuck-off-fast", cfg(tick=100, stuck=0, floats=(40.0, 0.7, 9e-4, 1.5e-3, 9e-4, 0.5, 0.0, 0.01)))
    write(d, "slow-200hz", cfg(tick=5000, timeouts=(50000, 50000, 100000, 300000), floats=(10.0, 1.0, 9e-4, 1.5e-3, 9e-4, 2.0, 5.0, 0.0)))
    write(d, "tick-zero", cfg(tick=0))
    write(d, "budget-zero", cfg(budget=0))
    write(d, "timeout-below-tick", cfg(timeouts=(500, 20000, 50000, 300000)))
    write(d, "bandwidth-nan", cfg(floats=(nan, 1.0, 9e-4, 1.5e-3, 9e-4, 2.0, 5.0, 0.0)))
    write(d, "bandwidth-50hz-step", cfg(tick=20000))
    write(d, "damping-high", cfg(floats=(15.0, 10.0, 9e-4, 1.5e-3, 9e-4, 2.0, 5.0, 0.0)))
    write(d, "band-zero", cfg(floats=(15.0, 1.0, 0.0, 1.5e-3, 9e-4, 2.0, 5.0, 0.0)))
    write(d, "preview-far", cfg(floats=(15.0, 1.0, 9e-4, 1.5e-3, 9e-4, 30.0, 5.0, 0.0)))
    write(d, "offset-inf", cfg(floats=(15.0, 1.0, 9e-4, 1.5e-3, 9e-4, 2.0, 5.0, float("inf"))))
    write(d, "allowed-count-9", cfg(allowed=[9] + [1] * (len(TABLE_PGNS) - 1)))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--timeseries", help="a wheelload-sim timeseries.csv (road under the front wheels)")
    ap.add_argument("--scenario-json", help="a scenario.json written by wheelload-sim")
    a = ap.parse_args()
    inp = read_log("reference_input.log")
    out = read_log("reference_output.log")
    codec_seeds(inp, out)
    candump_seeds()
    app_seeds(inp)
    config_seeds()
    if a.timeseries or not os.path.isdir(os.path.join(HERE, "corpus", "road_csv")):
        road_seeds(a.timeseries)
    if a.scenario_json or not os.path.isdir(os.path.join(HERE, "corpus", "scenario")):
        scenario_seeds(a.scenario_json)
    for name in sorted(os.listdir(os.path.join(HERE, "corpus"))):
        n = len(os.listdir(os.path.join(HERE, "corpus", name)))
        print("corpus/%s: %d files" % (name, n))


if __name__ == "__main__":
    main()
