#!/usr/bin/env python3
"""Reads a marker file (.trc) and a motion file (.mot) with OpenSim's own file adapters (the
`opensim` Python package) and prints what OpenSim sees as one JSON object: {"trc": {"rows",
"markers", "labels", "units", "rate_hz", "first": [[x, y, z] per marker]}, "mot": {"rows",
"labels", "in_degrees", "first": [value per column]}}. Exits 3 when `opensim` is not installed
(`pip install opensim`).

Usage: scripts/read-opensim.py FILE.trc FILE.mot
"""
import json
import sys


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    try:
        import opensim
    except ImportError:
        print("not installed: opensim (pip install opensim)", file=sys.stderr)
        sys.exit(3)
    opensim.Logger.removeFileSink()  # no opensim.log in the working folder
    opensim.Logger.setLevelString("error")  # keep stdout to the JSON
    markers = opensim.TimeSeriesTableVec3(sys.argv[1])
    first = markers.getRowAtIndex(0)
    trc = {
        "rows": markers.getNumRows(),
        "markers": markers.getNumColumns(),
        "labels": list(markers.getColumnLabels()),
        "units": markers.getTableMetaDataAsString("Units"),
        "rate_hz": float(markers.getTableMetaDataAsString("DataRate")),
        "first": [[first[k][axis] for axis in range(3)] for k in range(markers.getNumColumns())],
    }
    storage = opensim.Storage(sys.argv[2])
    table = opensim.TimeSeriesTable(sys.argv[2])
    row = table.getRowAtIndex(0)
    mot = {
        "rows": table.getNumRows(),
        "labels": list(table.getColumnLabels()),
        "in_degrees": bool(storage.isInDegrees()),
        "first": [row[k] for k in range(table.getNumColumns())],
    }
    print(json.dumps({"trc": trc, "mot": mot}))


if __name__ == "__main__":
    main()
