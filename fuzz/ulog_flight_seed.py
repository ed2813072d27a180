#!/usr/bin/python3
"""Writes fuzz/corpus/ulog_parser/synthetic_flight: a ULog of under 4 KB (the fuzzer's -max_len)
holding a whole flight as `supertwist replay` reads it -- a vehicle already airborne when logging
starts, hovering for 2.5 s with every topic it needs -- so that the fuzzer's mutations reach the
flight reader and the replay, not only the parser. Run it again to regenerate the seed:

    /usr/bin/python3 fuzz/ulog_flight_seed.py fuzz/corpus/ulog_parser/synthetic_flight
"""

import struct
import sys


def message(kind: bytes, body: bytes) -> bytes:
    return struct.pack("<HB", len(body), kind[0]) + body


def main(path: str) -> None:
    out = bytearray(b"ULog\x01\x12\x35" + bytes([1]) + struct.pack("<Q", 1_000_000))
    out += message(b"B", bytes(16) + struct.pack("<3Q", 0, 0, 0))
    formats = {
        "vehicle_local_position": "uint64_t timestamp;float x;float y;float z;float vx;float vy;float vz;",
        "vehicle_attitude": "uint64_t timestamp;float[4] q;",
        "vehicle_angular_velocity": "uint64_t timestamp;float[3] xyz;",
        "vehicle_thrust_setpoint": "uint64_t timestamp;float[3] xyz;",
        "vehicle_land_detected": "uint64_t timestamp;bool landed;",
    }
    for name, fields in formats.items():
        out += message(b"F", f"{name}:{fields}".encode())
    key = b"float MPC_THR_HOVER"
    out += message(b"P", bytes([len(key)]) + key + struct.pack("<f", 0.5))
    for msg_id, name in enumerate(formats):
        out += message(b"A", struct.pack("<BH", 0, msg_id) + name.encode())

    def data(msg_id: int, t_us: int, fmt: str, *values) -> bytes:
        return message(b"D", struct.pack("<HQ", msg_id, t_us) + struct.pack("<" + fmt, *values))

    out += data(4, 1_000_000, "?", False)  # airborne from the start
    for k in range(26):  # 10 Hz for 2.5 s, hovering at 1.5 m (NED: z = -1.5) on thrust 0.45
        t = 1_000_000 + 100_000 * k
        out += data(0, t, "6f", 0.0, 0.0, -1.5, 0.0, 0.0, 0.001 * (k % 3 - 1))
        out += data(1, t + 10, "4f", 1.0, 0.0, 0.0, 0.0)
        out += data(2, t + 20, "3f", 0.0, 0.0, 0.0)
        out += data(3, t + 30, "3f", 0.0, 0.0, -0.45)
    assert len(out) <= 4096, len(out)
    with open(path, "wb") as f:
        f.write(out)


if __name__ == "__main__":
    main(sys.argv[1])
