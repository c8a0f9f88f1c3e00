#!/usr/bin/env bash
# Installs ONNX Runtime's shared library, which runs the BlazePose models (`vision::pose`, loaded
# at run time by the `ort` crate), from the PyPI wheel `onnxruntime==$ONNXRUNTIME_VERSION` into
# third_party/onnxruntime/lib (ignored by git). Idempotent. ORT_DYLIB_PATH, when set, names a
# library to use instead.
set -euo pipefail
ONNXRUNTIME_VERSION=1.31.1
if [ -n "${ORT_DYLIB_PATH:-}" ]; then
    if [ -e "$ORT_DYLIB_PATH" ]; then
        exit 0
    fi
    echo "error: ORT_DYLIB_PATH=$ORT_DYLIB_PATH does not exist; unset it to let the project install ONNX Runtime $ONNXRUNTIME_VERSION" >&2
    exit 1
fi
exec bash "$(dirname "$0")/install-from-wheel.sh" "onnxruntime==$ONNXRUNTIME_VERSION" "onnxruntime/capi/libonnxruntime.so.$ONNXRUNTIME_VERSION" \
    "third_party/onnxruntime/lib/libonnxruntime.so.$ONNXRUNTIME_VERSION" libonnxruntime.so
