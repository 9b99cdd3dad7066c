#!/usr/bin/python3
"""An independent bit-level CAN frame builder (classic and ISO CAN FD, ISO 11898-1:2015), to
check protocol/bus_load.hpp's frame bit counts (frame_bits_table prints them).

For a given identifier and payload it builds the bit sequence a transmitter sends: the fields,
the real CRC (CRC-15 classic over the unstuffed bits SOF..data; CRC-17 / CRC-21 FD over the bits
SOF..data with their dynamic stuff bits and the stuff count, initial value 1 followed by zeros),
dynamic stuffing (a complement bit after five equal bits, which starts the next run: classic
SOF..CRC sequence, FD SOF..data field; in FD a stuff bit due after the last data bit is not sent,
the first fixed stuff bit stands in for it), the FD stuff count (Gray code of the dynamic stuff
bits modulo 8 and even parity) and fixed stuff bits (one before the stuff count, then one after
every fourth bit, each the complement of the bit before it), CRC delimiter, ACK, EOF and the
3-bit intermission. It says which bits go at the nominal and which at the data rate (FD with
BRS: ESI through the CRC sequence; BRS and the CRC delimiter whole at the nominal rate).

Checks (exit 1 with a line per failure):
 - the unstuffed count of every format and length equals the C++ figure exactly;
 - the worst-case data pattern (every bit of the stuffed region following 0 0000 1111 0000 ...,
   the assumption of the bound) stuffed by the builder gives exactly the C++ worst case, at
   each rate;
 - exhaustively for short regions, no bit sequence stuffs more than that pattern;
 - every one of many random frames (random identifier and data, real CRC), and frames whose
   data is hill-climbed towards more stuffing, stays within the C++ worst case;
 - known figures: classic extended 8 bytes 131 bits unstuffed, 160 worst case; classic standard
   8 bytes 111 / 135; an FD extended frame's overhead without dynamic stuffing 86 bits with
   CRC-21 (the Linux kernel's CANFD_FRAME_OVERHEAD_EFF_BITS: 64 bytes take 86 + 512) and 81 with
   CRC-17 (four CRC bits and one fixed stuff bit fewer).
Usage: can_frame_bits.py <frame_bits_table executable>
"""
import itertools
import random
import subprocess
import sys

FD_LENGTHS = [0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64]


def bits_of(value, width):
    return [(value >> (width - 1 - i)) & 1 for i in range(width)]


def crc(bits, width, poly, init):
    reg = init
    top = 1 << (width - 1)
    mask = (1 << width) - 1
    for b in bits:
        feedback = ((reg & top) != 0) ^ (b == 1)
        reg = (reg << 1) & mask
        if feedback:
            reg ^= poly
    return reg


def stuff(bits, after_last=True):
    """Dynamic stuffing. Returns (stuffed bits, positions (indices into the input) after which a
    stuff bit went)."""
    out, after = [], []
    last, run = None, 0
    for i, b in enumerate(bits):
        out.append(b)
        if b == last:
            run += 1
        else:
            last, run = b, 1
        if run == 5 and (after_last or i != len(bits) - 1):
            sb = 1 - b
            out.append(sb)
            after.append(i)
            last, run = sb, 1
    return out, after


def dlc_code(n):
    return n if n <= 8 else {12: 9, 16: 10, 20: 11, 24: 12, 32: 13, 48: 14, 64: 15}[n]


def header(fd, ext, ident, n):
    """The bits SOF..DLC and the index of BRS (FD) in them."""
    h = [0]  # SOF
    if ext:
        h += bits_of(ident >> 18, 11) + [1, 1] + bits_of(ident & 0x3FFFF, 18)  # ID-A, SRR, IDE, ID-B
        h += [0]  # RTR (classic) / RRS (FD)
        if fd:
            h += [1, 0, 1]  # FDF, res, BRS
        else:
            h += [0, 0]  # r1, r0
    else:
        h += bits_of(ident, 11) + [0]  # ID, RTR / RRS
        h += [0]  # IDE
        if fd:
            h += [1, 0, 1]  # FDF, res, BRS
        else:
            h += [0]  # r0
    brs = len(h) - 1 if fd else None
    if fd:
        h += [0]  # ESI
    h += bits_of(dlc_code(n), 4)
    return h, brs


def build(fd, ext, ident, data, region_override=None):
    """Returns (nominal bits, data-rate bits, dynamic stuff bits) of the frame. With
    region_override, the stuffed region's bits are replaced by it (same length) before stuffing:
    the worst-case pattern, which no real CRC need match."""
    n = len(data)
    h, brs = header(fd, ext, ident, n)
    payload = []
    for byte in data:
        payload += bits_of(byte, 8)
    tail = 1 + 2 + 7 + 3  # CRC delimiter, ACK slot + delimiter, EOF, intermission
    if not fd:
        pre = h + payload
        seq = pre + bits_of(crc(pre, 15, 0x4599, 0), 15)
        if region_override is not None:
            seq = region_override
        stuffed, after = stuff(seq, after_last=True)
        return len(stuffed) + tail, 0, len(after)
    region = h + payload
    if region_override is not None:
        region = region_override
    stuffed, after = stuff(region, after_last=False)
    count = len(after) % 8
    gray = count ^ (count >> 1)
    sc = bits_of(gray, 3)
    sc.append(sum(sc) % 2)  # even parity
    width, poly = (17, 0x1685B) if n <= 16 else (21, 0x102899)
    c = crc(stuffed + sc, width, poly, 1 << (width - 1))
    field = sc + bits_of(c, width)
    crc_field = [1 - stuffed[-1]]  # the fixed stuff bit before the stuff count
    for i, b in enumerate(field):
        crc_field.append(b)
        if i % 4 == 3 and i != len(field) - 1:
            crc_field.append(1 - b)
    # Rates: SOF..BRS (with the stuff bits after bits before BRS) nominal, the rest of the
    # stuffed region and the CRC field at the data rate, the tail nominal.
    nominal_stuff = sum(1 for a in after if a < brs)
    nominal = brs + 1 + nominal_stuff + tail
    data_rate = len(stuffed) - (brs + 1 + nominal_stuff) + len(crc_field)
    return nominal, data_rate, len(after)


def region_length(fd, ext, n):
    h, _ = header(fd, ext, 0, n)
    return len(h) + 8 * n + (0 if fd else 15)


def worst_pattern(length):
    """0 0000 1111 0000 1111 ...: the densest stuffing."""
    out = [0]
    value = 0
    while len(out) < length:
        out += [value] * 4
        value = 1 - value
    return out[:length]


def main():
    if len(sys.argv) < 2:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    table = {}
    # argv[1:]: the table program, after its emulator in a cross build (qemu-aarch64 ...)
    for line in subprocess.run(sys.argv[1:], check=True, capture_output=True, text=True).stdout.splitlines():
        kind, idf, n, un, ud, wn, wd = line.split()
        table[(kind == "fd", idf == "ext", int(n))] = (int(un), int(ud), int(wn), int(wd))
    failures = []
    rng = random.Random(16)
    for (fd, ext, n), (un, ud, wn, wd) in sorted(table.items()):
        name = f"{'fd' if fd else 'classic'} {'ext' if ext else 'std'} {n} B"
        # Unstuffed: a frame whose bits never run to five (alternating data, and an identifier
        # and CRC that happen not to) is hard to pick; instead build one and subtract its
        # dynamic stuff bits, which the builder counts.
        ident = 0x18FF2F3A if ext else 0x2AA
        data = [0x55] * n
        nom, dat, dyn = build(fd, ext, ident, data)
        got_unstuffed = (nom + dat - dyn)
        if got_unstuffed != un + ud:
            failures.append(f"{name}: unstuffed {un + ud} bits in C++, {got_unstuffed} built")
        # The worst-case pattern over the stuffed region.
        pattern = worst_pattern(region_length(fd, ext, n))
        pn, pd, _ = build(fd, ext, ident, data, region_override=pattern)
        if (pn, pd) != (wn, wd):
            failures.append(f"{name}: worst case {wn}+{wd} bits in C++, the worst pattern builds {pn}+{pd}")
        # Real frames never exceed the bound, at either rate.
        worst_seen = 0
        for _ in range(300):
            rid = rng.getrandbits(29 if ext else 11)
            rdata = [rng.getrandbits(8) for _ in range(n)]
            a, b, _ = build(fd, ext, rid, rdata)
            worst_seen = max(worst_seen, a + b)
            if a > wn or a + b > wn + wd:
                failures.append(f"{name}: a real frame (id {rid:#x}, data {bytes(rdata).hex()}) takes {a}+{b} bits, "
                                f"above the C++ worst case {wn}+{wd}")
                break
        # Hill-climb the data (and the identifier) of a real frame towards more stuffing.
        rid = 0
        rdata = [0x0F] * n
        best = sum(build(fd, ext, rid, rdata)[:2])
        for _ in range(400 if n <= 8 else 150):
            cand = list(rdata)
            cid = rid
            if n and rng.random() < 0.8:
                k = rng.randrange(8 * n)
                cand[k // 8] ^= 1 << (k % 8)
            else:
                cid ^= 1 << rng.randrange(29 if ext else 11)
            a, b, _ = build(fd, ext, cid, cand)
            if a + b >= best:
                best, rdata, rid = a + b, cand, cid
        worst_seen = max(worst_seen, best)
        if best > wn + wd:
            failures.append(f"{name}: a hill-climbed real frame takes {best} bits, above the C++ worst case {wn + wd}")
        print(f"{name}: unstuffed {un + ud}, worst case {wn + wd} ({wn} nominal + {wd} data), "
              f"longest real frame found {worst_seen}")
    # No sequence of a short region stuffs more than the pattern (both end rules).
    for length in range(1, 17):
        pattern_classic = len(stuff(worst_pattern(length), True)[1])
        pattern_fd = len(stuff(worst_pattern(length), False)[1])
        most_classic = most_fd = 0
        for seq in itertools.product((0, 1), repeat=length):
            most_classic = max(most_classic, len(stuff(list(seq), True)[1]))
            most_fd = max(most_fd, len(stuff(list(seq), False)[1]))
        if (most_classic, most_fd) != (pattern_classic, pattern_fd):
            failures.append(f"region of {length} bits: the pattern stuffs {pattern_classic}/{pattern_fd}, "
                            f"some sequence {most_classic}/{most_fd}")
    known = {(False, True, 8): (131, 160), (False, False, 8): (111, 135), (True, True, 64): (86 + 512, None),
             (True, True, 0): (81, None)}
    for key, (unstuffed, worst) in known.items():
        un, ud, wn, wd = table[key]
        if un + ud != unstuffed or (worst is not None and wn + wd != worst):
            failures.append(f"{key}: {un + ud} / {wn + wd} bits, expected {unstuffed} / {worst}")
    for f in failures:
        print("FAIL:", f)
    print(f"{len(table)} formats and lengths checked, {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
