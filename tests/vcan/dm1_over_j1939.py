#!/usr/bin/python3
"""wheelload-ecu's J1939-73 diagnostics read by an independent J1939 stack: the Linux kernel's
can-j1939 (issue 17). Runs inside the vcan test VM (tests/vcan/run-in-vm.sh) with /usr/bin/python3.

  dm1_over_j1939.py BIN_DIR OUT_DIR

wheelload-ecu runs on vcan0 with only CCVS fed (a raw socket sends it every 100 ms from 2 s on): the ride
heights, the tractor IMU, the road preview and VDC2 are missing, so several DTCs are active and
DM1 goes over TP.BAM. A CAN_J1939 socket (promiscuous, bound to no address) must receive the
DM1 whole (more than 8 bytes, PGN 65226 from 0x3A), reassembled by the kernel, and its DTCs
must decode (J1939-73 layout, written here from the standard) to the inputs that are missing,
SPN 84 (the speed, present) not among them. Then, over the kernel stack from address 0xF9: a
Request for DM2 to 0x3A answers with the previously active DTCs (the speed was missing before
the first CCVS), a Request for DM11 to 0x3A is acknowledged (ACKM control 0 for PGN 65235) and
the next DM2 lists nothing. Exit 0 when all hold; 1 with a one-line reason otherwise.
"""
import os
import socket
import struct
import subprocess
import sys
import threading
import time

IFACE = "vcan0"
ECU = 0x3A
TOOL = 0xF9
PGN_DM1, PGN_DM2, PGN_DM11, PGN_RQST, PGN_ACKM = 65226, 65227, 65235, 0xEA00, 0xE800


def fail(msg):
    print("dm1_over_j1939: FAIL: " + msg, flush=True)
    sys.exit(1)


def read_dm(data):
    """J1939-73 DM1/DM2: byte 1 lamps (MIL 8-7, RSL 6-5, AWL 4-3, PL 2-1), byte 2 flash, then
    4 bytes per DTC: SPN 8 LSB, SPN next 8, SPN 3 MSB in bits 8-6 and FMI in 5-1, CM in bit 8
    and OC in 7-1. SPN 0 FMI 0 is the "no DTC" form."""
    lamps = {"mil": (data[0] >> 6) & 3, "rsl": (data[0] >> 4) & 3, "awl": (data[0] >> 2) & 3, "pl": data[0] & 3}
    dtcs = []
    for at in range(2, len(data) - 3, 4):
        spn = data[at] | data[at + 1] << 8 | (data[at + 2] >> 5) << 16
        fmi = data[at + 2] & 0x1F
        if spn == 0 and fmi == 0:
            continue
        dtcs.append((spn, fmi, data[at + 3] & 0x7F))
    return lamps, dtcs


def main():
    if len(sys.argv) != 3:
        fail("usage: dm1_over_j1939.py BIN_DIR OUT_DIR")
    bin_dir, out_dir = sys.argv[1], sys.argv[2]
    if not hasattr(socket, "CAN_J1939"):
        fail("this python has no socket.CAN_J1939")

    # The receiver first, so that nothing the ECU sends is missed.
    rx = socket.socket(socket.AF_CAN, socket.SOCK_DGRAM, socket.CAN_J1939)
    # SOL_CAN_J1939 (linux/can/j1939.h: SOL_CAN_BASE + CAN_J1939); Python names only the option.
    sol_j1939 = getattr(socket, "SOL_CAN_J1939", socket.SOL_CAN_BASE + socket.CAN_J1939)
    rx.setsockopt(sol_j1939, socket.SO_J1939_PROMISC, 1)
    rx.bind((IFACE, socket.J1939_NO_NAME, socket.J1939_NO_PGN, socket.J1939_NO_ADDR))
    rx.settimeout(0.5)
    # The tool's socket: a fixed address (no address claiming), for the requests.
    tool = socket.socket(socket.AF_CAN, socket.SOCK_DGRAM, socket.CAN_J1939)
    tool.bind((IFACE, socket.J1939_NO_NAME, socket.J1939_NO_PGN, TOOL))

    err = open(os.path.join(out_dir, "ecu.err"), "w")
    ecu = subprocess.Popen([os.path.join(bin_dir, "wheelload-ecu"), "--can", IFACE, "--duration", "45"],
                           stdout=err, stderr=err)
    stop = threading.Event()

    # CCVS (PGN 65265) from the engine (0x00) every 100 ms, 80 km/h, over a raw socket.
    def ccvs():
        raw = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
        raw.bind((IFACE,))
        speed = int(80 * 256)
        data = bytes([0xFF, speed & 0xFF, speed >> 8, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF])
        can_id = 0x18FEF100 | socket.CAN_EFF_FLAG
        # Not at once: the speed is missing for the ECU's first 2 s (a DTC that then becomes
        # previously active, for DM2).
        if stop.wait(2.0):
            return
        while not stop.is_set():
            raw.send(struct.pack("=IB3x8s", can_id, 8, data))
            time.sleep(0.1)

    t_start = time.monotonic()
    feeder = threading.Thread(target=ccvs, daemon=True)
    feeder.start()
    log = open(os.path.join(out_dir, "j1939.log"), "w")

    def receive(want_pgn, deadline_s, after_s=0.0):
        """The next message of want_pgn from the ECU received after `after_s` (monotonic)."""
        end = time.monotonic() + deadline_s
        while time.monotonic() < end:
            if ecu.poll() is not None:
                fail("wheelload-ecu exited with %d: %s" % (ecu.returncode, open(err.name).read()[-300:]))
            try:
                data, addr = rx.recvfrom(1785)
            except socket.timeout:
                continue
            _, _, pgn, sa = addr
            log.write("%.3f pgn %d from 0x%02X: %s\n" % (time.monotonic() - t_start, pgn, sa, data.hex()))
            if sa == ECU and pgn == want_pgn and time.monotonic() >= after_s:
                return data
        fail("no PGN %d from 0x%02X within %.0f s" % (want_pgn, ECU, deadline_s))

    def request(pgn):
        tool.sendto(bytes([pgn & 0xFF, (pgn >> 8) & 0xFF, pgn >> 16]),
                    (IFACE, socket.J1939_NO_NAME, PGN_RQST, ECU))

    try:
        # 1. DM1 over BAM, reassembled by the kernel: once CCVS has run for 2 s (the speed
        #    fault of the start has cleared), the DTCs are the missing inputs.
        dm1 = receive(PGN_DM1, 30, after_s=t_start + 4.0)
        lamps, dtcs = read_dm(dm1)
        print("DM1 (%d bytes, reassembled by can-j1939): lamps %s, DTCs %s" % (len(dm1), lamps, dtcs), flush=True)
        if len(dm1) <= 8:
            fail("DM1 of %d bytes: expected a BAM of more than one DTC" % len(dm1))
        found = {(s, f) for s, f, _ in dtcs}
        expected = {(520192, 9), (1809, 9), (520193, 9), (520194, 9)}  # ride heights, VDC2, road, tractor IMU
        if not expected <= found:
            fail("DM1 DTCs %s lack %s" % (sorted(found), sorted(expected - found)))
        if (84, 9) in found:
            fail("DM1 says the speed (SPN 84) is missing while CCVS is sent")
        if lamps["awl"] != 1:
            fail("amber warning lamp off with the loads invalid: %s" % lamps)
        if any(oc < 1 or oc > 126 for _, _, oc in dtcs):
            fail("occurrence counts out of 1..126: %s" % dtcs)

        # 2. DM2 on request: the speed was missing before the first CCVS.
        request(PGN_DM2)
        dm2 = receive(PGN_DM2, 15)
        _, prev = read_dm(dm2)
        print("DM2 on request (%d bytes): %s" % (len(dm2), prev), flush=True)
        if (84, 9) not in {(s, f) for s, f, _ in prev}:
            fail("DM2 lacks the speed fault of the start: %s" % prev)

        # 3. DM11 on request: a positive acknowledgment, then DM2 empty.
        request(PGN_DM11)
        ack = receive(PGN_ACKM, 15)
        acked_pgn = ack[5] | ack[6] << 8 | ack[7] << 16
        print("ACKM after DM11: %s" % ack.hex(), flush=True)
        if ack[0] != 0 or acked_pgn != PGN_DM11 or ack[4] != TOOL:
            fail("ACKM %s is not a positive acknowledgment of PGN 65235 to 0x%02X" % (ack.hex(), TOOL))
        request(PGN_DM2)
        dm2 = receive(PGN_DM2, 15)
        _, prev = read_dm(dm2)
        print("DM2 after DM11 (%d bytes): %s" % (len(dm2), prev), flush=True)
        if prev:
            fail("DM2 after DM11 still lists %s" % prev)
    finally:
        stop.set()
        if ecu.poll() is None:
            ecu.terminate()
            ecu.wait(10)
    print("dm1_over_j1939: ok (%.1f s)" % (time.monotonic() - t_start), flush=True)


if __name__ == "__main__":
    main()
