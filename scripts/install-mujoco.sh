#!/usr/bin/env bash
# Installs MuJoCo's shared library from the PyPI wheel `mujoco==$MUJOCO_VERSION` into
# third_party/mujoco/lib (ignored by git), and links libmujoco.so to it. Idempotent: does
# nothing when the library is already there. The wheel needs only libc; the explicit platform
# and Python flags make pip fetch the same wheel whatever Python this machine has.
set -euo pipefail
MUJOCO_VERSION=3.17.0
root="$(cd "$(dirname "$0")/.." && pwd)"
lib_dir="$root/third_party/mujoco/lib"
lib="$lib_dir/libmujoco.so.$MUJOCO_VERSION"

if [ -n "${MUJOCO_DYNAMIC_LINK_DIR:-}" ]; then
    if [ -e "$MUJOCO_DYNAMIC_LINK_DIR/libmujoco.so" ]; then
        exit 0
    fi
    echo "error: MUJOCO_DYNAMIC_LINK_DIR=$MUJOCO_DYNAMIC_LINK_DIR has no libmujoco.so; unset it to let the project install MuJoCo $MUJOCO_VERSION" >&2
    exit 1
fi
if [ -e "$lib" ] && [ -L "$lib_dir/libmujoco.so" ]; then
    exit 0
fi

pip_cmd=""
for candidate in "python3 -m pip" "pip3" "pip"; do
    if $candidate --version >/dev/null 2>&1; then pip_cmd="$candidate"; break; fi
done
if [ -z "$pip_cmd" ]; then
    echo "error: installing MuJoCo needs pip (install python3-pip, e.g. 'apt-get install python3-pip')" >&2
    exit 1
fi

download_dir="$(mktemp -d)"
trap 'rm -rf "$download_dir"' EXIT
echo "installing MuJoCo $MUJOCO_VERSION from the PyPI wheel into third_party/mujoco/lib" >&2
if ! $pip_cmd download --quiet --no-deps --only-binary=:all: \
        --platform manylinux_2_28_x86_64 --python-version 3.11 --implementation cp \
        -d "$download_dir" "mujoco==$MUJOCO_VERSION" >&2; then
    echo "error: could not download the wheel mujoco==$MUJOCO_VERSION from PyPI (check network access to the package index, or set MUJOCO_DYNAMIC_LINK_DIR to a folder holding libmujoco.so)" >&2
    exit 1
fi
wheel="$(ls "$download_dir"/mujoco-*.whl)"
mkdir -p "$lib_dir"
python3 - "$wheel" "$lib_dir" "$MUJOCO_VERSION" <<'PY'
import sys, zipfile, os
wheel, lib_dir, version = sys.argv[1:]
name = f"mujoco/libmujoco.so.{version}"
with zipfile.ZipFile(wheel) as z:
    tmp = os.path.join(lib_dir, f"libmujoco.so.{version}.tmp")
    with z.open(name) as src, open(tmp, "wb") as dst:
        dst.write(src.read())
    os.chmod(tmp, 0o755)
    os.replace(tmp, os.path.join(lib_dir, f"libmujoco.so.{version}"))
PY
ln -sfn "libmujoco.so.$MUJOCO_VERSION" "$lib_dir/libmujoco.so"
echo "MuJoCo $MUJOCO_VERSION installed at $lib_dir" >&2
