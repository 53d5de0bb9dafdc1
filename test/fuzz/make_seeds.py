#!/usr/bin/env python3
"""Writes the seed corpora of the fuzz harnesses (test/fuzz/corpus/NAME/), small valid inputs
of each decoder for libFuzzer to mutate. Run from a sourced workspace (it uses the package's
generated CustomMsg class and Debian's sensor_msgs):
    /usr/bin/python3 test/fuzz/make_seeds.py
The model seed is written by the replay test's generator (see test_fuzz_corpus.cpp)."""
import io
import os
import struct

from livox_surveillance.msg import CustomMsg, CustomPoint
from sensor_msgs.msg import PointCloud2, PointField

HERE = os.path.dirname(os.path.abspath(__file__))


def put(harness, name, data):
    d = os.path.join(HERE, "corpus", harness)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def npy(rows):
    header = "{'descr': '<f4', 'fortran_order': False, 'shape': (%d, 2), }" % len(rows)
    header += " " * ((64 - (10 + len(header) + 1) % 64) % 64) + "\n"
    body = b"".join(struct.pack("<ff", a, e) for a, e in rows)
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header.encode() + body


def serialized(msg):
    buf = io.BytesIO()
    msg.serialize(buf)
    return buf.getvalue()


head = "VERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
put("pcd", "ascii.pcd", head + "WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n"
    "1 2 3 4\n0 0 0 0\n5.5 -1 2e1 7\n")
put("pcd", "binary.pcd", (head + "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary\n").encode()
    + struct.pack("<8f", 1, 2, 3, 4, 5, 6, 7, 8))
put("pcd", "points_only.pcd", (head + "WIDTH 0\nHEIGHT 0\nPOINTS 2\nDATA binary\n").encode()
    + struct.pack("<8f", 1, 2, 3, 0, 5, 6, 7, 0))

put("npy", "table.npy", npy([(0.1, 0.2), (-0.3, 0.05), (0.0, -0.6), (0.2, 0.2), (0.01, 0.02), (-0.5, 0.4)]))
put("csv", "table.csv", "Time/s,Azimuth/deg,Zenith/deg\n0.0,10.0,80.0\n0.00001,-20.0,95.5\n0.00002,0,90\n")

# PointCloud2 layouts: the harness's own byte format (fuzz_cloud.cpp): field count, then per field
# name index, offset, datatype, count; point_step, width (u16), height, row_step (u32),
# big-endian flag, stamp (i64 ns), data.
def cloud(fields, step, width, height, row_step, stamp, data):
    out = struct.pack("<B", len(fields))
    for name, off, dtype, count in fields:
        out += struct.pack("<BBBB", name, off, dtype, count)
    return out + struct.pack("<BHBIBq", step, width, height, row_step, 0, stamp) + data

xyz_t = [(0, 0, 7, 1), (1, 4, 7, 1), (2, 8, 7, 1), (8, 12, 7, 1)]  # x y z float32, "time" float32
pts = b"".join(struct.pack("<4f", 1 + i, 0.5, -0.25, i * 1e-4) for i in range(8))
put("cloud", "xyz_time.bin", cloud(xyz_t, 16, 8, 1, 128, 1700000000 * 10**9, pts))
livox = [(0, 0, 7, 1), (1, 4, 7, 1), (2, 8, 7, 1), (3, 12, 7, 1), (4, 16, 2, 1), (5, 17, 2, 1), (6, 18, 6, 1)]
lp = b"".join(struct.pack("<4fBBI", 2 + i, 1, 0, 10, 0x10, i % 6, i * 10000) for i in range(6))
put("cloud", "livox_offset_time.bin", cloud(livox, 22, 6, 1, 132, 1700000000 * 10**9 + 5, lp))
put("cloud", "two_rows.bin", cloud(xyz_t, 16, 4, 2, 68, 1700000000 * 10**9, pts[:64] + b"\0" * 4 + pts[64:] + b"\0" * 4))

m = CustomMsg()
m.header.frame_id = "livox_frame"
m.header.stamp.secs, m.header.stamp.nsecs = 1700000000, 0
m.timebase = 1700000000 * 10**9
m.lidar_id = 1
for i in range(20):
    m.points.append(CustomPoint(offset_time=i * 5000, x=1.0 + i, y=0.5, z=-0.25, reflectivity=i, tag=0x10, line=i % 6))
m.point_num = len(m.points)
put("custom", "custom.bin", b"\x00" + serialized(m))
c = PointCloud2()
c.header.frame_id = "livox_frame"
c.header.stamp.secs = 1700000000
c.height, c.width, c.point_step = 1, 8, 16
c.row_step = 128
c.fields = [PointField("x", 0, 7, 1), PointField("y", 4, 7, 1), PointField("z", 8, 7, 1), PointField("time", 12, 7, 1)]
c.data = pts
c.is_dense = True
put("custom", "cloud.bin", b"\x01" + serialized(c))
