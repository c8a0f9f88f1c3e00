#!/usr/bin/env bash
# Checks a track's report.html in a real headless browser (Debian's `chromium`):
#   1. the page loads with no console message (every console message, an uncaught exception
#      included, shows in chromium's log as `CONSOLE`; the report's scripts log nothing);
#   2. the 3D view's canvas is drawn: a copy of the page showing the view alone is captured, and
#      the capture must hold at least MIN_FIGURE_PX pixels of the estimate's colour (#d62728).
# Usage: scripts/check-report-chromium.sh REPORT.html [SCREENSHOT.png]
# The whole page's screenshot goes to SCREENSHOT.png (default: beside the report, report.png).
# Exit status: 0 passed, 1 failed, 2 chromium not found.
set -euo pipefail
report="$(realpath "$1")"
screenshot="$(realpath -m "${2:-${report%.html}.png}")"
browser="$(command -v chromium || command -v chromium-browser || true)"
if [ -z "$browser" ]; then
    echo "chromium not found (apt-get install chromium)" >&2
    exit 2
fi
min_figure_px=200
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# Chromium, headless, on the page $1 into the screenshot $2 of width × height $3; its log to $4.
shoot() {
    timeout 120 "$browser" --headless --no-sandbox --disable-gpu --hide-scrollbars --no-first-run \
        --user-data-dir="$work/profile" --window-size="$3" --virtual-time-budget=3000 \
        --enable-logging=stderr --v=0 --screenshot="$2" "file://$1" 2>"$4" >/dev/null
}

shoot "$report" "$screenshot" 1100,5000 "$work/page.log"
if grep -q "CONSOLE" "$work/page.log"; then
    echo "FAIL: console messages in $report:" >&2
    grep "CONSOLE" "$work/page.log" >&2
    exit 1
fi

# The view alone: every other element of the body hidden (the view is a direct child of it).
view="$(dirname "$report")/.view-check-$$.html"
trap 'rm -rf "$work" "$view"' EXIT
sed 's|</head>|<style>body>*:not(.viewer){display:none}</style></head>|' "$report" >"$view"
shoot "$view" "$work/view.png" 800,500 "$work/view.log"
python3 - "$work/view.png" "$min_figure_px" <<'EOF'
# Counts the pixels near #d62728 in a PNG (8-bit RGB or RGBA, not interlaced), with the
# standard library only.
import struct, sys, zlib
data = open(sys.argv[1], "rb").read()
chunks, i = {}, 8
while i < len(data):
    length, kind = struct.unpack(">I4s", data[i:i + 8])
    chunks.setdefault(kind, b"")
    chunks[kind] += data[i + 8:i + 8 + length]
    i += 12 + length
width, height, depth, colour = struct.unpack(">IIBB", chunks[b"IHDR"][:10])
assert depth == 8 and colour in (2, 6), f"PNG depth {depth} colour type {colour}"
bpp = 3 if colour == 2 else 4
raw, stride = zlib.decompress(chunks[b"IDAT"]), width * bpp
previous, count, pos = bytearray(stride), 0, 0
for _ in range(height):
    kind, line = raw[pos], bytearray(raw[pos + 1:pos + 1 + stride])
    pos += 1 + stride
    for x in range(stride):
        a = line[x - bpp] if x >= bpp else 0
        b, c = previous[x], previous[x - bpp] if x >= bpp else 0
        if kind == 1: line[x] = (line[x] + a) & 255
        elif kind == 2: line[x] = (line[x] + b) & 255
        elif kind == 3: line[x] = (line[x] + (a + b) // 2) & 255
        elif kind == 4:
            p = a + b - c
            pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
    count += sum(1 for x in range(0, stride, bpp) if abs(line[x] - 0xd6) < 40 and abs(line[x + 1] - 0x27) < 40 and abs(line[x + 2] - 0x28) < 40)
    previous = line
if count < int(sys.argv[2]):
    sys.exit(f"FAIL: the 3D view shows {count} pixels of the estimate's colour (fewer than {sys.argv[2]}): not drawn")
print(f"the 3D view shows {count} pixels of the estimate's colour")
EOF
echo "passed: $report loads with no console message and its 3D view is drawn; screenshot $screenshot"
