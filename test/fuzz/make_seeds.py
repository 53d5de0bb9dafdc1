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


# Range image: a minimal uncompressed little-endian single-strip float TIFF, tags in ascending
# order (ImageWidth, ImageLength, BitsPerSample, Compression, Photometric, StripOffsets,
# SamplesPerPixel, RowsPerStrip, StripByteCounts, SampleFormat = IEEE float).
def float_tiff(width, height, values, big_endian=False):
    e = ">" if big_endian else "<"
    pixels = struct.pack(e + "%df" % len(values), *values)
    tags = [(256, 4, width), (257, 4, height), (258, 3, 32), (259, 3, 1), (262, 3, 1), (273, 4, 0),
            (277, 3, 1), (278, 4, height), (279, 4, len(pixels)), (339, 3, 3)]
    ifd_size = 2 + 12 * len(tags) + 4
    data_offset = 8 + ifd_size
    ifd = struct.pack(e + "H", len(tags))
    for tag, typ, val in tags:
        if tag == 273:
            val = data_offset
        if typ == 3:
            ifd += struct.pack(e + "HHIHH", tag, typ, 1, val, 0)
        else:
            ifd += struct.pack(e + "HHII", tag, typ, 1, val)
    ifd += struct.pack(e + "I", 0)
    head = (b"MM\x00\x2a" if big_endian else b"II\x2a\x00") + struct.pack(e + "I", 8)
    return head + ifd + pixels

ranges = [float("nan") if (r * 8 + c) % 7 == 0 else 10.0 + r + 0.1 * c for r in range(6) for c in range(8)]
put("range_tiff", "float_8x6.tiff", float_tiff(8, 6, ranges))
put("range_tiff", "float_8x6_big_endian.tiff", float_tiff(8, 6, ranges, big_endian=True))
# corpus/range_tiff/cv_imwrite_8x6.tiff is what cv::imwrite writes (11 tags) for that image:
#   interpolate_background float_8x6.tiff OBJECTS.png cv_imwrite_8x6.tiff  (OBJECTS: 8 x 6, all 0)

# Correspondence YAML (solve_pnp's input): a camera, OpenCV distortion, [u, v, x, y, z] rows.
put("correspondences", "six.yaml", "camera_matrix: [950, 0, 640, 0, 950, 360, 0, 0, 1]\n"
    "distortion: [-0.1, 0.05, 0, 0, 0.001]\ncorrespondences:\n"
    "  - [640.0, 360.0, 10.0, 0.0, 0.0]\n  - [735.0, 360.0, 10.0, -1.0, 0.0]\n"
    "  - [640.0, 265.0, 10.0, 0.0, 1.0]\n  - [545.0, 455.0, 10.0, 1.0, -1.0]\n"
    "  - [703.3, 296.7, 15.0, -1.0, 1.0]\n  - [608.3, 391.7, 15.0, 0.5, -0.5]\n")
put("correspondences", "flow_style.yaml", "{camera_matrix: [1000, 0, 320, 0, 1000, 240, 0, 0, 1], "
    "correspondences: [[1, 2, 5, 0, 0], [3, 4, 5, 1, 0], [5, 6, 5, 0, 1], [7, 8, 6, 1, 1]]}\n")

# Livox camera config (the lane-detection data set's lidarN_config.txt layout, numbers made up):
# label lines (Chinese text) between the intrinsic, distortion, camera-lidar extrinsic and lidar
# extrinsic blocks.
put("camera_config", "lidar_config.txt", "intrinsic(相机内参)\n950.5   0         780.25\n0  951.75  252.5\n"
    "0         0         1\n\ndistortion(相机畸变参数)\n-0.11 0.1 0 0\n\nextrinsic(相机&Lidar外參)\n"
    "0 -1 0 0.03\n0 0 -1 0.04\n1 0 0 0.4\n0 0 0 1\n\nLidar外參\n   1 0 0 0\n 0 1 0 0\n 0 0 1 1.9\n 0 0 0 1\n")
put("camera_config", "three_blocks.txt", "intrinsic\n1000,0,640\n0,1000,360\n0,0,1\ndistortion\n0.01\t0.02\t0\t0\t0.001\n"
    "extrinsic\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n")

# Parameter files (--params of the tools, rosparam files of the nodelets): flat and sectioned.
put("params", "pipeline_flat.yaml", "sensor: avia\nintegration_time: 0.1\nmax_points: 300000\n"
    "model_path: /nonexistent/model.bin\nwidth: 600\nheight: 600\n")
put("params", "sections.yaml", "frame_integrator:\n  integration_time: 0.2\n  time_field: offset_time\n"
    "background_segmenter:\n  filter_enabled: true\n  max_points: 1000\n")
put("params", "interpolation.yaml", "method: binning_mode\nmin_area: 6\nmargin: 3\nepsilon: 1.5\n"
    "inpaint_radius: 4\nsurface_tolerance: 0.04\nobject_tolerance: 0.5\nextrapolate: false\nbehind_object: true\nsensor: avia\n")
