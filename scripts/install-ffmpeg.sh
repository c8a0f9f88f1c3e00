#!/usr/bin/env bash
# Installs an `ffmpeg` program, which `dynatrack sequence` pipes video frames from, at
# third_party/ffmpeg/ffmpeg (ignored by git): the static build in the PyPI wheel
# `imageio-ffmpeg==$IMAGEIO_FFMPEG_VERSION`. Idempotent; nothing is installed when the system
# has an `ffmpeg` on PATH (the command prefers the project's, then the system's).
set -euo pipefail
IMAGEIO_FFMPEG_VERSION=0.8.1
root="$(cd "$(dirname "$0")/.." && pwd)"
if [ -x "$root/third_party/ffmpeg/ffmpeg" ] || command -v ffmpeg >/dev/null 2>&1; then
    exit 0
fi
exec bash "$(dirname "$0")/install-from-wheel.sh" "imageio-ffmpeg==$IMAGEIO_FFMPEG_VERSION" "imageio_ffmpeg/binaries/ffmpeg-linux-x86_64-v9.0.2" \
    third_party/ffmpeg/ffmpeg
