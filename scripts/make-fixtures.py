#!/usr/bin/env python3
"""Cuts the test fixtures in `fixtures/` from the shared real data (`../shared/data`, or the
folder given as the first argument). Standard library only. Every fixture is an excerpt of one
file, byte for byte where the format allows it (line endings kept): the first frames of a motion
with its header's frame count corrected, a clip of a JSON motion, and silhouettes re-encoded as
1-bit PNG (the same pixels). `fixtures/README.md` lists what came from where and its licence.
"""

import json
import shutil
import struct
import sys
import zlib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "fixtures"
DATA = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT.parent / "shared" / "data"

# (source under DATA, destination under OUT, frames kept).
AMC = [
    ("mocap/cmu-asfamc/02/02_01.amc", "mocap/cmu-asfamc/02/02_01.amc", 240),  # 2 s at 120 Hz
    ("mocap/cmu-asfamc/02/02_02.amc", "mocap/cmu-asfamc/02/02_02.amc", 240),
    ("mocap/cmu-asfamc/02/02_03.amc", "mocap/cmu-asfamc/02/02_03.amc", 120),  # 1 s
]
BVH = [
    ("mocap/more-cmu/16/16_11.bvh", "mocap/bvh/16_11.bvh", 180),  # 1.5 s at 120 Hz
    ("mocap/more-cmu/16-snu-30fps/16_15.bvh", "mocap/bvh/16_15_snu.bvh", 60),  # 2 s at 30 Hz
]
DEEPMIMIC_CLIP = ("mocap/deepmimic/motions/humanoid3d_walk.txt", "mocap/deepmimic/motions/humanoid3d_walk.txt", 10)
BROWN = "real/brown-4view-frame/sequenceB_1/"
# (source, destination) of the files copied whole.
COPIED = [
    ("mocap/cmu-asfamc/02/02.asf", "mocap/cmu-asfamc/02/02.asf"),
    ("mocap/deepmimic/characters/humanoid3d.txt", "mocap/deepmimic/characters/humanoid3d.txt"),
    ("mocap/deepmimic/LICENSE-DeepMimic.txt", "mocap/deepmimic/LICENSE-DeepMimic.txt"),
    ("real/brown-4view-frame/COPYING-bodytrack.txt", "real/brown/COPYING-bodytrack.txt"),
    (BROWN + "InitialPose.txt", "real/brown/InitialPose.txt"),
    ("real/pose2sim-4view-video/calibration/Calib.qca.txt", "real/pose2sim/Calib.qca.txt"),
    ("real/pose2sim-4view-video/LICENSE-pose2sim.txt", "real/pose2sim/LICENSE-pose2sim.txt"),
] + [(BROWN + f"CALIB/Camera{c}.cal", f"real/brown/CALIB/Camera{c}.cal") for c in range(1, 5)]
# (8-bit BMP source, 1-bit PNG destination).
SILHOUETTES = [(BROWN + f"FG{c}/image0000.bmp", f"real/brown/FG{c}/image0000.png") for c in range(1, 5)]


def lines(path):
    return (DATA / path).read_bytes().splitlines(keepends=True)


def write(dest, data):
    path = OUT / dest
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)


def cut_amc(source, dest, frames):
    """The header, then frames 1..frames (a frame starts at a line holding only its number)."""
    kept, frame = [], 0
    for line in lines(source):
        if line.strip().isdigit():
            frame = int(line.strip())
        if frame > frames:
            break
        kept.append(line)
    write(dest, b"".join(kept))


def cut_bvh(source, dest, frames):
    """The hierarchy, `Frames:` set to `frames`, the frame time, then the first `frames` rows."""
    all_lines = lines(source)
    start = next(i for i, l in enumerate(all_lines) if l.strip().startswith(b"Frame Time:")) + 1
    header = []
    for line in all_lines[:start]:
        if line.strip().startswith(b"Frames:"):
            ending = line[len(line.rstrip(b"\r\n")):]
            line = b"Frames: %d" % frames + ending
        header.append(line)
    write(dest, b"".join(header + all_lines[start:start + frames]))


def cut_deepmimic(source, dest, frames):
    """The first `frames` frames, not looped (the values as read, one frame a line)."""
    motion = json.loads((DATA / source).read_text())
    rows = ",\n".join(json.dumps(f) for f in motion["Frames"][:frames])
    write(dest, ('{\n"Loop": "none",\n"Frames":\n[\n' + rows + "\n]\n}\n").encode())


def bmp_to_png(source, dest):
    """An 8-bit BMP (0 background, non-zero foreground) as a 1-bit greyscale PNG."""
    bmp = (DATA / source).read_bytes()
    offset, = struct.unpack_from("<I", bmp, 10)
    width, height, _, bits = struct.unpack_from("<iiHH", bmp, 18)
    assert bits == 8, f"{source}: {bits}-bit BMP"
    stride = (width + 3) // 4 * 4
    rows = []
    for y in range(abs(height)):
        row = y if height < 0 else abs(height) - 1 - y  # BMP rows are bottom-up unless height < 0
        pixels = bmp[offset + row * stride: offset + row * stride + width]
        packed = bytearray((width + 7) // 8)
        for x, p in enumerate(pixels):
            if p:
                packed[x // 8] |= 0x80 >> (x % 8)
        rows.append(b"\0" + bytes(packed))

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, abs(height), 1, 0, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(b"".join(rows), 9)) + chunk(b"IEND", b"")
    write(dest, png)


def main():
    for source, dest, frames in AMC:
        cut_amc(source, dest, frames)
    for source, dest, frames in BVH:
        cut_bvh(source, dest, frames)
    cut_deepmimic(*DEEPMIMIC_CLIP)
    for source, dest in COPIED:
        write(dest, (DATA / source).read_bytes())
    for source, dest in SILHOUETTES:
        bmp_to_png(source, dest)


if __name__ == "__main__":
    main()
