#!/usr/bin/env python3
"""A bus profile's traffic as a candump -l log, and its computed bus load (issue 16).

    bus_profile_traffic.py PROFILE SECONDS OUT.log [--dbc-json FILE]

Writes SECONDS of the profile's periodic frames (every message at its period, phases spread,
payloads varied the way live data varies) to OUT.log in candump -l format, for canplayer, and
prints one JSON line: frames/s and bit/s without stuffing and with worst-case stuffing, split
into classic and CAN FD frames. With --dbc-json (the output of `wheelload-dbc --bus-load
--profile P --json`) the computed figures are that file's; without it, they come from this
file's message list (the periods of docs/tasks' common16 table, every frame 8 bytes classic
but WL_SENSOR_FD / WL_OUTPUT_FD, 32 bytes FD) and ISO 11898-1's frame lengths.
Plain python3, no packages."""
import json
import random
import sys

# name, 29-bit id, dlc, fd, {profile: period_ms}; 0 = not sent in that profile. VW is 6 frames.
P5, P2, PF = "j1939-500k", "j1939-250k", "j1939-fd"
MESSAGES = [
    ("CCVS", 0x18FEF100, 8, False, {P5: 100, P2: 100, PF: 100}),
    ("VDC2", 0x18F0090B, 8, False, {P5: 10, P2: 10, PF: 10}),
    ("WL_ROAD_PREVIEW", 0x0CFF1833, 8, False, {P5: 10, P2: 20, PF: 0}),
    ("ARI", 0x0CF02A2F, 8, False, {P5: 10, P2: 20, PF: 0}),
    ("ACCS", 0x0CF02D2F, 8, False, {P5: 20, P2: 20, PF: 0}),
    ("WL_RIDE_HEIGHT_A", 0x0CFF1A2F, 8, False, {P5: 10, P2: 20, PF: 0}),
    ("WL_RIDE_HEIGHT_B", 0x0CFF1B2F, 8, False, {P5: 10, P2: 20, PF: 0}),
    ("WL_RIDE_HEIGHT_C", 0x0CFF1C2F, 8, False, {P5: 10, P2: 20, PF: 0}),
    ("WL_SEMITRAILER_IMU", 0x0CFF1730, 8, False, {P5: 20, P2: 20, PF: 10}),
    ("WL_SENSOR_FD", 0x0CFF192F, 32, True, {P5: 0, P2: 0, PF: 1}),
    ("WL_LOADS_A", 0x0CFF203A, 8, False, {P5: 20, P2: 50, PF: 0}),
    ("WL_LOADS_B", 0x0CFF213A, 8, False, {P5: 20, P2: 50, PF: 0}),
    ("WL_LTR", 0x0CFF223A, 8, False, {P5: 20, P2: 50, PF: 0}),
    ("WL_LOAD_SIGMA", 0x18FF233A, 8, False, {P5: 100, P2: 100, PF: 0}),
    ("WL_OUTPUT_FD", 0x0CFF293A, 32, True, {P5: 0, P2: 0, PF: 20}),
    ("VW", 0x18FEEA3A, 8, False, {P5: 1000, P2: 1000, PF: 1000}),
    ("CVW", 0x18FE703A, 8, False, {P5: 1000, P2: 1000, PF: 1000}),
    ("WL_STATUS", 0x18FF2F3A, 8, False, {P5: 100, P2: 100, PF: 100}),
    ("WL_STATUS_B", 0x18FF2E3A, 8, False, {P5: 100, P2: 100, PF: 100}),
]
FRAMES_PER_PERIOD = {"VW": 6}


def classic_bits(dlc):
    """Extended classic frame, interframe space included: unstuffed and worst-case stuffed."""
    unstuffed = 67 + 8 * dlc  # SOF..EOF 64 + 8 dlc, IFS 3
    stuffable = 54 + 8 * dlc  # SOF, arbitration, control, data, CRC
    return unstuffed, unstuffed + (stuffable - 1) // 4


def main(argv):
    if len(argv) not in (4, 6) or (len(argv) == 6 and argv[4] != "--dbc-json"):
        sys.exit("usage: bus_profile_traffic.py PROFILE SECONDS OUT.log [--dbc-json FILE]")
    profile, seconds, out = argv[1], float(argv[2]), argv[3]
    if profile not in (P5, P2, PF):
        sys.exit("bus_profile_traffic.py: unknown profile '%s' (%s, %s, %s)" % (profile, P5, P2, PF))
    rng = random.Random(16)
    t0_us = 1700000000000000
    events = []
    figures = {"profile": profile, "classic_frames_per_s": 0.0, "fd_frames_per_s": 0.0,
               "classic_bits_per_s_unstuffed": 0.0, "classic_bits_per_s_worst": 0.0}
    for k, (name, ident, dlc, fd, periods) in enumerate(MESSAGES):
        period_ms = periods[profile]
        if period_ms == 0:
            continue
        n = FRAMES_PER_PERIOD.get(name, 1)
        rate = n * 1000.0 / period_ms
        if fd:
            figures["fd_frames_per_s"] += rate
        else:
            u, w = classic_bits(dlc)
            figures["classic_frames_per_s"] += rate
            figures["classic_bits_per_s_unstuffed"] += rate * u
            figures["classic_bits_per_s_worst"] += rate * w
        phase_us = (k * 370) % (period_ms * 1000)
        t = phase_us
        while t < seconds * 1e6:
            for j in range(n):
                data = bytes([j] + [rng.randrange(256) for _ in range(dlc - 1)])
                events.append((t + 40 * j, ident, fd, data))
            t += period_ms * 1000
    if len(argv) == 6:
        # The figures wheelload-dbc computes from the protocol table replace this list's.
        with open(argv[5]) as f:
            figures["dbc"] = json.load(f)
    events.sort(key=lambda e: e[0])
    with open(out, "w") as f:
        for t, ident, fd, data in events:
            us = t0_us + int(t)
            sep = "##1" if fd else "#"
            f.write("(%d.%06d) vcan0 %08X%s%s\n" % (us // 1000000, us % 1000000, ident, sep, data.hex().upper()))
    print(json.dumps(figures))


if __name__ == "__main__":
    main(sys.argv)
