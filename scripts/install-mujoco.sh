#!/usr/bin/env bash
# Installs MuJoCo's shared library from the PyPI wheel `mujoco==$MUJOCO_VERSION` into
# third_party/mujoco/lib (ignored by git), and links libmujoco.so to it. Idempotent: does
# nothing when the library is already there. The wheel's library needs only libc.
set -euo pipefail
MUJOCO_VERSION=3.17.0
if [ -n "${MUJOCO_DYNAMIC_LINK_DIR:-}" ]; then
    if [ -e "$MUJOCO_DYNAMIC_LINK_DIR/libmujoco.so" ]; then
        exit 0
    fi
    echo "error: MUJOCO_DYNAMIC_LINK_DIR=$MUJOCO_DYNAMIC_LINK_DIR has no libmujoco.so; unset it to let the project install MuJoCo $MUJOCO_VERSION" >&2
    exit 1
fi
exec bash "$(dirname "$0")/install-from-wheel.sh" "mujoco==$MUJOCO_VERSION" "mujoco/libmujoco.so.$MUJOCO_VERSION" \
    "third_party/mujoco/lib/libmujoco.so.$MUJOCO_VERSION" libmujoco.so
