"""A third process attacking a `fly` + `sitl` link on loopback (tests/cli/fly_sitl_hostile.sh).

usage: link_attack.py KIND FLY_PORT SITL_PORT [AFTER_S]

Starts AFTER_S seconds after it was started (default 0), then:

  empty   5000 zero-length datagrams/s to each port for 2 s, from two other local ports;
  junk    the same rate with junk: 1 byte, 64 random bytes, 64 bytes starting 0xFD, and one in ten
          3000 bytes (more than a receive buffer);
  hijack  sitl only, for 30 s or until SIGTERM (the flight is over): 1-byte junk at 1 kHz, a second client's HEARTBEAT at 10 Hz (sysid
          250) and, every 0.5 s, COMMAND_LONG disarm (force code 21196) and land addressed to the
          vehicle, as sysid 250 and as fly's own sysid 245; counts what comes back to it.

Prints one JSON object: what was sent (to_fly, to_sitl, commands), for how long (seconds) and what
came back (answers). Paced on time.monotonic(); the pseudo-random bytes come from a fixed seed.
"""
import json
import random
import signal
import socket
import struct
import sys
import time

X25_INIT = 0xFFFF


def crc_accumulate(b, crc):
    tmp = b ^ (crc & 0xFF)
    tmp = (tmp ^ (tmp << 4)) & 0xFF
    return ((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4)) & 0xFFFF


def frame(msgid, crc_extra, payload, sysid, compid, seq):
    """A MAVLink 2 frame (unsigned), payload truncated as the spec says."""
    while len(payload) > 1 and payload[-1] == 0:
        payload = payload[:-1]
    header = struct.pack("<BBBBBBBHB", 0xFD, len(payload), 0, 0, seq & 0xFF, sysid, compid,
                         msgid & 0xFFFF, msgid >> 16)
    crc = X25_INIT
    for b in header[1:] + payload:
        crc = crc_accumulate(b, crc)
    crc = crc_accumulate(crc_extra, crc)
    return header + payload + struct.pack("<H", crc)


def heartbeat(sysid, seq):
    # custom_mode, type (GCS 6), autopilot (invalid 8), base_mode, system_status, mavlink_version
    return frame(0, 50, struct.pack("<IBBBBB", 0, 6, 8, 0, 4, 3), sysid, 190, seq)


def command_long(sysid, seq, command, p1, p2, p3=0.0):
    # params 1-7, command, target_system 1, target_component 1, confirmation
    payload = struct.pack("<7fHBBB", p1, p2, p3, 0, 0, 0, 0, command, 1, 1, 0)
    return frame(76, 152, payload, sysid, 190, seq)


stop = False


def on_term(_sig, _frame):
    global stop
    stop = True


def main():
    signal.signal(signal.SIGTERM, on_term)
    kind, fly_port, sitl_port = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    time.sleep(float(sys.argv[4]) if len(sys.argv) > 4 else 0.0)
    rng = random.Random(13)
    a = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    b = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    a.bind(("127.0.0.1", 0))
    b.bind(("127.0.0.1", 0))
    b.setblocking(False)
    fly, sitl = ("127.0.0.1", fly_port), ("127.0.0.1", sitl_port)
    sent = {"to_fly": 0, "to_sitl": 0, "commands": 0}
    answers = 0
    t0 = time.monotonic()

    def send(sock, data, to, key):
        try:
            sock.sendto(data, to)
            sent[key] += 1
            return True
        except OSError:  # the port is closed (loopback reports it on a later send)
            return False

    if kind in ("empty", "junk"):
        per_ms = 5  # 5000/s to each end
        for k in range(2000):
            deadline = t0 + k * 0.001
            while (d := deadline - time.monotonic()) > 0:
                time.sleep(d)
            for i in range(per_ms):
                if kind == "empty":
                    data = b""
                else:
                    n = (k * per_ms + i) % 10
                    data = (bytes([0x55]) if n < 3 else
                            bytes([0xFD]) + rng.randbytes(63) if n < 6 else
                            rng.randbytes(64) if n < 9 else rng.randbytes(3000))
                send(a, data, fly, "to_fly")
                send(b, data, sitl, "to_sitl")
    elif kind == "hijack":
        seq = 0
        for k in range(30000):
            deadline = t0 + k * 0.001
            while (d := deadline - time.monotonic()) > 0:
                time.sleep(d)
            if stop:
                break
            send(b, b"\x00", sitl, "to_sitl")
            if k % 100 == 0:
                send(b, heartbeat(250, seq), sitl, "to_sitl")
                seq += 1
            if k % 500 == 250:
                for sysid in (250, 245):
                    send(b, command_long(sysid, seq, 400, 0.0, 21196.0), sitl, "to_sitl")  # disarm!
                    send(b, command_long(sysid, seq + 1, 176, 1.0, 4.0, 6.0), sitl, "to_sitl")  # AUTO.LAND
                    sent["commands"] += 2
                    seq += 2
            while True:
                try:
                    b.recvfrom(4096)
                    answers += 1
                except (BlockingIOError, ConnectionRefusedError):
                    break
    else:
        sys.exit(f"unknown attack {kind}")
    seconds = time.monotonic() - t0
    print(json.dumps({**sent, "seconds": seconds, "answers": answers, "fly_port": fly_port}))


if __name__ == "__main__":
    main()
