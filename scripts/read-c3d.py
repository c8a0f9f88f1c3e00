#!/usr/bin/env python3
"""Reads a C3D file with an independent reader (ezc3d, else the `c3d` package) and prints its
markers as one JSON object: {"reader", "rate_hz", "labels", "units", "frames": [[[x, y, z] or
null per marker] per frame]} in the file's units. Exits 3 when the reader asked for (or, with
none asked for, either) is not installed (`pip install ezc3d` or `pip install c3d`).

Usage: scripts/read-c3d.py FILE.c3d [ezc3d|c3d]
"""
import json
import sys


def with_ezc3d(path):
    import ezc3d

    c = ezc3d.c3d(path)
    point = c["parameters"]["POINT"]
    labels = [s.strip() for s in point["LABELS"]["value"]]
    units = point["UNITS"]["value"][0].strip() if point["UNITS"]["value"] else ""
    data = c["data"]["points"]  # 4 x markers x frames
    residuals = c["data"]["meta_points"]["residuals"]  # 1 x markers x frames
    frames = []
    for f in range(data.shape[2]):
        frames.append([None if residuals[0, m, f] < 0 else [float(v) for v in data[:3, m, f]] for m in range(data.shape[1])])
    return {"reader": "ezc3d", "rate_hz": float(c["header"]["points"]["frame_rate"]), "labels": labels, "units": units, "frames": frames}


def with_c3d(path):
    import c3d

    with open(path, "rb") as handle:
        reader = c3d.Reader(handle)
        labels = [s.strip() for s in reader.point_labels]
        units = reader.get("POINT:UNITS").string_value.strip()
        frames = []
        for _, points, _ in reader.read_frames():
            frames.append([None if p[3] < 0 else [float(v) for v in p[:3]] for p in points])
        return {"reader": "c3d", "rate_hz": float(reader.point_rate), "labels": labels, "units": units, "frames": frames}


def main():
    readers = {"ezc3d": with_ezc3d, "c3d": with_c3d}
    if len(sys.argv) not in (2, 3) or (len(sys.argv) == 3 and sys.argv[2] not in readers):
        sys.exit(__doc__)
    for name, read in readers.items():
        if len(sys.argv) == 3 and name != sys.argv[2]:
            continue
        try:
            print(json.dumps(read(sys.argv[1])))
            return
        except ImportError:
            continue
    print("not installed: " + (sys.argv[2] if len(sys.argv) == 3 else "ezc3d or c3d") + " (pip install ezc3d c3d)", file=sys.stderr)
    sys.exit(3)


if __name__ == "__main__":
    main()
